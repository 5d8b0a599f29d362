#pragma once
/// @file
/// The paper's artificial potential fields (Sec. IV-B, eq. 2-8) as pure functions.
///
/// All positions are world-frame metres. Potentials are dimensionless "APF units":
/// the paper never gives them a physical unit; eq. 1 (operation.hpp) maps their sum
/// to an operation. Zero distances (coincident points) yield a zero vector, since the
/// direction is undefined there (docs/model.md, "Zero distances").

#include "vmcs/swarm/observation.hpp"
#include "vmcs/swarm/types.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace vmcs::swarm {

/// Parameters of the potentials. Defaults are the project's choices where the paper is
/// silent (docs/model.md lists each with its reason).
struct PotentialOptions {
  double collisionRange = 16.2;  ///< D_c, m: obstacles/UVs closer than this repel (eq. 3)
  /// D_o, m: sensed obstacle points (not UVs) closer than min(D_o, D_c) repel, eq. 3 with that
  /// range for D_c; 0 = D_c. Beyond the paper, whose only obstacles are UVs (docs/model.md, "Obstacle horizon").
  double obstacleRange = 0.0;
  double missionRange = 60.3;        ///< D_m, m: targets closer than this attract (eq. 5)
  double commRange = 30.0;           ///< D_n = W_max, m: communication range (eq. 8)
  double gainCollision = 160.0;      ///< G_c, dimensionless (eq. 2)
  double gainMission = 1.59;         ///< G_m, dimensionless (eq. 2)
  double gainNetwork = 10.4;         ///< G_n, dimensionless (eq. 2)
  double capacity = 1720.0;          ///< C_max, load units (synced from uvs.capacity)
  double thresholdFraction = 0.925;  ///< C_thresh / C_max (the paper's example: 0.9)
  double stationExponentCap = 6.18;  ///< cap on C_i - C_thresh inside exp() in eq. 6: F_s <= e^6.18 - 1 (docs/model.md)
  /// Distance (m) below which eq. 3 is evaluated as at this distance, so a UV on top of
  /// an obstacle point gets a large but finite push (log diverges at 0).
  double collisionMinDistance = 1e-3;
};

/// Eq. 3: repulsion of one obstacle at @p obstacle on a UV at @p self.
/// f_c = -log(d / D_c) * (P_i - P_o)/d for 0 < d < D_c, zero otherwise.
[[nodiscard]] Vec3 collisionTerm(const Vec3& self, const Vec3& obstacle, const PotentialOptions& o);

/// Eq. 3 as collisionTerm() computes it, for @p away = P_i - P_o (m) whose squared length
/// @p d2 (m^2, = away.squaredNorm()) the caller already has: the VMCS agent gets it from the
/// neighbour list, so the pairs beyond D_c cost one comparison. Bit-identical to collisionTerm().
[[nodiscard]] inline Vec3 collisionTermWithin(const Vec3& away, double d2, double range, double minDistance) {
  if (d2 <= 0.0 || d2 >= range * range) return Vec3::Zero();
  const double d = std::sqrt(d2);
  const double dEval = std::max(d, minDistance);
  return -std::log(dEval / range) * (away / d);
}
[[nodiscard]] inline Vec3 collisionTermFromOffset(const Vec3& away, double d2, const PotentialOptions& o) {
  return collisionTermWithin(away, d2, o.collisionRange, o.collisionMinDistance);
}

/// The range eq. 3 uses for sensed obstacle points: min(D_o, D_c), or D_c when D_o is 0 (m).
/// Never above D_c, so potentialBound() holds.
[[nodiscard]] inline double obstacleRange(const PotentialOptions& o) {
  return o.obstacleRange > 0.0 ? std::min(o.obstacleRange, o.collisionRange) : o.collisionRange;
}

/// Upper bound of |A| (eq. 2) over every state a scenario allows: obstacles of total weight
/// @p obstacleWeight (UVs + the ray pattern's reference weight), @p targets targets in
/// range, @p hops next hops. Per term: eq. 3 is at most -log(d_min / D_c) per unit weight,
/// eq. 5 at most D_m per target, eq. 6 at most expm1(cap), eq. 8 at most exp(700) per hop.
/// Validation refuses a scenario whose bound is not finite or above limits::kMaxPotential,
/// so no sum of potentials can overflow to infinity or NaN.
[[nodiscard]] double potentialBound(const PotentialOptions& o, double obstacleWeight, double targets, int hops);

/// Eq. 4: F_c = sum_j w_j f_c(o_j) over sensed obstacle points, each term eq. 3 with range
/// obstacleRange(@p o) (D_c when D_o is 0, the paper's reading). The agent adds the UVs'
/// terms (range D_c) to this sum.
[[nodiscard]] Vec3 collisionPotential(const Vec3& self, std::span<const WeightedPoint> obstacles,
                                      const PotentialOptions& o);

/// Eq. 5: attraction of one target: (D_m - d) * (P_m - P_i)/d for 0 < d < D_m, else zero.
[[nodiscard]] Vec3 missionTerm(const Vec3& self, const Vec3& target, const PotentialOptions& o);

/// Eq. 6 as the project reads it: F_s = (exp(min(C_i - C_thresh, cap)) - 1) * unit(P_s - P_i)
/// when C_i > C_thresh, else zero (the text: "applies when the load reaches above
/// C_thresh"). @p load in load units.
[[nodiscard]] Vec3 stationPotential(const Vec3& self, const Vec3& station, double load, const PotentialOptions& o);
/// stationPotential() with C_max = @p capacity (load units) instead of o.capacity.
[[nodiscard]] Vec3 stationPotential(const Vec3& self, const Vec3& station, double load, double capacity,
                                    const PotentialOptions& o);

/// Eq. 7: F_m = sum over targets in M_i of f_m + F_s. @p targets are the positions of
/// targets with remaining load (R_k != 0); those beyond D_m contribute nothing.
[[nodiscard]] Vec3 missionPotential(const Vec3& self, std::span<const Vec3> targets, const Vec3& station, double load,
                                    const PotentialOptions& o);

/// Eq. 8: F_n = sum over next hops h of exp(|P_h - P_i| - D_n) * unit(P_h - P_i).
[[nodiscard]] Vec3 networkPotential(const Vec3& self, std::span<const Vec3> nextHops, const PotentialOptions& o);

/// The three potentials of one UV, before gains.
struct PotentialSet {
  Vec3 collision = Vec3::Zero();  ///< F_c
  Vec3 mission = Vec3::Zero();    ///< F_m
  Vec3 network = Vec3::Zero();    ///< F_n
};

/// Eq. 2: A = G_c F_c + G_m F_m + G_n F_n.
[[nodiscard]] Vec3 totalPotential(const PotentialSet& f, const PotentialOptions& o);

}  // namespace vmcs::swarm
