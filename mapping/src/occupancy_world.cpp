#include "vmcs/mapping/occupancy_world.hpp"

#include "vmcs/mapping/distance_transform.hpp"

#include "vmcs/mapping/input_file.hpp"

#include <octomap/OcTree.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>

namespace vmcs::mapping {

namespace {

constexpr int kMaxTreeDepth = 16;

/// The parsed header of an OctoMap file.
struct Header {
  bool binary = false;
  std::string id;
  std::size_t size = 0;
  double res = 0.0;
  std::size_t dataOffset = 0;  // first byte after "data\n"
};

std::string readAll(const std::string& path) {
  try {
    return readInputFile(path, kMaxMapFileBytes, "a readable OctoMap .bt or .ot file");
  } catch (const InputError& e) {
    throw MapError(e.what());
  }
}

Header parseHeader(const std::string& bytes, const std::string& path) {
  Header h;
  std::size_t pos = 0;
  auto nextLine = [&](std::string& line) {
    if (pos >= bytes.size()) return false;
    const std::size_t nl = bytes.find('\n', pos);
    if (nl == std::string::npos || nl - pos > 4096) return false;
    line = bytes.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl + 1;
    return true;
  };
  std::string line;
  if (!nextLine(line)) throw MapError(path + ": not an OctoMap file (expected a '# Octomap OcTree' header)");
  if (line.rfind("# Octomap OcTree binary file", 0) == 0) {
    h.binary = true;
  } else if (line.rfind("# Octomap OcTree file", 0) == 0) {
    h.binary = false;
  } else {
    throw MapError(path + ": not an OctoMap file (expected a '# Octomap OcTree' header, got '" + line.substr(0, 60) +
                   "')");
  }
  bool haveRes = false, haveSize = false;
  while (true) {
    if (!nextLine(line)) throw MapError(path + ": truncated or corrupt header (no 'data' line)");
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "data") break;
    if (key == "id") {
      ls >> h.id;
    } else if (key == "size") {
      long long v = -1;
      ls >> v;
      if (!ls || v <= 0) throw MapError(path + ": header 'size': expected a positive node count, got '" + line + "'");
      h.size = static_cast<std::size_t>(v);
      haveSize = true;
    } else if (key == "res") {
      ls >> h.res;
      // 0.1 mm to 1 km: below, the tree's extent (2^16 cells) is under 7 m and the numbers are noise.
      if (!ls || !std::isfinite(h.res) || h.res < 1e-4 || h.res > 1000.0)
        throw MapError(path + ": header 'res': expected a resolution in [0.0001, 1000] m, got '" + line.substr(0, 60) +
                       "'");
      haveRes = true;
    } else {
      throw MapError(path + ": corrupt header: unexpected line '" + line.substr(0, 60) + "'");
    }
  }
  if (h.binary && h.id.empty()) h.id = "OcTree";  // old binary files have no id line
  if (h.id != "OcTree") throw MapError(path + ": tree type '" + h.id + "': expected an OcTree (occupancy octree)");
  if (!haveRes || !haveSize) throw MapError(path + ": corrupt header: expected 'size' and 'res' lines");
  h.dataOffset = pos;
  return h;
}

/// Walks the serialized tree without building it, so a truncated or corrupt file is
/// reported instead of being fed to OctoMap (which trusts its input). Returns the
/// number of nodes the data describes.
class StreamValidator {
 public:
  StreamValidator(const std::string& b, std::size_t off, bool binary) : bytes_(b), pos_(off), binary_(binary) {}

  std::size_t run() {
    nodes_ = 1;
    if (binary_)
      binaryNode(0);
    else
      fullNode(0);
    return nodes_;
  }
  [[nodiscard]] std::size_t consumed() const { return pos_; }
  [[nodiscard]] bool truncated() const { return truncated_; }
  [[nodiscard]] bool tooDeep() const { return tooDeep_; }

