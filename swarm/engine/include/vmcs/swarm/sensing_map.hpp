#pragma once
/// @file
/// Occupancy the swarm senses itself (world.sensing_map): every UV inserts its ray scans
/// (hits and the free space along each ray) into its own map, and the station's map holds
/// what connected UVs reported over the real network: a UV without a route to the gateway
/// keeps its scans and they reach the station when it reconnects.
///
/// Thread-safety rule: one instance per simulation, used from its thread (after sensing).

#include "vmcs/mapping/sensed_map.hpp"
#include "vmcs/swarm/sensor.hpp"

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace vmcs::swarm {

class SensingMaps {
 public:
  /// @p resolution: voxel edge (m); @p priorPath: a map every map starts from ("" = all unknown).
  SensingMaps(int numUvs, double resolution, const std::string& priorPath);

  /// UV @p id made @p scan at @p time (s): into its own map and queued for the station, if a
  /// mapping scan is due (at most @p rateHz per UV; the rest are skipped).
  void record(UvId id, const SensorScan& scan, double time, double rateHz);
  /// Scans inserted into the UVs' maps so far.
  [[nodiscard]] long long inserted() const { return inserted_; }
  /// Hands the queued scans of every UV with a route to the gateway (@p trueHops > 0) to the
  /// station's map at @p time (s; the station map's cells remember it: occupiedCells()).
  void deliver(std::span<const int> trueHops, double time);

  [[nodiscard]] const mapping::SensedMap& station() const { return *station_; }
  [[nodiscard]] const mapping::SensedMap& uv(UvId id) const { return *uvs_[static_cast<std::size_t>(id)]; }
  [[nodiscard]] int numUvs() const { return static_cast<int>(uvs_.size()); }
  /// Scans delivered to the station so far, and queued (sensed, not yet delivered).
  [[nodiscard]] long long delivered() const { return delivered_; }
  [[nodiscard]] long long pending() const;
  /// The station map's known volume (m^3), recomputed only after deliveries.
  [[nodiscard]] double stationVolume() const;
  /// Writes the station's map and every UV's as .bt files into @p dir
  /// (sensed_station.bt, sensed_uv0.bt, ...).
  void write(const std::string& dir) const;

 private:
  std::vector<std::unique_ptr<mapping::SensedMap>> uvs_;
  std::unique_ptr<mapping::SensedMap> station_;
  std::vector<std::vector<SensorScan>> queued_;
  std::vector<double> nextDue_;  // per UV, s
  long long delivered_ = 0, inserted_ = 0;
  mutable double stationVolume_ = 0.0;
  mutable bool volumeStale_ = true;
};

}  // namespace vmcs::swarm
