#pragma once
/// @file
/// Stall detection a UV runs on its own observation (no global view): it has a goal (a target
/// with remaining load heard, or load to bring home) and its position has not progressed by
/// stall.min_progress_m over the last stall.window_s. The simulator runs one per UV for every
/// scheme and reports stalls in summary.json (StallMetrics); an escape method may run its own.
///
/// Thread-safety rule: a detector is one UV's state, used from the thread that steps it.

#include "vmcs/swarm/types.hpp"

#include <cstddef>
#include <vector>

namespace vmcs::swarm {

class SettingList;

struct Observation;

/// Whether the UV of @p o has a goal by what it knows: a target with remaining load heard while
/// it can still load, or load to bring home.
[[nodiscard]] bool hasGoal(const Observation& o);

/// Scenario block `stall:`.
struct StallOptions {
  double window = 5.0;       ///< s: progress is measured over this much time
  double minProgress = 1.0;  ///< m: less net displacement than this over the window is a stall
  void describe(SettingList& l);
};

/// One UV's detector. Positions are sampled every window / kSamples; a stall starts when the
/// UV has had a goal for a whole window and its displacement from the sample one window ago
/// is below minProgress and its load has not changed, and ends when the UV is minProgress away
/// from where the stall began or its load changed (or the goal is gone); the next stall then
/// needs a whole new window.
class StallDetector {
 public:
  static constexpr std::size_t kSamples = 10;
  explicit StallDetector(const StallOptions& o = {});
  /// One control step at time @p t (s): where the UV believes it is, its load (load units:
  /// load changing hands is progress, not a stall), whether it has a goal. Returns whether it
  /// is stalled now.
  bool update(double t, const Vec3& position, double load, bool hasGoal);
  [[nodiscard]] bool stalled() const { return stalled_; }
  /// Stalls started so far.
  [[nodiscard]] long long episodes() const { return episodes_; }

 private:
  StallOptions o_;
  double interval_;
  std::vector<Vec3> ring_;     // the last kSamples + 1 samples, oldest first once full
  std::vector<double> loads_;  // the load at each sample
  std::size_t next_ = 0, count_ = 0;
  double nextSample_ = 0.0;
  double goalSince_ = -1.0;  // s; -1: no goal
  bool stalled_ = false;
  Vec3 anchor_ = Vec3::Zero();  // where the current stall began
  double anchorLoad_ = 0.0;
  long long episodes_ = 0;
};

}  // namespace vmcs::swarm
