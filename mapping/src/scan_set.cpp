#include "vmcs/mapping/scan_set.hpp"

#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/mapping/point_cloud.hpp"

#include "octree_limits.hpp"

#include <octomap/OcTree.h>
#include <octomap/ScanGraph.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <istream>
#include <stdexcept>
#include <streambuf>

namespace vmcs::mapping {

std::size_t ScanSet::points() const {
  std::size_t n = 0;
  for (const PosedScan& s : scans) n += s.points.size();
  return n;
}

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) { throw InputError(name + ": " + what); }

constexpr const char* kGraphWhat = "an OctoMap scan graph (.graph, ScanGraph::writeBinary)";

// The binary layout of ScanGraph::writeBinary (OctoMap 1.9): n | node_1 .. node_n | m | edge_1
// .. edge_m; a node is a cloud (uint32 count, then per point an int32 and three doubles), a pose
// (a vector: int32 + 3 doubles; a quaternion: int32 + 4 doubles) and a uint32 id; an edge is two
// uint32 ids, a pose and a double weight.
constexpr std::uint64_t kPointBytes = 4 + 3 * 8;
constexpr std::uint64_t kPoseBytes = (4 + 3 * 8) + (4 + 4 * 8);
constexpr std::uint64_t kEdgeBytes = 4 + 4 + kPoseBytes + 8;

std::uint32_t u32At(const std::string& b, std::uint64_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

/// A read-only stream buffer over bytes already in memory (OctoMap's readers take a stream).
class ByteBuffer : public std::streambuf {
 public:
  explicit ByteBuffer(const std::string& b) {
    char* p = const_cast<char*>(b.data());  // NOLINT(cppcoreguidelines-pro-type-const-cast): get area only
    setg(p, p, p + b.size());
  }
  void seek(std::uint64_t at) { setg(eback(), eback() + at, egptr()); }
};

bool finite(const Vec3& p) { return p.allFinite(); }

std::string pointName(const PosedScan& s, std::size_t i) {
  std::string n = s.name.empty() ? "point " : s.name + ", point ";
  n += std::to_string(i);
  return n;
}

/// A unit quaternion check (OctoMap's rotations assume one; a zero or huge one is no pose).
void checkOrientation(const std::string& where, const std::array<double, 4>& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(n - 1.0) <= 1e-3))
    throw std::invalid_argument(where + ": expected a unit quaternion (w, x, y, z), got [" + formatNumber(q[0]) + ", " +
                                formatNumber(q[1]) + ", " + formatNumber(q[2]) + ", " + formatNumber(q[3]) +
                                "] of norm " + formatNumber(n));
}

}  // namespace

ScanSet parseScanGraph(const std::string& bytes, const std::string& name, bool global) {
  const std::uint64_t size = bytes.size();
  auto need = [&](std::uint64_t at, std::uint64_t n, const std::string& what) {
    if (n > size || at > size - n)
      fail(name, what + " at byte " + std::to_string(at) + " needs " + std::to_string(n) + " bytes, the file has " +
                     std::to_string(size - std::min(at, size)) + " left; expected " + kGraphWhat);
  };
  // The layout first: every count must fit in the bytes that follow it, so nothing is
  // allocated for a count the file cannot hold.
  need(0, 4, "the node count");
  const std::uint32_t nodes = u32At(bytes, 0);
  std::vector<std::uint64_t> nodeAt;
  std::uint64_t at = 4;
  for (std::uint32_t i = 0; i < nodes; ++i) {
    const std::string node = "node " + std::to_string(i);
    need(at, 4, node + "'s point count");
    const std::uint64_t count = u32At(bytes, at);
    nodeAt.push_back(at);
    need(at, 4 + count * kPointBytes + kPoseBytes + 4, node + " (" + std::to_string(count) + " points, pose, id)");
    at += 4 + count * kPointBytes + kPoseBytes + 4;
  }
  if (at != size) {
    need(at, 4, "the edge count");
    const std::uint64_t edges = u32At(bytes, at);
    need(at, 4 + edges * kEdgeBytes, std::to_string(edges) + " edges");
    at += 4 + edges * kEdgeBytes;
    if (at != size)
      fail(name, std::to_string(size - at) + " bytes after the last edge (byte " + std::to_string(at) + "); expected " +
                     kGraphWhat);
  }
  if (nodes == 0) fail(name, std::string("the graph holds no scans; expected ") + kGraphWhat);

  // Then OctoMap's own reader, node by node.
  ByteBuffer buffer(bytes);
  std::istream in(&buffer);
  ScanSet set;
  set.format = "octomap scan graph";
  for (std::uint32_t i = 0; i < nodes; ++i) {
    buffer.seek(nodeAt[i]);
    octomap::ScanNode node;
    {
      const QuietOctomap quiet;
      node.readBinary(in);
    }
    if (in.fail() || node.scan == nullptr) fail(name, "node " + std::to_string(i) + ": unreadable");
    PosedScan s;
    s.name = "node " + std::to_string(i) + " (id " + std::to_string(node.id) + ")";
    s.points.reserve(node.scan->size());
    for (std::size_t k = 0; k < node.scan->size(); ++k) {
      const octomap::point3d& p = (*node.scan)[k];
      s.points.emplace_back(p.x(), p.y(), p.z());
      if (!finite(s.points.back())) fail(name, pointName(s, k) + ": expected finite coordinates");
    }
    const octomath::Vector3& t = node.pose.trans();
    const octomath::Quaternion& q = node.pose.rot();
    s.position = Vec3(t.x(), t.y(), t.z());
    s.orientation = {q.u(), q.x(), q.y(), q.z()};
    s.inSensorFrame = !global;
    if (!finite(s.position)) fail(name, s.name + ": expected a finite sensor position");
    if (s.inSensorFrame) {
      try {
        checkOrientation(s.name + "'s orientation", s.orientation);
      } catch (const std::invalid_argument& e) {
        fail(name, e.what());
      }
    }
    set.scans.push_back(std::move(s));
  }
  return set;
}

