#pragma once
/// @file
/// Upper bounds of what a scenario may ask for. Validation checks each one (products in
/// 64-bit arithmetic), so a scenario that would exhaust memory, run for ever or overflow a
/// double is refused as an input error, with the bound in the message. docs/reliability.md
/// lists them; a test holds the list and these numbers equal.

#include <cstdint>

namespace vmcs::swarm::limits {

inline constexpr double kMaxLength = 1e6;                      ///< m: world sides, ranges, distances, radii
inline constexpr double kMaxSpeed = 1e4;                       ///< m/s: V_max
inline constexpr double kMaxLoad = 1e12;                       ///< load units (target loads, capacity) and load units/s
inline constexpr double kMaxGain = 1e9;                        ///< G_c, G_m, G_n (eq. 2)
inline constexpr double kMaxSteps = 1e9;                       ///< time.timeout_s / time.step_s
inline constexpr std::int64_t kMaxUvs = 100'000;               ///< uvs.count
inline constexpr std::int64_t kMaxTargets = 100'000;           ///< targets in one run (batch: |M|; continuous: spawned)
inline constexpr std::int64_t kMaxUvTargetPairs = 10'000'000;  ///< UVs x targets: work of one step
inline constexpr std::int64_t kMaxRaysPerAxis = 4'096;         ///< sensor.horizontal_rays, sensor.vertical_rays
inline constexpr std::int64_t kMaxRaysPerScan = 65'536;        ///< horizontal x vertical
inline constexpr std::int64_t kMaxUvRays = 10'000'000;         ///< UVs x rays per scan: work of one scan round
inline constexpr std::int64_t kMaxRunsPerExperiment = 1'000'000;  ///< seeds x schemes x parameter combinations
/// UVs x steps: the work of a whole run (about 8 hours at 300 ns per UV-step).
inline constexpr double kMaxUvSteps = 1e11;
/// Bytes of time series a run may hold (estimatedSeriesBytes: timeseries.csv and uvs.csv rows), 4 GiB.
inline constexpr std::uint64_t kMaxSeriesBytes = 4ULL << 30;
/// Bound of |A| (eq. 2) over every state, from potentialBound(): sums of terms within it
/// stay below DBL_MAX (1.8e308), so no component becomes infinite or NaN.
inline constexpr double kMaxPotential = 1e308;

}  // namespace vmcs::swarm::limits
