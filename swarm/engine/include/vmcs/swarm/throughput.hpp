#pragma once
/// @file
/// How much load a swarm can deliver per second: the round-trip bound of docs/model.md
/// ("Throughput bound"). A continuous schedule whose arrival rate exceeds it piles up
/// targets for any controller.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/scenario.hpp"

namespace vmcs::swarm {

/// Mean distance (m) from the station to a target placed as the simulator places targets:
/// uniform in the world box shrunk by mission.target_margin_m, only where a body with the
/// placement clearance fits (env.isFree). Computed on a deterministic grid of cell
/// centres (@p cellsPerAxis along x and y, half as many along z, at least 2), not drawn:
/// the same scenario and world always give the same number. NaN if no grid point is free.
[[nodiscard]] double meanStationTargetDistance(const Scenario& s, const mapping::Environment& env,
                                               int cellsPerAxis = 32);

/// The terms of the bound, for reports.
struct ThroughputBound {
  double meanDistance = 0.0;  ///< m, station to target (meanStationTargetDistance)
  double tripTime = 0.0;      ///< s: 2 (d - pickup - station)^+ / V_max + C_max / transfer rate
  double perUv = 0.0;         ///< load units/s one UV can deliver: C_max / tripTime
  double swarm = 0.0;         ///< load units/s all |N| UVs can deliver: |N| * perUv
};

/// The round-trip bound: a UV delivers at most C_max per trip, and a trip to a target at
/// the mean distance d takes at least the flight there and back at V_max (less the pickup
/// and station distances, within which load moves without flying) plus the loading time
/// C_max / rate (unloading is instant). It is a mean-field figure, not a strict bound:
/// a swarm that serves the nearest targets first flies shorter trips than the mean.
[[nodiscard]] ThroughputBound throughputBound(int uvs, double capacity, double maxSpeed, double transferRate,
                                              double meanDistance, double pickupDistance, double stationDistance);

/// The bound for the scenario's swarm in @p env.
[[nodiscard]] ThroughputBound throughputBound(const Scenario& s, const mapping::Environment& env);

/// Load units/s a continuous schedule brings: the mean target load (load_min + load_max) / 2
/// every interval_s. 0 for a batch schedule.
[[nodiscard]] double arrivalRate(const Scenario& s);

}  // namespace vmcs::swarm