 private:
  bool take(std::size_t n) {
    if (pos_ + n > bytes_.size()) {
      truncated_ = true;
      return false;
    }
    pos_ += n;
    return true;
  }
  void binaryNode(int depth) {
    if (truncated_ || tooDeep_) return;
    if (depth >= kMaxTreeDepth) {
      tooDeep_ = true;
      return;
    }
    const std::size_t at = pos_;
    if (!take(2)) return;
    const auto c14 = static_cast<unsigned char>(bytes_[at]);
    const auto c58 = static_cast<unsigned char>(bytes_[at + 1]);
    int inner = 0;
    for (unsigned char c : {c14, c58}) {
      for (int i = 0; i < 4; ++i) {
        const bool b0 = (c >> (2 * i)) & 1U, b1 = (c >> (2 * i + 1)) & 1U;
        if (b0 || b1) ++nodes_;
        if (b0 && b1) ++inner;
      }
    }
    for (int k = 0; k < inner; ++k) binaryNode(depth + 1);
  }
  void fullNode(int depth) {
    if (truncated_ || tooDeep_) return;
    if (depth > kMaxTreeDepth) {
      tooDeep_ = true;
      return;
    }
    const std::size_t at = pos_;
    if (!take(sizeof(float) + 1)) return;
    float v = 0;
    std::memcpy(&v, bytes_.data() + at, sizeof(float));
    if (!std::isfinite(v)) badValue_ = true;
    const auto children = static_cast<unsigned char>(bytes_[at + sizeof(float)]);
    for (int i = 0; i < 8; ++i) {
      if ((children >> i) & 1U) {
        ++nodes_;
        fullNode(depth + 1);
      }
    }
  }

 public:
  bool badValue_ = false;

 private:
  const std::string& bytes_;
  std::size_t pos_;
  bool binary_;
  std::size_t nodes_ = 0;
  bool truncated_ = false;
  bool tooDeep_ = false;
};

}  // namespace

namespace {
std::mutex& quietMutex() {
  static std::mutex m;  // redirecting a process-wide fd: one at a time
  return m;
}
}  // namespace

QuietOctomap::QuietOctomap() {
  quietMutex().lock();
  std::fflush(stderr);
  std::cout.flush();
  savedErr_ = ::dup(STDERR_FILENO);
  const int devNull = ::open("/dev/null", O_WRONLY);
  if (devNull >= 0) {
    ::dup2(devNull, STDERR_FILENO);
    ::close(devNull);
  }
  savedOut_ = std::cout.rdbuf(nullptr);
}

QuietOctomap::~QuietOctomap() {
  std::fflush(stderr);
  if (savedErr_ >= 0) {
    ::dup2(savedErr_, STDERR_FILENO);
    ::close(savedErr_);
  }
  std::cout.rdbuf(savedOut_);
  quietMutex().unlock();
}

namespace {

std::unique_ptr<octomap::OcTree> readTree(const std::string& bytes, const std::string& path,
                                          Header* headerOut = nullptr) {
  const Header h = parseHeader(bytes, path);
  StreamValidator v(bytes, h.dataOffset, h.binary);
  const std::size_t n = v.run();
  if (v.truncated()) throw MapError(path + ": truncated map file (the node data ends early)");
  if (v.tooDeep()) throw MapError(path + ": corrupt map file (tree deeper than 16 levels)");
  if (v.badValue_) throw MapError(path + ": corrupt map file (non-finite occupancy value)");
  if (n != h.size) {
    throw MapError(path + ": corrupt map file (header says " + std::to_string(h.size) + " nodes, data holds " +
                   std::to_string(n) + ")");
  }
  auto tree = std::make_unique<octomap::OcTree>(h.res);
  std::istringstream in(bytes);
  const QuietOctomap quiet;  // OctoMap reports progress while reading; keep the CLI's output ours
  if (h.binary) {
    if (!tree->readBinary(in)) throw MapError(path + ": OctoMap could not read this binary tree");
  } else {
    std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(in));
    auto* ot = dynamic_cast<octomap::OcTree*>(t.get());
    if (ot == nullptr) throw MapError(path + ": OctoMap could not read this tree as an OcTree");
    tree.reset(ot);
    (void)t.release();  // now owned by tree
  }
  if (tree->size() == 0) throw MapError(path + ": the map holds no nodes");
  if (headerOut != nullptr) *headerOut = h;
  return tree;
}

}  // namespace

