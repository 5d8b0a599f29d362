#pragma once
// Request counters and latency histograms in Prometheus' text exposition format.

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

namespace vmcs::service {

/// Thread-safety rule: every method may be called from any thread (one mutex).
class Metrics {
 public:
  /// Upper bounds (s) of the latency histogram's buckets (+Inf is implied).
  static constexpr std::array<double, 13> kBuckets{0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
                                                   0.25,  0.5,    1.0,   2.5,  5.0,   10.0};

  /// One answered request: @p route is the route pattern ("/v1/plan"), not the path.
  void record(const std::string& method, const std::string& route, int status, double seconds);
  /// One plan query answered (solved or not), by planner.
  void recordPlan(const std::string& planner, bool solved);
  /// The exposition text: the counters here plus @p gauges (name -> value lines already
  /// formatted as "name{labels} value" per entry, with one HELP/TYPE header per name).
  [[nodiscard]] std::string exposition(
      const std::vector<std::tuple<std::string, std::string, std::vector<std::pair<std::string, double>>>>& gauges)
      const;
  /// Requests answered with @p status so far (for tests and the soak's 5xx count).
  [[nodiscard]] std::uint64_t countStatus(int status) const;

 private:
  struct Histogram {
    std::array<std::uint64_t, kBuckets.size()> counts{};
    std::uint64_t count = 0;
    double sum = 0.0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;  // (method, route, status)
  std::map<std::string, Histogram> latency_;                                     // by route
  std::map<std::pair<std::string, bool>, std::uint64_t> plans_;
};

/// Resident set size of this process, bytes (0 where /proc is not there).
[[nodiscard]] std::uint64_t residentBytes();

}  // namespace vmcs::service
