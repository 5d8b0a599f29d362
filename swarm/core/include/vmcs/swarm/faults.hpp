#pragma once
/// @file
/// Faults injected into a mission (scenario section `faults:`): UV failures, lost
/// broadcasts and commands, and position error. Every draw comes from the scenario seed's
/// kFaults streams, so a faulty run is as reproducible as a clean one. With the defaults
/// (all zero, no failures listed) nothing is drawn and runs are bit-identical to a build
/// without faults.

#include "vmcs/swarm/settings.hpp"
#include "vmcs/swarm/types.hpp"

#include <map>
#include <string>
#include <vector>

namespace vmcs::swarm {

/// What can go wrong, and how often (docs/model.md, "Faults").
struct FaultOptions {
  /// Each working UV fails in a step with probability 1 - exp(-rate * tau): exponential
  /// lifetimes of mean 1 / rate, 1/s. A failed UV stops where it is, for good.
  double failureRate = 0.0;
  /// Failures at given times: UV id -> time (s), as text ("3": "12.5").
  std::map<std::string, std::string> failuresAt;
  /// Probability that one message is lost on one link, for every scheme's messages: a UV's
  /// broadcast (position and topology state) as one neighbour hears it in one step
  /// (independent per receiver, sender and step), and a station command on each hop it
  /// crosses (a command crossing h hops arrives with probability (1 - p)^h).
  double messageLoss = 0.0;
  /// Standard deviation of the error of what a UV believes (and broadcasts, and reports to
  /// the station) of its own position, per axis, drawn anew each step, m.
  double positionErrorStd = 0.0;

  void describe(SettingList& l);
  /// Failures at given times, parsed and checked against @p numUvs (throws
  /// std::invalid_argument naming faults.failures_at_s). Sorted by time, then id.
  [[nodiscard]] std::vector<std::pair<double, UvId>> scheduledFailures(int numUvs) const;
  /// True when any fault is configured (otherwise the simulator skips every fault path).
  [[nodiscard]] bool any() const {
    return failureRate > 0.0 || !failuresAt.empty() || messageLoss > 0.0 || positionErrorStd > 0.0;
  }
};

}  // namespace vmcs::swarm
