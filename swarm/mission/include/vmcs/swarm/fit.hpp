#pragma once
/// @file
/// Fitting a scenario to the world it runs in: with a map, `vmcs run --map FILE` must run
/// without any other input, at a speed and size its passages take. The swarm is first scaled
/// to the free component it flies in (docs/worlds.md, "A map that loads runs": the body to
/// half the passage radius r10, V_max so a step covers at most a quarter of the gap, the
/// paper's distances by the component's extent over 100 m, the placement clearance and start
/// spacing); then values left at their defaults that cannot work in the map (a gateway inside
/// a wall, a clearance wider than any free space, a target margin larger than the map) are
/// replaced. Each decision is written down in Scenario::fitted; values the user set
/// (Scenario::userSet: given in a file, a flag, Python or a sweep, even when equal to the
/// default; and any value not equal to its default) are never changed, and one that cannot
/// work is refused with the field, the value and what would work.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/scenario.hpp"

#include <stdexcept>

namespace vmcs::swarm {

/// The map has no free cell a UV could be in (every point within a cell of a blocking one):
/// what a points-only cloud gives when its unknown space counts as occupied. makeEnvironment
/// then counts unknown space as free, unless the user chose world.unknown.
class NoFreeSpace : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// What the free space of a world offers, from a lattice of sample points over its box.
struct FreeSpace {
  double step = 0.0;             ///< lattice spacing, m
  double widest = 0.0;           ///< largest free radius (to obstacles and walls) at a sample, m
  Vec3 widestAt = Vec3::Zero();  ///< where, world frame, m
  std::size_t samples = 0;
};

/// Samples @p env on a lattice (at its resolution, at most about 4 million points): how far
/// the widest free point is from obstacles and the box walls. Reads @p env only.
[[nodiscard]] FreeSpace surveyFreeSpace(const mapping::Environment& env);

/// Fits @p s to @p env (see the file comment): sets defaults that cannot work, appends one
/// line per decision to s.fitted, and throws std::invalid_argument ("field: expected ..., got
/// ...") for a value the user set that cannot work. Leaves a scenario that fits unchanged.
void fitScenarioToWorld(Scenario& s, const mapping::Environment& env);

}  // namespace vmcs::swarm
