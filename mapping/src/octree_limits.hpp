#pragma once
// What OctoMap can hold, checked before a conversion inserts anything (point_cloud.cpp,
// scan_set.cpp): one rule and one message each.
#include "vmcs/mapping/environment.hpp"

#include <stdexcept>
#include <string>

namespace vmcs::mapping::octree_limits {

/// Throws std::invalid_argument unless @p resolution is a voxel edge in [1e-3, 100] m.
inline void checkResolution(double resolution) {
  if (!(resolution >= 1e-3 && resolution <= 100.0))
    throw std::invalid_argument("--resolution: expected a voxel edge in [0.001, 100] m, got " +
                                formatNumber(resolution));
}

/// OctoMap's keys are 16 bits per axis around the origin: coordinates beyond ±32767 cells
/// cannot be stored (OctoMap would drop the point with an error message). m.
inline double reach(double resolution) { return 32767.0 * resolution; }

/// The end of a message for a point beyond reach(): "the ±R m an OctoMap of resolution r m
/// can hold; expected a coarser --resolution".
inline std::string beyondReach(double resolution) {
  return "the ±" + formatNumber(reach(resolution)) + " m an OctoMap of resolution " + formatNumber(resolution) +
         " m can hold; expected a coarser --resolution";
}

}  // namespace vmcs::mapping::octree_limits
