#include "vmcs/swarm/sensing_map.hpp"

namespace vmcs::swarm {

namespace {
std::unique_ptr<mapping::SensedMap> makeMap(double resolution, const std::string& prior) {
  return prior.empty() ? std::make_unique<mapping::SensedMap>(resolution) : mapping::SensedMap::fromPrior(prior);
}
}  // namespace

SensingMaps::SensingMaps(int numUvs, double resolution, const std::string& priorPath)
    : station_(makeMap(resolution, priorPath)),
      queued_(static_cast<std::size_t>(numUvs)),
      nextDue_(static_cast<std::size_t>(numUvs), 0.0) {
  for (int i = 0; i < numUvs; ++i) uvs_.push_back(makeMap(resolution, priorPath));
  station_->trackOccupiedTimes();  // for recordings: when the station learnt each obstacle cell
}

void SensingMaps::record(UvId id, const SensorScan& scan, double time, double rateHz) {
  const auto i = static_cast<std::size_t>(id);
  if (time + 1e-12 < nextDue_[i]) return;
  nextDue_[i] = time + 1.0 / rateHz;
  uvs_[i]->insertScan(scan.origin, scan.hits, scan.missEnds, scan.range, time);
  ++inserted_;
  queued_[i].push_back(scan);
}

void SensingMaps::deliver(std::span<const int> trueHops, double time) {
  for (std::size_t i = 0; i < queued_.size(); ++i) {
    if (queued_[i].empty() || i >= trueHops.size() || trueHops[i] <= 0) continue;
    for (const SensorScan& s : queued_[i]) station_->insertScan(s.origin, s.hits, s.missEnds, s.range, time);
    delivered_ += static_cast<long long>(queued_[i].size());
    volumeStale_ = true;
    queued_[i].clear();
  }
}

double SensingMaps::stationVolume() const {
  if (volumeStale_) {
    stationVolume_ = station_->knownVolume();
    volumeStale_ = false;
  }
  return stationVolume_;
}

void SensingMaps::write(const std::string& dir) const {
  station_->write(dir + "/sensed_station.bt");
  for (std::size_t i = 0; i < uvs_.size(); ++i) uvs_[i]->write(dir + "/sensed_uv" + std::to_string(i) + ".bt");
}

long long SensingMaps::pending() const {
  long long n = 0;
  for (const auto& q : queued_) n += static_cast<long long>(q.size());
  return n;
}

}  // namespace vmcs::swarm