ScanSet readScanGraph(const std::string& path, bool global) {
  return parseScanGraph(readInputFile(path, kMaxPointCloudFileBytes, kGraphWhat), path, global);
}

ScanSet readScanList(const std::string& path) {
  const std::string what = "a scan list (YAML: scans: [{cloud, origin, frame, orientation}])";
  const std::string text = readInputFile(path, kMaxTextInputBytes, what);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(path, "line " + std::to_string(e.mark.line + 1) + ": " + e.msg + "; expected " + what);
  }
  if (!root.IsMap()) fail(path, "expected " + what);
  for (const auto& kv : root)
    if (kv.first.as<std::string>() != "scans")
      fail(path, quoteValue(kv.first.as<std::string>()) + ": unknown key; expected scans");
  const YAML::Node list = root["scans"];
  if (!list || !list.IsSequence() || list.size() == 0) fail(path, "scans: expected a list of one or more scans");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  ScanSet set;
  set.format = "scan list";
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node e = list[i];
    const std::string field = "scans[" + std::to_string(i) + "]";
    if (!e.IsMap()) fail(path, field + ": expected {cloud, origin, frame, orientation}");
    for (const auto& kv : e) {
      const auto key = kv.first.as<std::string>();
      if (key != "cloud" && key != "origin" && key != "frame" && key != "orientation")
        fail(path, field + "." + quoteValue(key) + ": unknown key; expected cloud, origin, frame or orientation");
    }
    auto numbers = [&](const char* key, std::size_t n, const std::string& expected) {
      const YAML::Node v = e[key];
      std::vector<double> out;
      if (v && v.IsSequence() && v.size() == n) {
        for (const auto& x : v) {
          double d = 0.0;
          if (!x.IsScalar() || !YAML::convert<double>::decode(x, d) || !std::isfinite(d)) break;
          out.push_back(d);
        }
      }
      if (out.size() != n) fail(path, field + "." + key + ": expected " + expected);
      return out;
    };
    if (!e["cloud"] || !e["cloud"].IsScalar()) fail(path, field + ".cloud: expected a point cloud file name");
    const auto cloud = e["cloud"].as<std::string>();
    if (!e["origin"]) fail(path, field + ".origin: expected [x, y, z], where the sensor stood in m (map frame)");
    const auto o = numbers("origin", 3, "[x, y, z], where the sensor stood in m (map frame)");
    std::string frame = "map";
    if (e["frame"]) {
      frame = e["frame"].IsScalar() ? e["frame"].as<std::string>() : "";
      if (frame != "map" && frame != "sensor")
        fail(path, field +
                       ".frame: expected map (points in the map frame) or sensor (points in the sensor's frame), got " +
                       quoteValue(frame));
    }
    PosedScan s;
    s.position = Vec3(o[0], o[1], o[2]);
    s.inSensorFrame = frame == "sensor";
    if (e["orientation"]) {
      if (!s.inSensorFrame)
        fail(path, field + ".orientation: only with frame: sensor (points in the map frame are not rotated)");
      const auto q = numbers("orientation", 4, "[w, x, y, z], a unit quaternion");
      s.orientation = {q[0], q[1], q[2], q[3]};
      try {
        checkOrientation(field + ".orientation", s.orientation);
      } catch (const std::invalid_argument& err) {
        fail(path, err.what());
      }
    }
    std::filesystem::path file(cloud);
    if (file.is_relative()) file = dir / file;
    s.name = field + " (" + file.string() + ")";
    s.points = readPointCloud(file.string()).points;
    set.scans.push_back(std::move(s));
  }
  return set;
}