const char* toString(UnknownPolicy p) { return p == UnknownPolicy::Occupied ? "occupied" : "free"; }

UnknownPolicy parseUnknownPolicy(const std::string& s) {
  if (s == "occupied") return UnknownPolicy::Occupied;
  if (s == "free") return UnknownPolicy::Free;
  throw std::invalid_argument("expected 'occupied' or 'free', got '" + s + "'");
}

std::unique_ptr<OccupancyWorld> OccupancyWorld::load(const std::string& path, UnknownPolicy unknown,
                                                     const std::optional<Aabb>& box, bool freeWhenPointsOnly) {
  return fromBytes(readAll(path), path, unknown, kMaxGridBytes, box, freeWhenPointsOnly);
}

std::unique_ptr<OccupancyWorld> OccupancyWorld::fromBytes(const std::string& bytes, const std::string& name,
                                                          UnknownPolicy unknown, std::uint64_t maxGridBytes,
                                                          const std::optional<Aabb>& box, bool freeWhenPointsOnly) {
  std::shared_ptr<octomap::OcTree> tree = readTree(bytes, name);
  if (freeWhenPointsOnly && unknown == UnknownPolicy::Occupied) {
    bool observedFree = false;
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end && !observedFree; ++it)
      observedFree = !tree->isNodeOccupied(*it);
    if (!observedFree) unknown = UnknownPolicy::Free;
  }
  return std::make_unique<OccupancyWorld>(std::move(tree), unknown, name, maxGridBytes, box);
}

OccupancyWorld::OccupancyWorld(std::shared_ptr<octomap::OcTree> tree, UnknownPolicy unknown, std::string name,
                               std::uint64_t maxGridBytes, const std::optional<Aabb>& box)
    : tree_(std::move(tree)), unknown_(unknown) {
  info_.file = std::move(name);
  info_.treeType = "OcTree";
  info_.resolution = tree_->getResolution();
  info_.nodes = tree_->size();
  info_.occupancyThreshold = tree_->getOccupancyThres();
  buildGrid(maxGridBytes, box);
  buildClearance();
}

OccupancyWorld::~OccupancyWorld() = default;

std::unique_ptr<OccupancyWorld> OccupancyWorld::withUnknownPolicy(std::unique_ptr<OccupancyWorld> world,
                                                                  UnknownPolicy unknown) {
  std::shared_ptr<octomap::OcTree> tree = world->tree_;
  std::string name = world->info_.file;
  const Aabb box = world->box_;
  world.reset();
  return std::make_unique<OccupancyWorld>(std::move(tree), unknown, std::move(name), kMaxGridBytes, box);
}

