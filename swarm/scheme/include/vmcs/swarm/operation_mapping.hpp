#pragma once
/// @file
/// Vector-to-operation mapping (Sec. III, eq. 1): the APF sum A is not a force; a
/// mapping turns it into an operation. The move mapping is the paper's default; other
/// mappings (transmit power, a fan level, a duty cycle) read the same A.

#include "vmcs/swarm/operation.hpp"
#include "vmcs/swarm/types.hpp"

#include <string>

namespace vmcs::swarm {

/// Maps the APF sum A of one UV to (part of) its operation.
///
/// Required: apply(). Thread-safety rule: apply() is const and must not touch shared
/// mutable state, so one mapping may serve every UV from several threads.
class OperationMapping {
 public:
  virtual ~OperationMapping() = default;
  /// Writes this mapping's part of @p op from the APF sum @p a (APF units).
  virtual void apply(const Vec3& a, Operation& op) const = 0;
  /// True if apply() sets Operation::velocity (exactly one such mapping per controller).
  [[nodiscard]] virtual bool movesVehicle() const { return false; }
  /// Name used in scenario files and output columns.
  [[nodiscard]] virtual std::string name() const { return "mapping"; }
  /// Unit of the level this mapping writes ("" for the move mapping).
  [[nodiscard]] virtual std::string unit() const { return ""; }
};

/// Eq. 1 read with consistent units: D = G * A/|A|, G = min(|A|, V_max), with G a speed
/// in m/s (so |A| in APF units is read as m/s) and the next waypoint P_i + tau * D.
/// |A| below @ref MoveOptions::deadband gives zero velocity (the direction is undefined).
struct MoveOptions {
  double maxSpeed = 20.0;  ///< V_max, m/s (Sec. V)
  double deadband = 1e-9;  ///< |A| below this maps to "hold position", APF units
};

/// Pure function form of eq. 1: the commanded velocity (m/s) for APF sum @p a.
[[nodiscard]] Vec3 moveVelocity(const Vec3& a, const MoveOptions& o);

/// The default mapping: eq. 1.
class MoveMapping final : public OperationMapping {
 public:
  explicit MoveMapping(MoveOptions o = {}) : options_(o) {}
  void apply(const Vec3& a, Operation& op) const override { op.velocity = moveVelocity(a, options_); }
  [[nodiscard]] bool movesVehicle() const override { return true; }
  [[nodiscard]] std::string name() const override { return "move"; }
  [[nodiscard]] const MoveOptions& options() const { return options_; }

 private:
  MoveOptions options_;
};

/// A non-movement mapping (Sec. V-G, power control of a radio): the stronger the APF
/// sum, the more the UV is pulled/pushed, the more link margin it asks for. The level is
/// P = P_min + (P_max - P_min) * min(|A| / A_sat, 1), in dBm. Same decomposition as the
/// move mapping: magnitude of A -> level of an operation.
struct TxPowerOptions {
  double minDbm = 0.0;       ///< P_min, dBm, at |A| = 0
  double maxDbm = 20.0;      ///< P_max, dBm, at |A| >= A_sat (20 dBm = 100 mW, a common Wi-Fi limit)
  double saturation = 20.0;  ///< A_sat, APF units (default: the |A| at which the move mapping saturates)
};

/// Pure function form of the transmit-power mapping, dBm.
[[nodiscard]] double txPowerLevel(const Vec3& a, const TxPowerOptions& o);

class TxPowerMapping final : public OperationMapping {
 public:
  explicit TxPowerMapping(TxPowerOptions o = {}) : options_(o) {}
  void apply(const Vec3& a, Operation& op) const override { op.levels.push_back(txPowerLevel(a, options_)); }
  [[nodiscard]] std::string name() const override { return "tx_power"; }
  [[nodiscard]] std::string unit() const override { return "dBm"; }

 private:
  TxPowerOptions options_;
};

}  // namespace vmcs::swarm
