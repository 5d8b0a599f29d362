#include "vmcs/swarm/operation_mapping.hpp"

#include <algorithm>
#include <cmath>

namespace vmcs::swarm {

Vec3 moveVelocity(const Vec3& a, const MoveOptions& o) {
  double mag = a.norm();
  // |A| beyond ~1.3e154 overflows the squared norm although every component is finite (eq. 8
  // grows as exp(d - D_n) for a far hop): the UV would stop, a / inf being zero. Only then is
  // the scaled norm taken, so every other step keeps its bits.
  if (std::isinf(mag) && a.allFinite()) mag = a.stableNorm();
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