void OccupancyWorld::buildGrid(std::uint64_t maxGridBytes, const std::optional<Aabb>& box) {
  res_ = tree_->getResolution();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  std::size_t leaves = 0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const double half = 0.5 * it.getSize();
    const Vec3 c(it.getX(), it.getY(), it.getZ());
    lo = lo.cwiseMin(c - Vec3::Constant(half));
    hi = hi.cwiseMax(c + Vec3::Constant(half));
    ++leaves;
  }
  if (leaves == 0) {
    // Nothing known: only a world given a box can use it (a sensed map before its first scan).
    if (!box) throw MapError(info_.file + ": the map has no leaves (nothing known)");
    lo = (box->min / res_).array().floor().matrix() * res_;  // the tree's lattice: faces at whole cells
    hi = lo + Vec3::Constant(res_);
  }
  info_.leaves = leaves;
  const Vec3 nKnown = ((hi - lo) / res_).array().round().max(1.0);
  info_.bounds = Aabb{lo, lo + nKnown * res_};
  if (box && !(box->min.allFinite() && box->max.allFinite() && (box->min.array() < box->max.array()).all()))
    throw MapError(info_.file + ": expected a world box with min < max on every axis");
  box_ = box.value_or(info_.bounds);
  // The grid covers the world box, snapped outwards to the map's voxel lattice (voxel faces
  // lie at the known box's corner plus whole cells), so cells line up with the tree's.
  constexpr double kSnap = 1e-6;
  origin_ = lo + ((box_.min - lo) / res_ + Vec3::Constant(kSnap)).array().floor().matrix() * res_;
  const Vec3 gridHi = lo + ((box_.max - lo) / res_ - Vec3::Constant(kSnap)).array().ceil().matrix() * res_;
  hi = gridHi;
  lo = origin_;
  const Vec3 n = ((hi - lo) / res_).array().round();
  if (n.prod() * static_cast<double>(kGridBytesPerCell) > static_cast<double>(maxGridBytes))
    throw MapError(info_.file + ": the query grid would need " +
                   formatNumber(n.prod() * kGridBytesPerCell / 1048576.0) + " MiB (" + formatNumber(n.x()) + " x " +
                   formatNumber(n.y()) + " x " + formatNumber(n.z()) + " cells at " + formatNumber(res_) +
                   " m), more than the " + std::to_string(maxGridBytes >> 20) +
                   " MiB allowed; expected a smaller world box (world.bounds_m) or map");
  nx_ = std::max(1, static_cast<int>(n.x()));
  ny_ = std::max(1, static_cast<int>(n.y()));
  nz_ = std::max(1, static_cast<int>(n.z()));
  const std::size_t total =
      static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nz_);
  // Estimated before anything is allocated: a file of a few hundred bytes can declare
  // two leaves kilometres apart.
  const std::uint64_t bytes = static_cast<std::uint64_t>(total) * kGridBytesPerCell;
  if (bytes > maxGridBytes) {
    throw MapError(info_.file + ": the query grid would need " + std::to_string(bytes >> 20) + " MiB (" +
                   std::to_string(nx_) + " x " + std::to_string(ny_) + " x " + std::to_string(nz_) + " cells of " +
                   std::to_string(kGridBytesPerCell) + " B at " + formatNumber(res_) + " m), more than the " +
                   std::to_string(maxGridBytes >> 20) +
                   " MiB allowed; expected a map whose known leaves span at most " +
                   std::to_string(maxGridBytes / kGridBytesPerCell) + " cells");
  }
  cells_.assign(total, Cell::Unknown);
  double occVol = 0.0, freeVol = 0.0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const double size = it.getSize();
    const bool occ = tree_->isNodeOccupied(*it);
    (occ ? occVol : freeVol) += size * size * size;
    const Vec3 corner = Vec3(it.getX(), it.getY(), it.getZ()) - Vec3::Constant(0.5 * size) - origin_;
    const int i0 = static_cast<int>(std::lround(corner.x() / res_));
    const int j0 = static_cast<int>(std::lround(corner.y() / res_));
    const int k0 = static_cast<int>(std::lround(corner.z() / res_));
    const int m = std::max(1, static_cast<int>(std::lround(size / res_)));
    const Cell c = occ ? Cell::Occupied : Cell::Free;
    for (int k = std::max(0, k0); k < std::min(nz_, k0 + m); ++k)
      for (int j = std::max(0, j0); j < std::min(ny_, j0 + m); ++j)
        for (int i = std::max(0, i0); i < std::min(nx_, i0 + m); ++i) cells_[index(i, j, k)] = c;
  }
  info_.occupiedVolume = occVol;
  info_.freeVolume = freeVol;
  info_.unknownVolume = std::max(0.0, info_.bounds.size().prod() - occVol - freeVol);
}

bool OccupancyWorld::blockedCell(int i, int j, int k) const { return blocked_[index(i, j, k)] != 0; }

void OccupancyWorld::buildClearance() {
  constexpr float inf = std::numeric_limits<float>::infinity();
  clearance_.assign(cells_.size(), inf);
  blocked_.assign(cells_.size(), 0);
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    if (blocks(cells_[c])) {
      clearance_[c] = 0.0f;
      blocked_[c] = 1;  // the policy folded in once, so the ray walk tests one byte
    }
  }
  squaredDistanceTransform(clearance_, nx_, ny_, nz_);
  // Squared centre-to-centre cell distance -> metres to the nearest blocking cell's surface.
  for (float& c : clearance_) {
    c = c == inf ? inf : std::max(0.0f, (std::sqrt(c) - 0.5f) * static_cast<float>(res_));
  }
}

