#pragma once
/// @file
/// What a run reports: the load ledger, the rows of timeseries.csv and uvs.csv, and the
/// summary.json contract (docs/outputs.md documents every field).

#include "vmcs/swarm/broadcast.hpp"
#include "vmcs/swarm/types.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vmcs::swarm {

/// Where all load is: spawned == remaining + carried + delivered at every step.
struct LoadLedger {
  double spawned = 0.0;
  double remaining = 0.0;
  double carried = 0.0;
  double delivered = 0.0;
  double lost = 0.0;  ///< carried by UVs when they failed (faults); never delivered
};

/// One row of timeseries.csv.
struct TimeSample {
  double time = 0.0;                   ///< s
  LoadLedger load;                     ///< load units
  int activeTargets = 0;               ///< targets with R_k > 0
  double connectedFraction = 0.0;      ///< UVs with a route to the gateway / N
  double minUvDistance = 0.0;          ///< min over UVs of the distance to the nearest other UV, m
  double meanTrueHops = 0.0;           ///< mean real hop count over connected UVs
  double meanSpeed = 0.0;              ///< m/s
  int topologyChanges = 0;             ///< next-hop-set changes since the previous row
  std::optional<double> mappedVolume;  ///< m^3 the station's sensed map knows (world.sensing_map)
};

/// One row of uvs.csv (per UV).
struct UvSample {
  double time = 0.0;  ///< s
  UvId uv = 0;
  Vec3 position = Vec3::Zero();
  double load = 0.0;
  double collected = 0.0;
  double delivered = 0.0;
  double nearestUvDistance = 0.0;  ///< m (+inf with one UV)
  int trueHops = -1;               ///< real hop count, -1 = no route
  int believedHops = 0;            ///< c as broadcast
  HopSet nextHops;                 ///< H as broadcast
  std::vector<double> levels;      ///< non-movement mapping levels
};

/// The summary.json contract (docs/outputs.md documents every field).
struct RunSummary {
  std::string scheme;
  std::uint64_t seed = 0;
  int numUvs = 0;
  int numTargets = 0;  ///< targets spawned
  bool completed = false;
  std::optional<double> completionTime;    ///< s, by the scenario's completion rule
  std::optional<double> targetsEmptyTime;  ///< s, all targets empty (the paper's metric)
  std::optional<double> allDeliveredTime;  ///< s, all load unloaded
  std::string completionRule;
  std::string endReason;  ///< "completed" | "timeout" | "duration" | "wall_budget" (time.max_wall_s)
  double totalLoad = 0.0, deliveredLoad = 0.0, carriedLoad = 0.0, remainingLoad = 0.0;
  double minUvDistance = 0.0;                     ///< m, over the whole run
  std::optional<double> minUvDistanceAfterSpawn;  ///< m, from the first target spawn on
  double connectivityFraction = 0.0;              ///< connected UV-steps / all UV-steps
  double jainFairness = 0.0;                      ///< Jain's index over per-UV collected load
  double simTime = 0.0, wallTime = 0.0;           ///< s
  /// s: CPU time of the thread that ran the loop. Unlike wallTime it does not count time
  /// spent waiting (for the CPU, or for another run's OMPL query in a parallel sweep).
  double cpuTime = 0.0;
  long long steps = 0;
  long long topologyChanges = 0;
  double meanDistanceFlown = 0.0;  ///< m per UV
  double meanNeighbors = 0.0;      ///< UVs within radio range of a UV, mean over UV-steps
  std::vector<double> perUvCollected, perUvDelivered;
  std::vector<std::pair<std::string, double>> meanLevels;  ///< per channel "name_unit", mean over UV-steps
  long long collisions = 0;                                ///< UV-obstacle collision events (a UV entering collision)
  long long collisionUvSteps = 0;                          ///< UV-steps spent in collision
  std::optional<double> firstCollisionTime;                ///< s
  std::optional<double>
      minObstacleClearance;  ///< m, body surface to obstacle surface (0 in collision); null without obstacles
  long long uvContacts = 0;  ///< UV-UV contact events (two bodies overlapping)
  long long raysCast = 0;    ///< sensor rays cast
  long long linkChecks = 0;  ///< segment walks of the link model (network.link_model; 0 for disk)
  /// world.sensing_map: volume the station's map knows at the end (m^3), scans inserted into the
  /// UVs' maps, and scans still waiting for a route to reach the station.
  std::optional<double> stationMappedVolume;
  long long sensingScans = 0, sensingScansPending = 0;
  /// UV-steps in which a UV stalled: applied speed below kStallSpeed while some target
  /// had load left, and it neither loaded nor unloaded in that step (an APF equilibrium
  /// or a UV held by its scheme).
  long long stalledUvSteps = 0;
  /// UV-seconds full UVs (load >= C_max) spent not unloading: flying home, or stuck.
  double fullNotUnloadingUvSeconds = 0.0;
  /// Continuous schedules only (else unset): the load units/s the targets bring, and the
  /// round-trip bound of what the swarm can deliver (throughput.hpp).
  std::optional<double> arrivalRate, throughputBound;
  /// Faults (faults.hpp): UVs that failed, the load they carried then (lost, never
  /// delivered), broadcasts a neighbour missed, station commands lost on the way.
  int failedUvs = 0;
  /// world.on_collision: crash: UVs that crashed (failed where they hit; their load is in lostLoad).
  int crashedUvs = 0;
  double lostLoad = 0.0;
  long long broadcastsLost = 0, commandsLost = 0;
  /// Stalls each UV detected on its own observation (stall.hpp): episodes, and UV-seconds spent
  /// stalled.
  long long stalls = 0;
  double stalledUvSeconds = 0.0;
  /// What the scheme counts of its own work (Controller::counters()), by name; often empty.
  std::vector<std::pair<std::string, long long>> schemeCounters;
};

/// m/s: a UV moving slower than this while targets are live counts as stalled (one
/// hundredth of the paper's V_max: well below any useful flight, above rounding).
inline constexpr double kStallSpeed = 0.2;

}  // namespace vmcs::swarm
