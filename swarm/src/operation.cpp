#include "vmcs/swarm/operation.hpp"

#include <algorithm>

namespace vmcs::swarm {

Vec3 moveVelocity(const Vec3& a, const MoveOptions& o) {
  const double mag = a.norm();
  if (!(mag > o.deadband)) {
    return Vec3::Zero();
  }
  const double g = std::min(mag, o.maxSpeed);
  return g * (a / mag);
}

double txPowerLevel(const Vec3& a, const TxPowerOptions& o) {
  const double frac = o.saturation > 0.0 ? std::min(a.norm() / o.saturation, 1.0) : 1.0;
  return o.minDbm + (o.maxDbm - o.minDbm) * frac;
}

}  // namespace vmcs::swarm
