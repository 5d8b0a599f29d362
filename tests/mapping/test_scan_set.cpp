// Maps from scans, the way OctoMap users build them: a scan graph and a scan list give the
// very bytes OctoMap's own graph2tree writes for the same scans (.bt and .ot), and bad graphs
// or lists are refused with one line naming the file and the place.
#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/mapping/scan_set.hpp"

#include <octomap/OcTree.h>
#include <octomap/ScanGraph.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include <unistd.h>

using namespace vmcs::mapping;
namespace fs = std::filesystem;

namespace {
constexpr const char* kGraph2tree = "/usr/bin/graph2tree";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vmcs_scans_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string bytesOf(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

/// Three sensor poses in a room [-4, 5] x [-3, 4] x [-1, 2.5] with a pillar: positions and
/// yaw/pitch rotations (OctoMap's roll-pitch-yaw constructor makes the quaternion).
std::vector<octomath::Pose6D> poses() {
  return {octomath::Pose6D(0.3F, 0.2F, 0.5F, 0.0F, 0.0F, 0.0F), octomath::Pose6D(2.1F, -1.3F, 0.8F, 0.05F, -0.1F, 0.9F),
          octomath::Pose6D(-2.4F, 2.0F, 1.1F, 0.0F, 0.2F, -2.3F)};
}

/// What the sensor at @p pose sees of the room, as points in the map frame: rays every few
/// degrees to the first wall (the room's box) or the pillar (a square column at x, y in [1, 1.6]).
std::vector<octomap::point3d> seen(const octomath::Pose6D& pose) {
  std::vector<octomap::point3d> out;
  const octomap::point3d o = pose.trans();
  for (int a = 0; a < 72; ++a)
    for (int e = -8; e <= 8; ++e) {
      const double az = a * 5.0 * M_PI / 180.0, el = e * 9.0 * M_PI / 180.0;
      const octomap::point3d d(static_cast<float>(std::cos(el) * std::cos(az)),
                               static_cast<float>(std::cos(el) * std::sin(az)), static_cast<float>(std::sin(el)));
      double t = 1e9;
      const double lo[3] = {-4, -3, -1}, hi[3] = {5, 4, 2.5};
      for (int k = 0; k < 3; ++k) {
        if (d(k) > 1e-6) t = std::min(t, (hi[k] - o(k)) / d(k));
        if (d(k) < -1e-6) t = std::min(t, (lo[k] - o(k)) / d(k));
      }
      for (double s = 0.05; s < t; s += 0.05) {  // the pillar, by marching
        const octomap::point3d p = o + d * static_cast<float>(s);
        if (p.x() >= 1.0F && p.x() <= 1.6F && p.y() >= 1.0F && p.y() <= 1.6F) {
          t = s;
          break;
        }
      }
      out.push_back(o + d * static_cast<float>(t));
    }
  return out;
}

/// Writes a graph of the three scans: in each sensor's frame (graph2tree's default) or, with
/// @p global, in the map frame (its -g). Returns the scans' points as they were written.
std::vector<std::vector<octomap::point3d>> writeGraph(const fs::path& file, bool global) {
  octomap::ScanGraph g;
  std::vector<std::vector<octomap::point3d>> written;
  for (const octomath::Pose6D& pose : poses()) {
    auto* scan = new octomap::Pointcloud();  // the graph owns it
    for (const octomap::point3d& p : seen(pose)) scan->push_back(global ? p : pose.inv().transform(p));
    written.emplace_back();
    for (std::size_t i = 0; i < scan->size(); ++i) written.back().push_back((*scan)[i]);
    g.addNode(scan, pose);
  }
  const QuietOctomap quiet;
  EXPECT_TRUE(g.writeBinary(file.string()));
  return written;
}

/// graph2tree on @p graph into @p out (it also writes OUT.ot and OUT_ml.ot).
void graph2tree(const fs::path& graph, const fs::path& out, const std::string& args) {
  const std::string cmd = std::string(kGraph2tree) + " -i " + graph.string() + " -o " + out.string() + " " + args +
                          " > " + out.string() + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "graph2tree failed; see " << out << ".log";
}

/// Ours, written both ways: .ot first (writeMapFile's .bt turns the tree maximum-likelihood).
void convert(const ScanSet& set, double res, double maxRange, const fs::path& stem) {
  const auto tree = scansToOctree(set, res, maxRange);
  writeMapFile(*tree, stem.string() + ".ot");
  writeMapFile(*tree, stem.string() + ".bt");
}

std::string graphError(const std::string& bytes) {
  try {
    (void)parseScanGraph(bytes, "g.graph", false);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ScanSet, AScanGraphConvertsToGraph2treesBytes) {
  if (!fs::exists(kGraph2tree)) GTEST_SKIP() << "OctoMap's graph2tree not installed (Debian package octomap-tools)";
  const fs::path d = scratch("graph");
  (void)writeGraph(d / "room.graph", false);
  graph2tree(d / "room.graph", d / "ref.bt", "-res 0.1 -m 6");
  const ScanSet set = readScanGraph((d / "room.graph").string(), false);
  ASSERT_EQ(set.scans.size(), 3u);
  EXPECT_EQ(set.points(), 3u * 72u * 17u);
  EXPECT_TRUE(set.scans[1].inSensorFrame);
  convert(set, 0.1, 6.0, d / "ours");
  const std::string ref = bytesOf(d / "ref.bt");
  ASSERT_GT(ref.size(), 1000u);
  EXPECT_TRUE(bytesOf(d / "ours.bt") == ref) << "the .bt differs from graph2tree's";
  EXPECT_TRUE(bytesOf(d / "ours.ot") == bytesOf(d / "ref.bt.ot")) << "the .ot differs from graph2tree's";
  // The map holds what the scans saw: free where the sensors stood, occupied on the pillar.
  octomap::OcTree t(0.1);
  {
    const QuietOctomap quiet;
    ASSERT_TRUE(t.readBinary((d / "ours.bt").string()));
  }
  ASSERT_NE(t.search(0.3, 0.2, 0.5), nullptr);
  EXPECT_FALSE(t.isNodeOccupied(t.search(0.3, 0.2, 0.5)));
  ASSERT_NE(t.search(1.0, 1.3, 0.5), nullptr);
  EXPECT_TRUE(t.isNodeOccupied(t.search(1.0, 1.3, 0.5)));
  fs::remove_all(d);
}

TEST(ScanSet, AGlobalScanGraphConvertsToGraph2treesBytesWithDashG) {
  if (!fs::exists(kGraph2tree)) GTEST_SKIP() << "OctoMap's graph2tree not installed (Debian package octomap-tools)";
  const fs::path d = scratch("global");
  (void)writeGraph(d / "room.graph", true);
  graph2tree(d / "room.graph", d / "ref.bt", "-res 0.15 -g");
  const ScanSet set = readScanGraph((d / "room.graph").string(), true);
  EXPECT_FALSE(set.scans[0].inSensorFrame);
  convert(set, 0.15, -1.0, d / "ours");
  EXPECT_TRUE(bytesOf(d / "ours.bt") == bytesOf(d / "ref.bt")) << "the .bt differs from graph2tree -g's";
  EXPECT_TRUE(bytesOf(d / "ours.ot") == bytesOf(d / "ref.bt.ot")) << "the .ot differs from graph2tree -g's";
  fs::remove_all(d);
}

TEST(ScanSet, AScanListOfPosedCloudsGivesTheGraphsBytes) {
  if (!fs::exists(kGraph2tree)) GTEST_SKIP() << "OctoMap's graph2tree not installed (Debian package octomap-tools)";
  const fs::path d = scratch("list");
  const auto scans = writeGraph(d / "room.graph", false);
  graph2tree(d / "room.graph", d / "ref.bt", "-res 0.1 -m 6");
  // The same scans as .xyz files in their sensors' frames, listed with their poses; floats
  // written with every digit, so they read back as the graph's floats.
  fs::create_directories(d / "clouds");
  std::ofstream list(d / "scans.yaml");
  list << std::setprecision(std::numeric_limits<float>::max_digits10) << "# three scans of a room\nscans:\n";
  const auto ps = poses();
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const std::string name = "clouds/scan" + std::to_string(i) + ".xyz";
    std::ofstream cloud(d / name);
    cloud << std::setprecision(std::numeric_limits<float>::max_digits10);
    for (const octomap::point3d& p : scans[i]) cloud << p.x() << " " << p.y() << " " << p.z() << "\n";
    const octomath::Vector3& t = ps[i].trans();
    const octomath::Quaternion& q = ps[i].rot();
    list << "  - cloud: " << name << "\n    origin: [" << t.x() << ", " << t.y() << ", " << t.z()
         << "]\n    frame: sensor\n    orientation: [" << q.u() << ", " << q.x() << ", " << q.y() << ", " << q.z()
         << "]\n";
  }
  list.close();
  const ScanSet set = readScanList((d / "scans.yaml").string());
  ASSERT_EQ(set.scans.size(), 3u);
  convert(set, 0.1, 6.0, d / "ours");
  EXPECT_TRUE(bytesOf(d / "ours.bt") == bytesOf(d / "ref.bt")) << "the list's .bt differs from graph2tree's";
  EXPECT_TRUE(bytesOf(d / "ours.ot") == bytesOf(d / "ref.bt.ot")) << "the list's .ot differs from graph2tree's";
  fs::remove_all(d);
}

TEST(ScanSet, BadGraphsAreOneLineNamingThePlace) {
  const fs::path d = scratch("bad");
  (void)writeGraph(d / "room.graph", false);
  const std::string good = bytesOf(d / "room.graph");
  ASSERT_NO_THROW((void)parseScanGraph(good, "g.graph", false));
  // A node count the file cannot hold is refused before anything is allocated.
  std::string huge = good;
  const std::uint32_t many = 0xFFFFFFFFU;
  std::memcpy(huge.data(), &many, 4);
  std::string e = graphError(huge);
  EXPECT_NE(e.find("g.graph: node 3"), std::string::npos) << e;
  // A point count past the end of the file.
  std::string points = good;
  std::memcpy(points.data() + 4, &many, 4);
  e = graphError(points);
  EXPECT_NE(e.find("node 0 (4294967295 points, pose, id) at byte 4"), std::string::npos) << e;
  // Cut short, trailing bytes, nothing at all.
  EXPECT_NE(graphError(good.substr(0, good.size() - 2)).find("the edge count"), std::string::npos);
  EXPECT_NE(graphError(good + "xyz").find("3 bytes after the last edge"), std::string::npos);
  EXPECT_NE(graphError("").find("the node count at byte 0"), std::string::npos);
  EXPECT_NE(graphError(std::string(8, '\0')).find("no scans"), std::string::npos);
  // A NaN coordinate in node 0's first point (its first double, after the count and an int).
  std::string nan = good;
  const double q = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(nan.data() + 4 + 4 + 4, &q, 8);
  e = graphError(nan);
  EXPECT_NE(e.find("node 0 (id 0), point 0: expected finite coordinates"), std::string::npos) << e;
  for (const std::string& bad : {huge, points, nan}) EXPECT_EQ(graphError(bad).find('\n'), std::string::npos);
  fs::remove_all(d);
}

TEST(ScanSet, BadScanListsNameTheFieldAndWhatWouldWork) {
  const fs::path d = scratch("badlist");
  std::ofstream(d / "a.xyz") << "1 0 0\n0 1 0\n";
  auto errorOf = [&](const std::string& yaml) {
    std::ofstream(d / "l.yaml") << yaml;
    try {
      (void)readScanList((d / "l.yaml").string());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOf("scans: []\n").find("scans: expected a list of one or more scans"), std::string::npos);
  EXPECT_NE(errorOf("scan: []\n").find("l.yaml: scan: unknown key; expected scans"), std::string::npos);
  EXPECT_NE(errorOf("scans:\n  - cloud: a.xyz\n").find("scans[0].origin: expected [x, y, z]"), std::string::npos);
  EXPECT_NE(errorOf("scans:\n  - {cloud: a.xyz, origin: [0, 0, nan]}\n").find("scans[0].origin: expected"),
            std::string::npos);
  EXPECT_NE(errorOf("scans:\n  - {cloud: a.xyz, origin: [0, 0, 0], orientation: [1, 0, 0, 0]}\n")
                .find("scans[0].orientation: only with frame: sensor"),
            std::string::npos);
  EXPECT_NE(errorOf("scans:\n  - {cloud: a.xyz, origin: [0, 0, 0], frame: sensor, orientation: [2, 0, 0, 0]}\n")
                .find("scans[0].orientation: expected a unit quaternion"),
            std::string::npos);
  EXPECT_NE(
      errorOf("scans:\n  - {cloud: a.xyz, origin: [0, 0, 0], frame: robot}\n").find("scans[0].frame: expected map"),
      std::string::npos);
  EXPECT_NE(errorOf("scans:\n  - {cloud: a.xyz, origin: [0, 0, 0], pose: 1}\n").find("scans[0].pose: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf("scans:\n  - {cloud: none.xyz, origin: [0, 0, 0]}\n").find("none.xyz"), std::string::npos);
  EXPECT_NE(errorOf("scans: [\n").find("l.yaml: line"), std::string::npos);
  // A good list reads, its cloud relative to the list's folder.
  const std::string ok = errorOf("scans:\n  - {cloud: a.xyz, origin: [0, 0, 0.5]}\n");
  EXPECT_EQ(ok, "");
  fs::remove_all(d);
}
