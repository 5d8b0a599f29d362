// The point cloud readers on arbitrary bytes, as .ply, .pcd, .xyz and an OctoMap scan graph, then
// the conversion of whatever parsed (small clouds only, so every input stays fast).
#include "fuzz_common.hpp"
#include "vmcs/mapping/point_cloud.hpp"
#include "vmcs/mapping/scan_set.hpp"

#include <octomap/OcTree.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = vmcs::fuzz::text(data, size);
  for (const char* name : {"fuzz.ply", "fuzz.pcd", "fuzz.xyz"}) {
    try {
      const vmcs::mapping::PointCloud c = vmcs::mapping::parsePointCloud(bytes, name);
      if (c.points.size() > 256) continue;
      vmcs::mapping::CloudInsertion how;
      how.resolution = 0.5;
      how.sensorOrigin = vmcs::mapping::Vec3::Zero();
      how.maxRange = 50.0;
      (void)vmcs::mapping::cloudToOctree(c, how);
    } catch (const vmcs::mapping::InputError&) {
    } catch (const std::invalid_argument&) {}
  }
  // The same bytes as an OctoMap scan graph (its layout is checked before OctoMap reads it).
  for (const bool global : {false, true}) {
    try {
      const vmcs::mapping::ScanSet set = vmcs::mapping::parseScanGraph(bytes, "fuzz.graph", global);
      if (set.points() > 256) continue;
      (void)vmcs::mapping::scansToOctree(set, 0.5, 50.0);
    } catch (const vmcs::mapping::InputError&) {
    } catch (const std::invalid_argument&) {}
  }
  return 0;
}
