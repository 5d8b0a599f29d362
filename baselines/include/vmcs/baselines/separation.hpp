#pragma once
/// @file
/// A last-moment separation rule for planned UVs (routes.separation: hold; design:
/// design/issue-35-fair-comparison.md, section 3): whatever the routes say, a UV holds its
/// position for a step rather than come closer than D_s to another UV.

#include "vmcs/swarm/types.hpp"

#include <span>

namespace vmcs::baselines {

/// The least distance (m) between two points that move straight and uniformly over one step,
/// from @p pi and @p pj by @p si and @p sj (m): exact, the minimum over the step of
/// |(pi + u si) - (pj + u sj)|, u in [0, 1].
[[nodiscard]] double closestApproach(const swarm::Vec3& pi, const swarm::Vec3& si, const swarm::Vec3& pj,
                                     const swarm::Vec3& sj);

/// Rule S. UVs at @p positions (m) are to move by @p steps (m, this step); a UV with a zero
/// step does not move (idle, parked, failed). Visiting UVs in index order (lower index, higher
/// priority), a moving UV holds (its step set to zero) when its step would bring it, at some
/// moment of the step, closer than @p separation (D_s, m) to a UV that does not move, or to a
/// higher-priority UV that still moves, and closer than the two are now; visits repeat until no
/// UV holds any more (at most one more visit per held UV).
///
/// Guarantee (exact straight-line kinematics): over the step every pair stays at least
/// min(its present distance, D_s) apart. So UVs that start at least D_s apart never come
/// closer than D_s. A UV is never held because of a UV it moves away from or keeps its distance to.
/// Held UVs can block each other (a head-on pair): that is a stall, never a contact.
///
/// @return the number of UVs held. Cost: one k-d tree over the positions, then the pairs
/// closer than D_s plus twice the longest step.
int holdForSeparation(std::span<const swarm::Vec3> positions, std::span<swarm::Vec3> steps, double separation);

}  // namespace vmcs::baselines
