#include "metrics.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>

namespace vmcs::service {

namespace {
std::string escapeLabel(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}
}  // namespace

void Metrics::record(const std::string& method, const std::string& route, int status, double seconds) {
  const std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{method, route, status}];
  Histogram& h = latency_[route];
  for (std::size_t i = 0; i < kBuckets.size(); ++i)
    if (seconds <= kBuckets[i]) ++h.counts[i];  // cumulative, as Prometheus buckets are
  ++h.count;
  h.sum += seconds;
}

void Metrics::recordPlan(const std::string& planner, bool solved) {
  const std::lock_guard<std::mutex> lock(mutex_);
  ++plans_[{planner, solved}];
}

std::uint64_t Metrics::countStatus(int status) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::uint64_t n = 0;
  for (const auto& [k, v] : requests_)
    if (std::get<2>(k) == status) n += v;
  return n;
}

std::string Metrics::exposition(
    const std::vector<std::tuple<std::string, std::string, std::vector<std::pair<std::string, double>>>>& gauges)
    const {
  std::ostringstream os;
  os.precision(17);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    os << "# HELP vmcs_http_requests_total HTTP requests answered, by method, route pattern and status.\n"
          "# TYPE vmcs_http_requests_total counter\n";
    for (const auto& [k, v] : requests_) {
      os << "vmcs_http_requests_total{method=\"" << escapeLabel(std::get<0>(k)) << "\",route=\""
         << escapeLabel(std::get<1>(k)) << "\",status=\"" << std::get<2>(k) << "\"} " << v << "\n";
    }
    os << "# HELP vmcs_http_request_duration_seconds Time from the request's arrival at its handler to the answer.\n"
          "# TYPE vmcs_http_request_duration_seconds histogram\n";
    for (const auto& [route, h] : latency_) {
      const std::string r = escapeLabel(route);
      for (std::size_t i = 0; i < kBuckets.size(); ++i) {
        std::ostringstream le;  // "0.0025", not its 17-digit binary neighbour
        le << kBuckets[i];
        os << "vmcs_http_request_duration_seconds_bucket{route=\"" << r << "\",le=\"" << le.str() << "\"} "
           << h.counts[i] << "\n";
      }
      os << "vmcs_http_request_duration_seconds_bucket{route=\"" << r << "\",le=\"+Inf\"} " << h.count << "\n";
      os << "vmcs_http_request_duration_seconds_sum{route=\"" << r << "\"} " << h.sum << "\n";
      os << "vmcs_http_request_duration_seconds_count{route=\"" << r << "\"} " << h.count << "\n";
    }
    os << "# HELP vmcs_plans_total Plan queries answered (single and batch), by planner and outcome.\n"
          "# TYPE vmcs_plans_total counter\n";
    for (const auto& [k, v] : plans_) {
      os << "vmcs_plans_total{planner=\"" << escapeLabel(k.first) << "\",solved=\"" << (k.second ? "true" : "false")
         << "\"} " << v << "\n";
    }
  }
  for (const auto& [name, help, values] : gauges) {
    os << "# HELP " << name << " " << help << "\n# TYPE " << name << " gauge\n";
    for (const auto& [labels, v] : values) os << name << labels << " " << v << "\n";
  }
  return os.str();
}

std::uint64_t residentBytes() {
  std::ifstream f("/proc/self/statm");
  std::uint64_t pages = 0, resident = 0;
  if (!(f >> pages >> resident)) return 0;
  return resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

}  // namespace vmcs::service
