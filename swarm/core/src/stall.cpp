#include "vmcs/swarm/stall.hpp"

#include "vmcs/swarm/limits.hpp"
#include "vmcs/swarm/observation.hpp"
#include "vmcs/swarm/settings.hpp"

namespace vmcs::swarm {

void StallOptions::describe(SettingList& l) {
  l.real("window_s", window, "s", SettingRange::closed(0.05, 3600.0),
         "a UV with a goal that moved less than min_progress_m over this long is stalled (at least 10 steps)")
      .real("min_progress_m", minProgress, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "net displacement over window_s below which a UV with a goal is stalled");
}

bool hasGoal(const Observation& o) {
  if (o.load > 0.0) return true;
  if (o.load >= o.capacity * (1.0 - 1e-12)) return false;
  for (const TargetBroadcast& tb : o.targets)
    if (tb.remaining > 0.0) return true;
  return false;
}

StallDetector::StallDetector(const StallOptions& o)
    : o_(o),
      interval_(o.window / static_cast<double>(kSamples)),
      ring_(kSamples + 1, Vec3::Zero()),
      loads_(kSamples + 1, 0.0) {}

bool StallDetector::update(double t, const Vec3& position, double load, bool hasGoal) {
  if (!hasGoal) {
    goalSince_ = -1.0;
    count_ = 0;
    stalled_ = false;
    return false;
  }
  if (goalSince_ < 0.0) {
    goalSince_ = t;
    nextSample_ = t;
  }
  if (t + 1e-9 >= nextSample_) {  // the ring holds positions one interval apart
    ring_[next_] = position;
    loads_[next_] = load;
    next_ = (next_ + 1) % ring_.size();
    if (count_ < ring_.size()) ++count_;
    nextSample_ += interval_;
  }
  if (stalled_) {
    // A stall ends once the UV is min_progress away from where it began (and a new one then
    // needs a whole new window: no flicker while the old samples slide out).
    // Load moving (loading at a target, unloading) is progress too.
    if ((position - anchor_).norm() >= o_.minProgress || load != anchorLoad_) {
      stalled_ = false;
      nextSample_ = t + interval_;
      ring_[next_] = position;
      loads_[next_] = load;
      next_ = (next_ + 1) % ring_.size();
      count_ = 1;
    }
    return stalled_;
  }
  // Once a window of samples is in: compare with the one a window ago (the oldest).
  if (count_ == ring_.size() && (position - ring_[next_]).norm() < o_.minProgress && load == loads_[next_]) {
    stalled_ = true;
    anchor_ = position;
    anchorLoad_ = load;
    ++episodes_;
  }
  return stalled_;
}

}  // namespace vmcs::swarm
