#include "vmcs/swarm/start_room.hpp"

#include "vmcs/swarm/target_field.hpp"

namespace vmcs::swarm {

std::vector<Vec3> startLattice(const mapping::Environment& env, const mapping::Aabb& box, const Vec3& gateway,
                               double radius, double keepOut, const ReachableSpace& reach) {
  // The lattice spans the ball's cube within the world box.
  const Vec3 lo = (gateway - Vec3::Constant(radius)).cwiseMax(box.min);
  const Vec3 hi = (gateway + Vec3::Constant(radius)).cwiseMin(box.max);
  return pointsWithRoom(env, lo, hi, keepOut, 2e5, [&](const Vec3& p) {
    return (p - gateway).squaredNorm() <= radius * radius && reach.contains(p);
  });
}

std::vector<Vec3> firstFit(const std::vector<Vec3>& lattice, double spacing, std::size_t want) {
  std::vector<Vec3> taken;
  const double s2 = spacing * spacing;
  for (const Vec3& p : lattice) {
    if (taken.size() >= want) break;
    bool spaced = true;
    for (const Vec3& q : taken)
      if ((q - p).squaredNorm() < s2) {
        spaced = false;
        break;
      }
    if (spaced) taken.push_back(p);
  }
  return taken;
}

}  // namespace vmcs::swarm
