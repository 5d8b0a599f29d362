#include "vmcs/swarm/ray_sensor.hpp"

#include "vmcs/swarm/limits.hpp"

#include <cmath>
#include <stdexcept>

namespace vmcs::swarm {

RayPattern makeRayPattern(const RaySensorOptions& o) {
  RayPattern p;
  const int h = o.horizontalRays, v = o.verticalRays;
  if (h < 1 || v < 1) throw std::invalid_argument("sensor: expected at least one ray in each direction");
  const double deg = M_PI / 180.0;
  std::vector<double> solid;  // relative solid angle of each ray
  if (o.pattern == "sphere") {
    const int n = h * v;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < n; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / n;
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      p.directions.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
      solid.push_back(1.0);  // equal-area cells
    }
  } else if (o.pattern == "grid") {
    const double fh = o.fovHorizontalDeg * deg, fv = o.fovVerticalDeg * deg;
    const bool full = o.fovHorizontalDeg >= 360.0 - 1e-9;
    for (int j = 0; j < v; ++j) {
      const double el = v == 1 ? 0.0 : -0.5 * fv + fv * (j + 0.5) / v;
      for (int i = 0; i < h; ++i) {
        const double az = full ? 2.0 * M_PI * i / h : (h == 1 ? 0.0 : -0.5 * fh + fh * (i + 0.5) / h);
        p.directions.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        solid.push_back(std::cos(el));  // a grid cell's solid angle shrinks with cos(elevation)
      }
    }
  } else {
    throw std::invalid_argument("sensor.pattern: expected grid or sphere, got '" + o.pattern + "'");
  }
  double sum = 0.0;
  for (double s : solid) sum += s;
  for (double s : solid) p.weights.push_back(o.referenceRays * s / sum);
  return p;
}

RaySensor::RaySensor(const mapping::Environment& env, RaySensorOptions options, double range, int numUvs,
                     std::uint64_t seed)
    : env_(env),
      options_(std::move(options)),
      range_(range),
      pattern_(makeRayPattern(options_)),
      period_(1.0 / options_.rateHz) {
  if (!(range_ > 0.0)) throw std::invalid_argument("sensor.range_m: expected > 0");
  const auto n = static_cast<std::size_t>(numUvs);
  nextScan_.resize(n);
  hits_.resize(n);
  raysCast_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    // Stagger first scans over one period so the work is spread over the steps.
    nextScan_[i] = period_ * static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(n, 1));
    noise_.push_back(makeStream(seed, streams::kSensor, i));
  }
}

namespace {
/// Where the ray from @p p along unit @p d leaves @p box, capped at @p range (m): a ray that
/// leaves the world sensed nothing beyond it.
double exitRange(const mapping::Aabb& box, const Vec3& p, const Vec3& d, double range) {
  double t = range;
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1e-300) t = std::min(t, (box.max[a] - p[a]) / d[a]);
    if (d[a] < -1e-300) t = std::min(t, (box.min[a] - p[a]) / d[a]);
  }
  return std::max(0.0, t);
}
}  // namespace

void RaySensor::keepScans(bool on) {
  keepScans_ = on;
  scans_.assign(hits_.size(), SensorScan{});
  fresh_.assign(hits_.size(), 0);
}

const SensorScan* RaySensor::lastScan(UvId id) const {
  const auto i = static_cast<std::size_t>(id);
  return keepScans_ && fresh_[i] != 0 ? &scans_[i] : nullptr;
}

long long RaySensor::raysCast() const {
  long long total = 0;
  for (const long long c : raysCast_) total += c;
  return total;
}

void RaySensor::sense(UvId id, const Vec3& position, double time, std::vector<WeightedPoint>& out) {
  const auto i = static_cast<std::size_t>(id);
  if (keepScans_) fresh_[i] = 0;
  if (time + 1e-12 >= nextScan_[i]) {
    while (nextScan_[i] <= time + 1e-12) nextScan_[i] += period_;
    auto& hits = hits_[i];
    hits.clear();
    SensorScan* kept = nullptr;
    mapping::Aabb box;  // where misses end: the world box (read once per scan)
    if (keepScans_) {
      box = env_.bounds();
      kept = &scans_[i];
      kept->origin = position;
      kept->range = range_;
      kept->hits.clear();
      kept->missEnds.clear();
      fresh_[i] = 1;
    }
    // Far from every obstacle no ray can hit within range: skip the scan (every ray a miss).
    if (env_.clearance(position) > range_ + 1.0) {
      if (kept != nullptr)
        for (const Vec3& d : pattern_.directions)
          kept->missEnds.emplace_back(position + exitRange(box, position, d, range_) * d);
      out.insert(out.end(), hits.begin(), hits.end());
      return;
    }
    std::normal_distribution<double> noise(0.0, options_.noiseStd);
    for (std::size_t r = 0; r < pattern_.directions.size(); ++r) {
      const Vec3& d = pattern_.directions[r];
      const auto hit = env_.castRay(position, d, range_);
      ++raysCast_[i];
      if (!hit) {
        if (kept != nullptr) kept->missEnds.emplace_back(position + exitRange(box, position, d, range_) * d);
        continue;
      }
      double range = hit->range;
      if (options_.noiseStd > 0.0) range = std::max(0.0, range + noise(noise_[i]));
      if (range < range_) {
        hits.push_back({position + range * d, pattern_.weights[r]});
        if (kept != nullptr) kept->hits.emplace_back(position + range * d);
      } else if (kept != nullptr) {
        kept->missEnds.emplace_back(position + exitRange(box, position, d, range_) * d);
      }
    }
  }
  out.insert(out.end(), hits_[i].begin(), hits_[i].end());
}

}  // namespace vmcs::swarm
