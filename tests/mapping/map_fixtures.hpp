#pragma once
// Small in-memory OcTrees for the mapping tests.
#include <octomap/OcTree.h>

#include <memory>

namespace vmcs::testing {

/// A 10 x 10 x 6 m box world at 0.5 m: all free, with an occupied block
/// [4, 6] x [4, 6] x [0, 4] and, if @p withUnknown, an unknown (never observed) slab
/// x in [8, 10). Everything moved by @p shift (m, whole cells): shift (-5, -5, -3) centres
/// the world on the map frame's origin, the block at [-1, 1] x [-1, 1] x [-3, 1].
inline std::shared_ptr<octomap::OcTree> blockWorld(bool withUnknown, double sx = 0, double sy = 0, double sz = 0) {
  auto t = std::make_shared<octomap::OcTree>(0.5);
  for (double x = 0.25; x < 10.0; x += 0.5) {
    for (double y = 0.25; y < 10.0; y += 0.5) {
      for (double z = 0.25; z < 6.0; z += 0.5) {
        if (withUnknown && x > 8.0 && !(y < 0.5 && z < 0.5)) continue;  // keep one known cell so the box stays 10 m
        const bool occ = x > 4.0 && x < 6.0 && y > 4.0 && y < 6.0 && z < 4.0;
        t->updateNode(
            octomap::point3d(static_cast<float>(x + sx), static_cast<float>(y + sy), static_cast<float>(z + sz)), occ,
            true);
      }
    }
  }
  t->updateInnerOccupancy();
  return t;
}

}  // namespace vmcs::testing
