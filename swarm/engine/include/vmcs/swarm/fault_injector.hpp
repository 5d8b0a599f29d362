#pragma once
/// @file
/// The faults of a mission as they strike (faults.hpp configures them): UV failures,
/// broadcasts lost on their way to each receiver, and the error of what each UV believes
/// of its own position. One stage of the simulator (simulator.hpp). With no fault
/// configured on() is false, nothing is drawn and every vector is empty.
///
/// Thread-safety rule: used from the simulator's thread only.

#include "vmcs/swarm/faults.hpp"
#include "vmcs/swarm/state.hpp"

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace vmcs::swarm {

class FaultInjector {
 public:
  /// Faults @p o for @p numUvs UVs stepped every @p dt s; draws come from @p seed's fault
  /// streams, one per UV. @p crashes: collisions crash UVs (world.on_collision: crash), so
  /// UVs can fail even with no fault configured.
  FaultInjector(const FaultOptions& o, std::uint64_t seed, int numUvs, double dt, bool crashes = false);

  /// True when any fault is configured, or collisions crash UVs.
  [[nodiscard]] bool on() const { return on_; }
  /// Fails the UVs due at time @p t (s): scheduled failures, then random ones. A failed UV
  /// stops and its load is counted lost.
  void failDue(double t, std::vector<UvState>& uvs);
  /// Fails UV @p i where it is because it collided (world.on_collision: crash): as a fault
  /// fails it, counted in crashedCount() instead of failedCount(). Nothing if it has failed.
  /// Needs crashes on.
  void crash(std::size_t i, std::vector<UvState>& uvs);
  /// What each UV at @p positions (m) believes of itself this step (believed()).
  void believe(std::span<const Vec3> positions);
  /// The real graph @p offs / @p ids / @p dist2 (CSR, from both ends) without failed UVs
  /// (graphOffsets(), graphIds()), and what each UV heard of it (heard(), heardDist2()).
  void filter(std::span<const std::size_t> offs, std::span<const int> ids, std::span<const double> dist2);

  /// Per UV: whether it has failed.
  [[nodiscard]] bool failed(std::size_t i) const { return on_ && failed_[i] != 0; }
  /// Per UV: 1 once it has failed; empty when no fault is configured.
  [[nodiscard]] const std::vector<std::uint8_t>& failedFlags() const { return failed_; }
  /// What each UV believes of its position, m (index = UvId).
  [[nodiscard]] const std::vector<Vec3>& believed() const { return believed_; }
  [[nodiscard]] std::span<const std::size_t> graphOffsets() const { return graphOffsets_; }
  [[nodiscard]] std::span<const int> graphIds() const { return graphIds_; }
  /// The neighbours UV @p i heard this step, and their squared distances (m^2).
  [[nodiscard]] std::span<const int> heard(std::size_t i) const {
    return {heardIds_.data() + heardOffsets_[i], heardOffsets_[i + 1] - heardOffsets_[i]};
  }
  [[nodiscard]] std::span<const double> heardDist2(std::size_t i) const {
    return {heardDist2_.data() + heardOffsets_[i], heardOffsets_[i + 1] - heardOffsets_[i]};
  }
  /// True when positions carry error (broadcast distances must come from beliefs).
  [[nodiscard]] bool positionError() const { return o_.positionErrorStd > 0.0; }

  [[nodiscard]] double lostLoad() const { return lostLoad_; }
  [[nodiscard]] int failedCount() const { return failedCount_; }
  [[nodiscard]] int crashedCount() const { return crashedCount_; }
  [[nodiscard]] long long broadcastsLost() const { return broadcastsLost_; }

 private:
  /// Fails UV @p i (once): it stops, its load is counted lost, @p count counts it.
  void stop(std::size_t i, std::vector<UvState>& uvs, int& count);
  FaultOptions o_;
  double dt_;
  bool on_;
  std::vector<std::uint8_t> failed_;                // 1 once a UV has failed
  std::vector<std::pair<double, UvId>> scheduled_;  // faults.failures_at_s, by time
  std::size_t nextScheduled_ = 0;
  std::vector<Rng> failureRng_, lossRng_, positionRng_;  // per UV
  std::vector<Vec3> believed_;                           // what each UV believes of its position, m
  std::vector<std::size_t> graphOffsets_, heardOffsets_;
  std::vector<int> graphIds_, heardIds_;  // real links without failed UVs; what each UV heard
  std::vector<double> heardDist2_;
  double lostLoad_ = 0.0;
  int failedCount_ = 0;
  int crashedCount_ = 0;
  long long broadcastsLost_ = 0;
};

}  // namespace vmcs::swarm
