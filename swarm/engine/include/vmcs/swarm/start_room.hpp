#pragma once
/// @file
/// Room for the UVs' starts (uvs.start_radius_m around the gateway, uvs.start_spacing_m apart,
/// world.placement_clearance_m from obstacles, reachable from the gateway): the lattice the
/// simulator's placement falls back to where random draws find no room, and how many starts
/// that lattice holds. The fit (fit.hpp) caps the UV count it chooses by startRoom(), and the
/// placement's last resort fills the lattice in the same order, so a count the fit chose always
/// places.
///
/// Thread-safety rule: free functions of their arguments only.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/reachable_space.hpp"
#include "vmcs/swarm/types.hpp"

#include <cstddef>
#include <vector>

namespace vmcs::swarm {

/// The points of a lattice over the ball of @p radius (m) around @p gateway, within @p box,
/// where a body of @p keepOut (m: body radius + placement clearance) is free in @p env and
/// @p reach holds: at @p env's resolution, or coarser so that it has at most about 200 000
/// points; z outermost.
[[nodiscard]] std::vector<Vec3> startLattice(const mapping::Environment& env, const mapping::Aabb& box,
                                             const Vec3& gateway, double radius, double keepOut,
                                             const ReachableSpace& reach);

/// The first @p want points of @p lattice, in its order, each at least @p spacing (m) from the
/// ones taken before it (first fit); fewer when the lattice holds fewer.
[[nodiscard]] std::vector<Vec3> firstFit(const std::vector<Vec3>& lattice, double spacing, std::size_t want);

}  // namespace vmcs::swarm
