#include "vmcs/swarm/throughput.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vmcs::swarm {

double meanStationTargetDistance(const Scenario& s, const mapping::Environment& env, int cellsPerAxis) {
  const mapping::Aabb box = env.bounds();
  const Vec3 station = s.stationPosition();
  const Vec3 lo = box.min + Vec3::Constant(s.mission.targetMargin);
  const Vec3 hi = box.max - Vec3::Constant(s.mission.targetMargin);
  const int nxy = std::max(2, cellsPerAxis);
  const int nz = std::max(2, cellsPerAxis / 2);
  const double clearance = s.uvs.bodyRadius + s.world.placementClearance;
  double sum = 0.0;
  long long count = 0;
  for (int i = 0; i < nxy; ++i) {
    for (int j = 0; j < nxy; ++j) {
      for (int k = 0; k < nz; ++k) {
        const Vec3 f((i + 0.5) / nxy, (j + 0.5) / nxy, (k + 0.5) / nz);
        const Vec3 p = lo + f.cwiseProduct(hi - lo);
        if (!env.isFree(p, clearance)) continue;
        sum += (p - station).norm();
        ++count;
      }
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN();
}

ThroughputBound throughputBound(int uvs, double capacity, double maxSpeed, double transferRate, double meanDistance,
                                double pickupDistance, double stationDistance) {
  ThroughputBound b;
  b.meanDistance = meanDistance;
  const double flight = std::max(0.0, meanDistance - pickupDistance - stationDistance);
  b.tripTime = 2.0 * flight / maxSpeed + capacity / transferRate;
  b.perUv = capacity / b.tripTime;
  b.swarm = static_cast<double>(uvs) * b.perUv;
  return b;
}

ThroughputBound throughputBound(const Scenario& s, const mapping::Environment& env) {
  return throughputBound(s.uvs.count, s.uvs.capacity, s.uvs.maxSpeed, s.mission.transferRate,
                         meanStationTargetDistance(s, env), s.mission.pickupDistance, s.mission.stationDistance);
}

double arrivalRate(const Scenario& s) {
  if (s.mission.schedule != TargetSchedule::Continuous) return 0.0;
  return 0.5 * (s.mission.loadMin + s.mission.loadMax) / s.mission.interval;
}

}  // namespace vmcs::swarm