std::unique_ptr<octomap::OcTree> scansToOctree(const ScanSet& set, double resolution, double maxRange) {
  octree_limits::checkResolution(resolution);
  if (set.points() == 0) throw std::invalid_argument("the scans hold no points");
  const double reach = octree_limits::reach(resolution);
  auto inReach = [&](const octomap::point3d& p) {
    return std::max({std::abs(p.x()), std::abs(p.y()), std::abs(p.z())}) < reach;
  };
  auto show = [](const octomap::point3d& p) { return formatPoint(Vec3(p.x(), p.y(), p.z())); };
  // OctoMap walks each ray into a fixed buffer of 100000 keys (KeyRay): a longer ray trips an
  // assertion in its library, so rays are bounded here (found by fuzz_cloud).
  constexpr double kMaxRayCells = 99000.0;
  const double atSensor = 1e-3 * resolution;
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  for (const PosedScan& s : set.scans) {
    if (!s.position.allFinite())
      throw std::invalid_argument(s.name + ": expected a finite sensor position, got " + formatPoint(s.position));
    octomap::Pointcloud pc;
    pc.reserve(s.points.size());
    for (const Vec3& p : s.points)
      pc.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    const octomath::Pose6D pose(
        octomath::Vector3(static_cast<float>(s.position.x()), static_cast<float>(s.position.y()),
                          static_cast<float>(s.position.z())),
        octomath::Quaternion(static_cast<float>(s.orientation[0]), static_cast<float>(s.orientation[1]),
                             static_cast<float>(s.orientation[2]), static_cast<float>(s.orientation[3])));
    octomap::point3d origin = pose.trans();
    if (s.inSensorFrame) {
      // graph2tree's transformation, call for call (its floats decide the bytes of the tree).
      const octomap::point3d sensorOrigin = pose.inv().transform(pose.trans());
      pc.transform(pose);
      origin = pose.transform(sensorOrigin);
    }
    if (!inReach(origin))
      throw std::invalid_argument(s.name + ": the sensor at " + show(origin) + " is beyond " +
                                  octree_limits::beyondReach(resolution));
    octomap::Pointcloud kept;
    kept.reserve(pc.size());
    for (std::size_t i = 0; i < pc.size(); ++i) {
      const octomap::point3d& p = pc[i];
      if (!inReach(p))
        throw std::invalid_argument(pointName(s, i) + " is " + show(p) + ": beyond " +
                                    octree_limits::beyondReach(resolution));
      const double d = (p - origin).norm();
      // A return at the sensor itself (many drivers write invalid returns as the origin) is no
      // measurement, and a direction that short underflows in OctoMap's float ray walk.
      if (d < atSensor) continue;
      const double walked = maxRange > 0.0 ? std::min(d, maxRange) : d;
      if (std::sqrt(3.0) * walked / resolution > kMaxRayCells)
        throw std::invalid_argument(
            pointName(s, i) + " is " + formatNumber(d) + " m from the sensor origin: a ray of more than " +
            formatNumber(kMaxRayCells) + " cells, more than OctoMap's ray buffer holds; expected --max-range at most " +
            formatNumber(kMaxRayCells * resolution / std::sqrt(3.0)) + " m or a coarser --resolution");
      kept.push_back(p);
    }
    // OctoMap's own insertion (as graph2tree calls it): free along each ray, occupied at its
    // end, each cell updated once per scan (its probabilistic log-odds update).
    tree->insertPointCloud(kept, origin, maxRange, false, false);
  }
  return tree;
}

}  // namespace vmcs::mapping
