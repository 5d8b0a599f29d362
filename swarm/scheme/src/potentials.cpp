#include "vmcs/swarm/potentials.hpp"

#include <algorithm>
#include <cmath>

namespace vmcs::swarm {

Vec3 collisionTerm(const Vec3& self, const Vec3& obstacle, const PotentialOptions& o) {
  const Vec3 away = self - obstacle;
  return collisionTermFromOffset(away, away.squaredNorm(), o);
}

Vec3 collisionPotential(const Vec3& self, std::span<const WeightedPoint> obstacles, const PotentialOptions& o) {
  // With D_o = 0 the same arithmetic as collisionTerm() at D_c, bit for bit.
  const double range = obstacleRange(o);
  Vec3 sum = Vec3::Zero();
  for (const WeightedPoint& p : obstacles) {
    const Vec3 away = self - p.position;
    sum += p.weight * collisionTermWithin(away, away.squaredNorm(), range, o.collisionMinDistance);
  }
  return sum;
}

Vec3 missionTerm(const Vec3& self, const Vec3& target, const PotentialOptions& o) {
  const Vec3 toward = target - self;
  const double d = toward.norm();
  if (d <= 0.0 || d >= o.missionRange) {
    return Vec3::Zero();
  }
  return (o.missionRange - d) * (toward / d);
}

Vec3 stationPotential(const Vec3& self, const Vec3& station, double load, const PotentialOptions& o) {
  return stationPotential(self, station, load, o.capacity, o);
}

Vec3 stationPotential(const Vec3& self, const Vec3& station, double load, double capacity, const PotentialOptions& o) {
  const double threshold = o.thresholdFraction * capacity;
  if (load <= threshold) return Vec3::Zero();  // below C_thresh: no norm needed
  const Vec3 toward = station - self;
  const double d = toward.norm();
  if (d <= 0.0) return Vec3::Zero();
  const double excess = std::min(load - threshold, o.stationExponentCap);
  return std::expm1(excess) * (toward / d);
}

Vec3 missionPotential(const Vec3& self, std::span<const Vec3> targets, const Vec3& station, double load,
                      const PotentialOptions& o) {
  // Targets first, then eq. 6: the order the VMCS agent sums in, so the two agree bit for
  // bit (tests/swarm/test_vmcs_agent.cpp).
  Vec3 sum = Vec3::Zero();
  for (const Vec3& t : targets) {
    sum += missionTerm(self, t, o);
  }
  return sum + stationPotential(self, station, load, o);
}

Vec3 networkPotential(const Vec3& self, std::span<const Vec3> nextHops, const PotentialOptions& o) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& h : nextHops) {
    const Vec3 toward = h - self;
    const double d = toward.norm();
    if (d > 0.0) {
      // Capped so a far-away hop gives a huge but finite pull (exp overflows past ~709).
      sum += std::exp(std::min(d - o.commRange, 700.0)) * (toward / d);
    }
  }
  return sum;
}

double potentialBound(const PotentialOptions& o, double obstacleWeight, double targets, int hops) {
  const double collision = obstacleWeight * std::max(0.0, -std::log(o.collisionMinDistance / o.collisionRange));
  const double mission = targets * o.missionRange + std::expm1(o.stationExponentCap);
  const double network = static_cast<double>(hops) * std::exp(700.0);
  return o.gainCollision * collision + o.gainMission * mission + o.gainNetwork * network;
}

Vec3 totalPotential(const PotentialSet& f, const PotentialOptions& o) {
  return o.gainCollision * f.collision + o.gainMission * f.mission + o.gainNetwork * f.network;
}

}  // namespace vmcs::swarm
