#include "vmcs/baselines/separation.hpp"

#include "vmcs/swarm/spatial_index.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

namespace vmcs::baselines {

using swarm::Vec3;

double closestApproach(const Vec3& pi, const Vec3& si, const Vec3& pj, const Vec3& sj) {
  const Vec3 r = pi - pj;  // relative position at the step's start
  const Vec3 v = si - sj;  // relative displacement over the step
  const double vv = v.squaredNorm();
  if (!(vv > 0.0)) return r.norm();
  const double u = std::clamp(-r.dot(v) / vv, 0.0, 1.0);
  return (r + u * v).norm();
}

int holdForSeparation(std::span<const Vec3> positions, std::span<Vec3> steps, double separation) {
  if (positions.size() != steps.size()) throw std::invalid_argument("holdForSeparation: one step per position");
  if (!(separation > 0.0)) return 0;
  const std::size_t n = positions.size();
  std::vector<std::uint8_t> still(n);
  double longest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    still[i] = steps[i].isZero(0.0) ? 1 : 0;
    longest = std::max(longest, steps[i].norm());
  }
  if (!(longest > 0.0) || n < 2) return 0;
  // Two UVs can come within D_s in this step only if they are within D_s + both steps now.
  swarm::SpatialIndex index;
  index.build(positions);
  std::vector<std::size_t> offsets(n + 1, 0);
  std::vector<int> near;
  std::vector<std::pair<int, double>> found;
  for (std::size_t i = 0; i < n; ++i) {
    offsets[i] = near.size();
    index.radiusSearch(positions[i], separation + 2.0 * longest, found, false);
    for (const auto& [j, d] : found)
      if (static_cast<std::size_t>(j) != i) near.push_back(j);
  }
  offsets[n] = near.size();
  int held = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (still[i] != 0) continue;
      for (std::size_t k = offsets[i]; k < offsets[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(near[k]);
        if (still[j] == 0 && j > i) continue;  // a lower-priority mover checks this pair itself
        const Vec3 sj = still[j] != 0 ? Vec3::Zero() : steps[j];
        const double now = (positions[i] - positions[j]).norm();
        const double least = closestApproach(positions[i], steps[i], positions[j], sj);
        // The step brings them closer than they are, and below D_s (a relative 1e-12 keeps a
        // pair that only keeps its distance from counting as approaching by rounding).
        if (least < separation && least < now * (1.0 - 1e-12)) {
          steps[i] = Vec3::Zero();
          still[i] = 1;
          ++held;
          changed = true;
          break;
        }
      }
    }
  }
  return held;
}

}  // namespace vmcs::baselines