Cell OccupancyWorld::cellAt(const Vec3& p) const {
  const Vec3 q = (p - origin_) / res_;
  const int i = static_cast<int>(std::floor(q.x())), j = static_cast<int>(std::floor(q.y())),
            k = static_cast<int>(std::floor(q.z()));
  if (i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_) return Cell::Unknown;
  return cells_[index(i, j, k)];
}

double OccupancyWorld::clearance(const Vec3& p) const {
  const Vec3 q = (p - origin_) / res_;
  const int i = std::clamp(static_cast<int>(std::floor(q.x())), 0, nx_ - 1);
  const int j = std::clamp(static_cast<int>(std::floor(q.y())), 0, ny_ - 1);
  const int k = std::clamp(static_cast<int>(std::floor(q.z())), 0, nz_ - 1);
  if (blockedCell(i, j, k)) return 0.0;
  return static_cast<double>(clearance_[index(i, j, k)]);
}

double OccupancyWorld::clearanceLowerBound(const Vec3& p) const {
  const Vec3 q = (p - origin_) / res_;
  const int i = std::clamp(static_cast<int>(std::floor(q.x())), 0, nx_ - 1);
  const int j = std::clamp(static_cast<int>(std::floor(q.y())), 0, ny_ - 1);
  const int k = std::clamp(static_cast<int>(std::floor(q.z())), 0, nz_ - 1);
  if (blockedCell(i, j, k)) return 0.0;
  const double field = static_cast<double>(clearance_[index(i, j, k)]);
  if (!std::isfinite(field)) return field;
  // field = (D - 1/2) res with D the centre-to-centre distance (cells) to the nearest
  // blocking cell; that cell's box is at least (D - sqrt(3)/2) res from our centre, and p
  // is |p - centre| from it. 1e-4 m covers the field's float rounding (maps <= 1 km).
  const Vec3 centre = origin_ + (Vec3(i, j, k) + Vec3::Constant(0.5)) * res_;
  constexpr double kSlack = 0.8660254037844386 - 0.5;
  return std::max(0.0, field - kSlack * res_ - (p - centre).norm() - 1e-4);
}

template <class Pred>
bool OccupancyWorld::sphereTouches(const Vec3& p, double radius, Pred pred) const {
  const Vec3 lo = (p - Vec3::Constant(radius) - origin_) / res_;
  const Vec3 hi = (p + Vec3::Constant(radius) - origin_) / res_;
  const int i0 = std::max(0, static_cast<int>(std::floor(lo.x()))),
            i1 = std::min(nx_ - 1, static_cast<int>(std::floor(hi.x())));
  const int j0 = std::max(0, static_cast<int>(std::floor(lo.y()))),
            j1 = std::min(ny_ - 1, static_cast<int>(std::floor(hi.y())));
  const int k0 = std::max(0, static_cast<int>(std::floor(lo.z()))),
            k1 = std::min(nz_ - 1, static_cast<int>(std::floor(hi.z())));
  const double r2 = radius * radius;
  for (int k = k0; k <= k1; ++k) {
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        if (!pred(cells_[index(i, j, k)])) continue;
        // Exact sphere-vs-cube test: distance from p to the cell box.
        const Vec3 cmin = origin_ + Vec3(i, j, k) * res_;
        const Vec3 nearest = p.cwiseMax(cmin).cwiseMin(cmin + Vec3::Constant(res_));
        if ((nearest - p).squaredNorm() < r2 || radius == 0.0) return true;
      }
    }
  }
  return false;
}

bool OccupancyWorld::isFree(const Vec3& p, double radius) const {
  if (!Environment::isFree(p, radius)) return false;  // inside bounds with the body
  return !sphereTouches(p, radius, [this](Cell c) { return blocks(c); });
}

bool OccupancyWorld::touchesUnknown(const Vec3& p, double radius) const {
  return sphereTouches(p, radius, [](Cell c) { return c == Cell::Unknown; });
}

