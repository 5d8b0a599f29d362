// Point clouds in: the three formats read alike, bad clouds are refused with one line, and a
// cloud converted with a sensor origin gives the occupancy OctoMap's own graph2tree gives.
#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/mapping/point_cloud.hpp"

#include <octomap/OcTree.h>
#include <octomap/ScanGraph.h>

#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>

using namespace vmcs::mapping;
namespace fs = std::filesystem;

namespace {
/// The walls of the box [-3, 4] x [-5, 2] x [-1, 2] sampled every 0.25 m: binary fractions,
/// so every coordinate is exact in float and p - t is exact for the sensor t below.
std::vector<Vec3> roomCloud() {
  std::vector<Vec3> pts;
  const Vec3 lo(-3, -5, -1), hi(4, 2, 2);
  for (double x = lo.x(); x <= hi.x(); x += 0.25)
    for (double y = lo.y(); y <= hi.y(); y += 0.25)
      for (double z = lo.z(); z <= hi.z(); z += 0.25) {
        const bool face = x == lo.x() || x == hi.x() || y == lo.y() || y == hi.y() || z == lo.z() || z == hi.z();
        if (face) pts.emplace_back(x, y, z);
      }
  return pts;
}
const Vec3 kSensor(1.5, -2.25, 0.5);

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vmcs_cloud_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string xyzText(const std::vector<Vec3>& pts) {
  std::ostringstream os;
  os << "# x y z\n";
  for (const Vec3& p : pts) os << p.x() << " " << p.y() << " " << p.z() << "\n";
  return os.str();
}
std::string plyAscii(const std::vector<Vec3>& pts) {
  std::ostringstream os;
  os << "ply\nformat ascii 1.0\ncomment test\nelement vertex " << pts.size()
     << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face 0\n"
        "property list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : pts) os << p.x() << " " << p.y() << " " << p.z() << " 200\n";
  return os.str();
}
template <class T>
void put(std::string& out, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}
std::string plyBinary(const std::vector<Vec3>& pts, bool big) {
  std::string out = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex " + std::to_string(pts.size()) +
                    "\nproperty double x\nproperty float y\nproperty short intensity\nproperty double z\nend_header\n";
  for (const Vec3& p : pts) {
    put(out, p.x(), big);
    put(out, static_cast<float>(p.y()), big);
    put(out, static_cast<std::int16_t>(7), big);
    put(out, p.z(), big);
  }
  return out;
}
std::string pcd(const std::vector<Vec3>& pts, bool binary) {
  std::string out = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH " +
                    std::to_string(pts.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                    std::to_string(pts.size()) + "\nDATA " + (binary ? "binary" : "ascii") + "\n";
  std::ostringstream os;
  for (const Vec3& p : pts) {
    if (binary) {
      put(out, static_cast<float>(p.x()), false);
      put(out, static_cast<float>(p.y()), false);
      put(out, static_cast<float>(p.z()), false);
      put(out, std::uint32_t{0}, false);
    } else {
      os << p.x() << " " << p.y() << " " << p.z() << " 0\n";
    }
  }
  return out + os.str();
}

std::string errorOf(const std::string& bytes, const std::string& name) {
  try {
    (void)parsePointCloud(bytes, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// (key, occupied) of every finest-level leaf of @p t (the tree is copied and expanded).
std::map<std::array<std::uint16_t, 3>, bool> finestLeaves(const octomap::OcTree& t) {
  octomap::OcTree copy(t);
  copy.expand();
  std::map<std::array<std::uint16_t, 3>, bool> out;
  for (auto it = copy.begin_leafs(), end = copy.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getKey();
    out[{k[0], k[1], k[2]}] = copy.isNodeOccupied(*it);
  }
  return out;
}
}  // namespace

TEST(PointCloud, EveryFormatReadsTheSamePoints) {
  const std::vector<Vec3> pts = roomCloud();
  const std::vector<std::pair<std::string, std::string>> files{
      {"c.xyz", xyzText(pts)},         {"c.ply", plyAscii(pts)},   {"c.ply", plyBinary(pts, false)},
      {"c.ply", plyBinary(pts, true)}, {"c.pcd", pcd(pts, false)}, {"c.pcd", pcd(pts, true)}};
  for (const auto& [name, bytes] : files) {
    const PointCloud c = parsePointCloud(bytes, name);
    ASSERT_EQ(c.points.size(), pts.size()) << c.format;
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(c.points[i], pts[i]) << c.format << " point " << i;
  }
}

TEST(PointCloud, BadCloudsAreOneLineNamingTheFileAndPlace) {
  const std::vector<Vec3> pts = roomCloud();
  EXPECT_NE(errorOf("1 2 3\nnan 0 0\n", "c.xyz").find("c.xyz: point 1 (line 2) is [nan, 0, 0]; expected finite"),
            std::string::npos)
      << errorOf("1 2 3\nnan 0 0\n", "c.xyz");
  std::vector<Vec3> withNan = pts;
  withNan[5].y() = std::nan("");
  EXPECT_NE(errorOf(plyBinary(withNan, false), "c.ply").find("point 5 is"), std::string::npos);
  EXPECT_NE(errorOf(pcd(withNan, true), "c.pcd").find("point 5 is"), std::string::npos);
  EXPECT_NE(errorOf(plyAscii(withNan), "c.ply").find("point 5 (line"), std::string::npos);
  const std::string bin = plyBinary(pts, false);
  EXPECT_NE(errorOf(bin.substr(0, bin.size() - 3), "c.ply").find("(truncated?)"), std::string::npos);
  EXPECT_NE(errorOf("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "c.ply")
                .find("expected vertex properties x, y and z"),
            std::string::npos);
  EXPECT_NE(errorOf("ply\nformat ascii 1.0\nelement vertex 1\n", "c.ply").find("no 'end_header'"), std::string::npos);
  EXPECT_NE(errorOf("# nothing\n", "c.xyz").find("holds no points"), std::string::npos);
  EXPECT_NE(errorOf("1 2\n", "c.xyz").find("line 1: expected 'x y z'"), std::string::npos);
  EXPECT_NE(errorOf("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA binary_compressed\n", "c.pcd")
                .find("binary_compressed is not supported"),
            std::string::npos);
  EXPECT_NE(errorOf("1 2 3\n", "c.las").find("expected a point cloud file ending in .ply, .pcd or .xyz"),
            std::string::npos);
  EXPECT_NE(errorOf("ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n1 2 3\n",
                    "c.ply")
                .find("ends after 1 of 99999999999 vertices"),
            std::string::npos);
  PointCloud far;
  far.points = {Vec3(1e6, 0, 0)};
  CloudInsertion how;
  EXPECT_THROW((void)cloudToOctree(far, how), std::invalid_argument);
  // A ray longer than OctoMap's 100000-key ray buffer is refused, not handed to OctoMap.
  PointCloud corners;
  corners.points = {Vec3(30, 30, 30)};
  how.resolution = 0.001;
  how.sensorOrigin = Vec3(-30, -30, -30);
  try {
    (void)cloudToOctree(corners, how);
    ADD_FAILURE() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected --max-range at most"), std::string::npos) << e.what();
  }
  how.maxRange = 10.0;
  EXPECT_GT(cloudToOctree(corners, how)->size(), 0u);
  // Returns at the sensor itself (and a hair from it, which OctoMap's float ray walk cannot
  // handle: found by fuzz_cloud) are skipped.
  PointCloud atSensor;
  atSensor.points = {Vec3(0, 0, 0), Vec3(0, 0, -1e-25), Vec3(1, 0, 0)};
  how.resolution = 0.1;
  how.sensorOrigin = Vec3::Zero();
  const auto t = cloudToOctree(atSensor, how);
  ASSERT_NE(t->search(1.0, 0.0, 0.0), nullptr);
  EXPECT_TRUE(t->isNodeOccupied(t->search(1.0, 0.0, 0.0)));
}

TEST(PointCloud, ConvertedWithASensorOriginMatchesOctomapsGraph2tree) {
  const char* tool = "/usr/bin/graph2tree";
  if (!fs::exists(tool)) GTEST_SKIP() << "OctoMap's graph2tree not installed (Debian package octomap-tools)";
  const fs::path d = scratch("g2t");
  const std::vector<Vec3> pts = roomCloud();
  // The reference: a one-node scan graph in global coordinates at the sensor pose, built by
  // OctoMap's tool with the same resolution.
  {
    octomap::ScanGraph g;
    auto* scan = new octomap::Pointcloud();  // the graph owns it
    for (const Vec3& p : pts)
      scan->push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    g.addNode(scan, octomath::Pose6D(static_cast<float>(kSensor.x()), static_cast<float>(kSensor.y()),
                                     static_cast<float>(kSensor.z()), 0, 0, 0));
    const QuietOctomap quiet;
    ASSERT_TRUE(g.writeBinary((d / "room.graph").string()));
  }
  const std::string cmd = std::string(tool) + " -i " + (d / "room.graph").string() + " -o " + (d / "ref.bt").string() +
                          " -res 0.2 -g > " + (d / "g2t.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "graph2tree failed; see " << (d / "g2t.log");
  std::ofstream(d / "room.ply", std::ios::binary) << plyBinary(pts, false);
  CloudInsertion how;
  how.resolution = 0.2;
  how.sensorOrigin = kSensor;
  writeBinaryTree(*cloudToOctree(readPointCloud((d / "room.ply").string()), how), (d / "ours.bt").string());
  octomap::OcTree ref(0.2), ours(0.2);
  {
    const QuietOctomap quiet;
    ASSERT_TRUE(ref.readBinary((d / "ref.bt").string()));
    ASSERT_TRUE(ours.readBinary((d / "ours.bt").string()));
  }
  const auto a = finestLeaves(ours), b = finestLeaves(ref);
  EXPECT_EQ(a.size(), b.size());
  std::size_t differ = 0, occupied = 0, free = 0;
  for (const auto& [k, occ] : a) {
    const auto it = b.find(k);
    differ += it == b.end() || it->second != occ ? 1 : 0;
    (occ ? occupied : free) += 1;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(occupied, 500u);  // the walls
  EXPECT_GT(free, 500u);      // the room the rays crossed
  fs::remove_all(d);
}

TEST(PointCloud, WithoutASensorOriginOnlyThePointsAreOccupied) {
  PointCloud c;
  c.points = roomCloud();
  CloudInsertion how;
  how.resolution = 0.25;
  const auto t = cloudToOctree(c, how);
  const auto leaves = finestLeaves(*t);
  for (const auto& [k, occ] : leaves) EXPECT_TRUE(occ);
  // Every point's cell, and nothing else, is known.
  std::set<std::array<std::uint16_t, 3>> cells;
  for (const Vec3& p : c.points) {
    const octomap::OcTreeKey k =
        t->coordToKey(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    cells.insert({k[0], k[1], k[2]});
  }
  EXPECT_EQ(leaves.size(), cells.size());
  const OccupancyWorld w(std::shared_ptr<octomap::OcTree>(cloudToOctree(c, how).release()), UnknownPolicy::Free,
                         "room");
  EXPECT_EQ(w.cellAt(Vec3(-3.0 + 0.01, 0.1, 0.1)), Cell::Occupied);
  EXPECT_EQ(w.cellAt(Vec3(0.1, 0.1, 0.1)), Cell::Unknown);
}
