#include "vmcs/swarm/faults.hpp"

#include "vmcs/swarm/limits.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vmcs::swarm {

void FaultOptions::describe(SettingList& l) {
  l.real("uv_failure_rate_per_s", failureRate, "1/s", SettingRange::closed(0.0, 1e3),
         "each working UV fails at this rate (exponential lifetimes); a failed UV stops for good")
      .textMap("failures_at_s", failuresAt, "UV id: time (s) at which it fails, e.g. {3: 12.5}")
      .real("message_loss", messageLoss, "", SettingRange::closed(0.0, 1.0),
            "probability that a message is lost on one link: a broadcast one neighbour misses, a command on one hop")
      .real("position_error_std_m", positionErrorStd, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "error of each UV's own position estimate per axis, drawn each step");
}

std::vector<std::pair<double, UvId>> FaultOptions::scheduledFailures(int numUvs) const {
  std::vector<std::pair<double, UvId>> out;
  for (const auto& [idText, timeText] : failuresAt) {
    const std::string field = "faults.failures_at_s." + mapping::quoteValue(idText);
    std::size_t used = 0;
    long long id = -1;
    double t = -1.0;
    try {
      id = std::stoll(idText, &used);
      if (used != idText.size()) id = -1;
    } catch (const std::exception&) {
      id = -1;
    }
    if (id < 0 || id >= numUvs)
      throw std::invalid_argument(field + ": expected a UV id in [0, " + std::to_string(numUvs - 1) + "] as the key");
    try {
      t = std::stod(timeText, &used);
      if (used != timeText.size()) t = -1.0;
    } catch (const std::exception&) {
      t = -1.0;
    }
    if (!std::isfinite(t) || t < 0.0)
      throw std::invalid_argument(field + ": expected a time >= 0 s, got '" + mapping::quoteValue(timeText) + "'");
    for (const auto& earlier : out)
      if (earlier.second == id)
        throw std::invalid_argument(field + ": UV " + std::to_string(id) +
                                    " is given twice (under two spellings of its id); keep one");
    out.emplace_back(t, static_cast<UvId>(id));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vmcs::swarm