namespace {
/// Clips the ray origin + t dir, t in [t0, t1], to the box [bmin, bmax) (slab method); false
/// when nothing of it is inside.
bool clipToBox(const Vec3& origin, const Vec3& dir, const Vec3& bmin, const Vec3& bmax, double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-300) {
      if (origin[a] < bmin[a] || origin[a] >= bmax[a]) return false;
      continue;
    }
    double ta = (bmin[a] - origin[a]) / dir[a], tb = (bmax[a] - origin[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

/// A cell-by-cell walk (Amanatides-Woo) along a ray over a grid of cells of edge @p res from
/// @p gridOrigin: the current cell, and the ray parameter at which each axis crosses next.
struct CellWalk {
  int idx[3], step[3];
  double tMax[3], tDelta[3];

  /// (Re)starts the walk at ray parameter @p t (the cell clamped into the grid).
  void enter(const Vec3& origin, const Vec3& dir, double t, const Vec3& gridOrigin, double res, const int dims[3]) {
    const Vec3 at = origin + t * dir;
    for (int a = 0; a < 3; ++a) {
      idx[a] = std::clamp(static_cast<int>(std::floor((at[a] - gridOrigin[a]) / res)), 0, dims[a] - 1);
      if (dir[a] > 0) {
        step[a] = 1;
        tMax[a] = (gridOrigin[a] + (idx[a] + 1) * res - origin[a]) / dir[a];
        tDelta[a] = res / dir[a];
      } else if (dir[a] < 0) {
        step[a] = -1;
        tMax[a] = (gridOrigin[a] + idx[a] * res - origin[a]) / dir[a];
        tDelta[a] = -res / dir[a];
      } else {
        step[a] = 0;
        tMax[a] = std::numeric_limits<double>::infinity();
        tDelta[a] = std::numeric_limits<double>::infinity();
      }
    }
  }
  /// The axis whose cell boundary the ray crosses next.
  [[nodiscard]] int nextAxis() const {
    return tMax[0] < tMax[1] ? (tMax[0] < tMax[2] ? 0 : 2) : (tMax[1] < tMax[2] ? 1 : 2);
  }
};
}  // namespace

std::optional<RayHit> OccupancyWorld::castRay(const Vec3& origin, const Vec3& dir, double maxRange) const {
  double t0 = 0.0, t1 = maxRange;
  if (!clipToBox(origin, dir, origin_, origin_ + Vec3(nx_, ny_, nz_) * res_, t0, t1)) return std::nullopt;
  const int dims[3] = {nx_, ny_, nz_};
  CellWalk w;
  w.enter(origin, dir, t0, origin_, res_, dims);
  // Empty space is skipped with the clearance field: no blocking cell lies within a
  // cell's clearance (less one cell diagonal, the field's error), so the walk jumps that
  // far and only steps cell by cell near obstacles.
  const double margin = std::sqrt(3.0) * res_;
  const double jumpIfAbove = margin + 2.0 * res_;
  double t = t0;
  while (t <= t1) {
    const std::size_t c = index(w.idx[0], w.idx[1], w.idx[2]);
    if (blocked_[c] != 0) return RayHit{origin + t * dir, t};
    const double free = static_cast<double>(clearance_[c]);
    if (free > jumpIfAbove) {
      t += free - margin;
      if (t > t1) return std::nullopt;
      w.enter(origin, dir, t, origin_, res_, dims);
      continue;
    }
    const int a = w.nextAxis();
    t = w.tMax[a];
    w.idx[a] += w.step[a];
    if (w.idx[a] < 0 || w.idx[a] >= dims[a]) return std::nullopt;
    w.tMax[a] += w.tDelta[a];
  }
  return std::nullopt;
}

int OccupancyWorld::wallsCrossed(const Vec3& a, const Vec3& b, bool unknownBlocks) const {
  const Vec3 seg = b - a;
  const double len = seg.norm();
  auto blocking = [&](std::size_t c) {
    return cells_[c] == Cell::Occupied || (unknownBlocks && cells_[c] == Cell::Unknown);
  };
  const int dims[3] = {nx_, ny_, nz_};
  if (!(len > 0.0)) {
    const Vec3 q = (a - origin_) / res_;
    int ijk[3];
    for (int k = 0; k < 3; ++k) {
      ijk[k] = static_cast<int>(std::floor(q[k]));
      if (ijk[k] < 0 || ijk[k] >= dims[k]) return 0;
    }
    return blocking(index(ijk[0], ijk[1], ijk[2])) ? 1 : 0;
  }
  const Vec3 dir = seg / len;
  double t0 = 0.0, t1 = len;
  if (!clipToBox(a, dir, origin_, origin_ + Vec3(nx_, ny_, nz_) * res_, t0, t1)) return 0;
  CellWalk w;
  w.enter(a, dir, t0, origin_, res_, dims);
  int walls = 0;
  bool inWall = false;
  while (true) {
    const bool blocked = blocking(index(w.idx[0], w.idx[1], w.idx[2]));
    if (blocked && !inWall) ++walls;
    inWall = blocked;
    const int k = w.nextAxis();
    if (w.tMax[k] > t1) break;
    w.idx[k] += w.step[k];
    if (w.idx[k] < 0 || w.idx[k] >= dims[k]) break;
    w.tMax[k] += w.tDelta[k];
  }
  return walls;
}

std::optional<RayHit> OccupancyWorld::castRayOctomap(const Vec3& origin, const Vec3& dir, double maxRange) const {
  const octomap::point3d o(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                           static_cast<float>(origin.z()));
  const octomap::point3d d(static_cast<float>(dir.x()), static_cast<float>(dir.y()), static_cast<float>(dir.z()));
  octomap::point3d end;
  const bool ignoreUnknown = unknown_ == UnknownPolicy::Free;
  const bool hitOccupied = tree_->castRay(o, d, end, ignoreUnknown, maxRange);
  bool hit = hitOccupied;
  if (!hit && !ignoreUnknown) {
    // Stopped at an unknown cell (not at maxRange): a hit under the "occupied" policy,
    // if that cell is inside the map's known box (beyond it is outside the world).
    const Vec3 e(end.x(), end.y(), end.z());
    const bool atRange = (e - origin).norm() > maxRange;
    hit = !atRange && tree_->search(end) == nullptr && Aabb{origin_, origin_ + Vec3(nx_, ny_, nz_) * res_}.contains(e);
  }
  if (!hit) return std::nullopt;
  octomap::point3d surface;
  const Vec3 e(end.x(), end.y(), end.z());
  if ((e - origin).norm() < 0.5 * std::sqrt(3.0) * res_ + 1e-9 && cellAt(origin) != Cell::Free) {
    return RayHit{origin, 0.0};  // origin inside the blocking voxel
  }
  if (!tree_->getRayIntersection(o, d, end, surface, 0.0)) return RayHit{e, (e - origin).norm()};
  const Vec3 s(surface.x(), surface.y(), surface.z());
  return RayHit{s, (s - origin).norm()};
}

VoxelSet OccupancyWorld::surfaceVoxels() const {
  VoxelSet v;
  v.resolution = res_;
  v.origin = origin_;
  auto occupied = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_) return false;
    return cells_[index(i, j, k)] == Cell::Occupied;
  };
  for (int k = 0; k < nz_; ++k) {
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        if (!occupied(i, j, k)) continue;
        const bool hidden = occupied(i - 1, j, k) && occupied(i + 1, j, k) && occupied(i, j - 1, k) &&
                            occupied(i, j + 1, k) && occupied(i, j, k - 1) && occupied(i, j, k + 1);
        if (!hidden) v.cells.push_back({i, j, k});
      }
    }
  }
  return v;
}

std::string OccupancyWorld::describe() const {
  std::ostringstream os;
  const Vec3 s = box_.size();
  os << "map " << info_.file << " (" << s.x() << " x " << s.y() << " x " << s.z() << " m from [" << box_.min.x() << ", "
     << box_.min.y() << ", " << box_.min.z() << "] at " << res_ << " m, unknown = " << toString(unknown_) << ")";
  return os.str();
}

}  // namespace vmcs::mapping
