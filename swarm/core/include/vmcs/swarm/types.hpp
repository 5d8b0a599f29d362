#pragma once
/// @file
/// Basic types shared by the swarm module.

#include "vmcs/mapping/environment.hpp"

#include <cstdint>
#include <random>

namespace vmcs::swarm {

using mapping::Vec3;

/// Index of a UV in the swarm, 0-based.
using UvId = std::int32_t;
/// Index of a mission target, 0-based, in spawn order.
using TargetId = std::int32_t;

/// Node id of the gateway in next-hop sets (UVs use their UvId >= 0).
inline constexpr std::int32_t kGatewayNode = -1;

/// The pseudo-random generator every random draw comes from.
using Rng = std::mt19937_64;

/// A generator for one purpose/stream derived from the scenario seed. Streams are
/// independent of each other and of the order or thread in which they are used.
[[nodiscard]] Rng makeStream(std::uint64_t seed, std::uint64_t stream, std::uint64_t substream = 0);

/// One draw from U[0, 1) taking one word of @p rng: the 64-bit word scaled by 2^-64 (so
/// rounded to nearest), and the largest double below 1 if that rounds up to 1. The same
/// value std::uniform_real_distribution<double>(0, 1) gives with libstdc++ for this engine,
/// without its per-call long-double setup (the VMCS agent draws once per UV and step).
[[nodiscard]] inline double unitDraw(Rng& rng) {
  static_assert(Rng::min() == 0 && Rng::max() == ~std::uint64_t{0}, "unitDraw expects a full 64-bit engine");
  const double u = static_cast<double>(rng()) * 0x1p-64;
  return u < 1.0 ? u : 0x1.fffffffffffffp-1;
}

/// Stream ids (second argument of makeStream).
namespace streams {
inline constexpr std::uint64_t kPlacement = 1;      ///< UV start positions
inline constexpr std::uint64_t kTargets = 2;        ///< target positions and loads
inline constexpr std::uint64_t kUvDecision = 3;     ///< per-UV decision draws (substream = UvId)
inline constexpr std::uint64_t kController = 4;     ///< a centralized controller's draws
inline constexpr std::uint64_t kSensor = 5;         ///< per-UV sensor noise (substream = UvId)
inline constexpr std::uint64_t kPlanner = 6;        ///< OMPL seed of each planning query (substream = query index)
inline constexpr std::uint64_t kFailures = 7;       ///< faults: UV failure draws (substream = UvId)
inline constexpr std::uint64_t kBroadcastLoss = 8;  ///< faults: lost broadcasts (substream = receiving UvId)
inline constexpr std::uint64_t kPositionError = 9;  ///< faults: position error (substream = UvId)
inline constexpr std::uint64_t kCommandLoss = 10;   ///< faults: lost station commands
inline constexpr std::uint64_t kPlannerSampler =
    11;                                          ///< a query's later OMPL samplers (seed = query seed, substream = k)
inline constexpr std::uint64_t kBenchRays = 77;  ///< vmcs bench --sensing: ray origins and directions
inline constexpr std::uint64_t kBenchQueries = 91;            ///< vmcs bench --planning: query endpoints
inline constexpr std::uint64_t kSweepRuns = 0x5377656570ULL;  ///< sweep run seeds ("Sweep"; substream = run number)
}  // namespace streams

}  // namespace vmcs::swarm
