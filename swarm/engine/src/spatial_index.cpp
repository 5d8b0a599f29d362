#include "vmcs/swarm/spatial_index.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace vmcs::swarm {

namespace {
struct Cloud {
  const std::vector<Vec3>* pts;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return pts->size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return (*pts)[i][static_cast<Eigen::Index>(dim)];
  }
  template <class B>
  bool kdtree_get_bbox(B& /*bb*/) const {
    return false;
  }
};

/// Appends neighbour @p j at squared distance @p d2 when d2 < r2, without branching (about
/// half the candidates are hits, in no predictable order): the slot at m is written either
/// way and kept only for a hit. The caller sizes the output for every candidate.
struct ListWriter {
  int* ids;
  double* dist2;
  std::size_t m;
  double r2;
  double best = std::numeric_limits<double>::infinity();  // least d^2 of this point's candidates

  void offer(int j, double d2) {
    ids[m] = j;
    dist2[m] = d2;
    m += static_cast<std::size_t>(d2 < r2);
    best = std::min(best, d2);
  }
  /// Distance (m) to the nearest neighbour of the current point, +inf if none; resets.
  /// The least candidate d^2 is the least neighbour d^2 when it is in range (candidates
  /// beyond it are farther); sqrt is monotonic, so its sqrt is the least distance.
  double takeNearest() {
    const double d = best < r2 ? std::sqrt(best) : std::numeric_limits<double>::infinity();
    best = std::numeric_limits<double>::infinity();
    return d;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::uint32_t>;
}  // namespace

struct SpatialIndex::Tree {
  Cloud cloud;
  KdTree kd;
  explicit Tree(const std::vector<Vec3>* p) : cloud{p}, kd(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
};

SpatialIndex::SpatialIndex() = default;
SpatialIndex::~SpatialIndex() = default;

void SpatialIndex::build(std::span<const Vec3> points) {
  points_.assign(points.begin(), points.end());
  tree_ = std::make_unique<Tree>(&points_);
  tree_->kd.buildIndex();
}

void SpatialIndex::radiusSearch(const Vec3& query, double radius, std::vector<std::pair<int, double>>& out,
                                bool sorted) const {
  out.clear();
  if (!tree_ || points_.empty()) return;
  thread_local std::vector<std::pair<std::uint32_t, double>> raw;
  raw.clear();
  // nanoflann's L2 adaptor works in squared distances.
  tree_->kd.radiusSearch(query.data(), radius * radius, raw, nanoflann::SearchParams(32, 0.0f, sorted));
  out.reserve(raw.size());
  for (const auto& [idx, d2] : raw) out.emplace_back(static_cast<int>(idx), std::sqrt(d2));
}

std::pair<int, double> SpatialIndex::nearest(const Vec3& query, int exclude) const {
  if (!tree_ || points_.empty()) return {-1, std::numeric_limits<double>::infinity()};
  std::array<std::uint32_t, 2> idx{};
  std::array<double, 2> d2{};
  const std::size_t k = std::min<std::size_t>(2, points_.size());
  const std::size_t found = tree_->kd.knnSearch(query.data(), k, idx.data(), d2.data());
  for (std::size_t j = 0; j < found; ++j) {
    if (static_cast<int>(idx[j]) != exclude) return {static_cast<int>(idx[j]), std::sqrt(d2[j])};
  }
  return {-1, std::numeric_limits<double>::infinity()};
}

NeighborList::NeighborList(double range, double skin, std::size_t denseUpTo)
    : range_(range), skin_(skin), denseUpTo_(denseUpTo) {}

void NeighborList::rebuild(std::span<const Vec3> positions) {
  // Candidates within range + skin from a uniform cell grid with cells of that size: every
  // candidate of a point lies in its own cell or one of the 26 around it. For the swarm's
  // radius (a large share of the world) this beats a k-d tree rebuild by an order of magnitude.
  anchor_.assign(positions.begin(), positions.end());
  const std::size_t n = positions.size();
  candOffsets_.assign(n + 1, 0);
  candIds_.clear();
  if (n == 0) {
    ++rebuilds_;
    return;
  }
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double reach = range_ + skin_;
  // Cells no smaller than the reach; coarser when the points are spread so far apart that
  // the grid would have many more cells than points (correct either way).
  double cell = reach;
  const Vec3 extent = hi - lo;
  const double maxCells = 8.0 * static_cast<double>(n) + 64.0;
  while (((extent / cell).array().floor() + 1.0).prod() > maxCells) cell *= 2.0;
  std::array<long long, 3> dims{};
  for (int a = 0; a < 3; ++a)
    dims[static_cast<std::size_t>(a)] = static_cast<long long>(std::floor(extent[a] / cell)) + 1;
  auto cellCoord = [&](const Vec3& p, int a) {
    return std::min(static_cast<long long>((p[a] - lo[a]) / cell), dims[static_cast<std::size_t>(a)] - 1);
  };
  const auto nCells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  cellStart_.assign(nCells + 1, 0);
  cellOf_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = positions[i];
    cellOf_[i] = static_cast<std::size_t>(cellCoord(p, 0) + dims[0] * (cellCoord(p, 1) + dims[1] * cellCoord(p, 2)));
    ++cellStart_[cellOf_[i] + 1];
  }
  for (std::size_t c = 0; c < nCells; ++c) cellStart_[c + 1] += cellStart_[c];
  order_.resize(n);
  {
    std::vector<std::size_t>& fill = scratchCells_;
    fill.assign(cellStart_.begin(), cellStart_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order_[fill[cellOf_[i]]++] = static_cast<int>(i);  // id order within a cell
  }
  const double reach2 = reach * reach;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = positions[i];
    const long long cx = cellCoord(p, 0), cy = cellCoord(p, 1), cz = cellCoord(p, 2);
    for (long long z = std::max(cz - 1, 0LL); z <= std::min(cz + 1, dims[2] - 1); ++z) {
      for (long long y = std::max(cy - 1, 0LL); y <= std::min(cy + 1, dims[1] - 1); ++y) {
        const long long row = dims[0] * (y + dims[1] * z);
        const auto c0 = static_cast<std::size_t>(row + std::max(cx - 1, 0LL));
        const auto c1 = static_cast<std::size_t>(row + std::min(cx + 1, dims[0] - 1));
        // Cells c0..c1 are contiguous in x: one run of the sorted order.
        for (std::size_t k = cellStart_[c0]; k < cellStart_[c1 + 1]; ++k) {
          const int j = order_[k];
          if (static_cast<std::size_t>(j) != i && (positions[static_cast<std::size_t>(j)] - p).squaredNorm() < reach2) {
            candIds_.push_back(j);
          }
        }
      }
    }
    candOffsets_[i + 1] = candIds_.size();
  }
  ++rebuilds_;
}

void NeighborList::updateDense(std::span<const Vec3> positions) {
  // Every pair once (j > i), in a loop the compiler vectorizes, then each list read in id
  // order: the upper triangle for j > i, the column for j < i (d^2 is symmetric to the bit).
  const std::size_t n = positions.size();
  xs_.resize(n);
  ys_.resize(n);
  zs_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    xs_[i] = positions[i].x();
    ys_[i] = positions[i].y();
    zs_[i] = positions[i].z();
  }
  pair2_.resize(n * n);
  double* tri = pair2_.data();
  const double* xs = xs_.data();
  const double* ys = ys_.data();
  const double* zs = zs_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double px = xs[i], py = ys[i], pz = zs[i];
    double* row = tri + i * n;
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dx = xs[j] - px, dy = ys[j] - py, dz = zs[j] - pz;
      row[j] = (dx * dx + dy * dy) + dz * dz;  // Eigen's squaredNorm() order
    }
  }
  offsets_.assign(n + 1, 0);
  const std::size_t cap = n * (n > 0 ? n - 1 : 0);
  if (ids_.size() < cap) {
    ids_.resize(cap);
    dist2_.resize(cap);
  }
  nearest_.resize(n);
  ListWriter out{ids_.data(), dist2_.data(), 0, range_ * range_};
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < i; ++j) out.offer(static_cast<int>(j), tri[j * n + i]);
    const double* row = tri + i * n;
    for (std::size_t j = i + 1; j < n; ++j) out.offer(static_cast<int>(j), row[j]);
    offsets_[i + 1] = out.m;
    nearest_[i] = out.takeNearest();
  }
  count_ = out.m;
  anchor_.clear();  // a later switch to candidate lists must rebuild them
}

void NeighborList::update(std::span<const Vec3> positions) {
  if (positions.size() <= denseUpTo_) {
    updateDense(positions);
    return;
  }
  bool stale = anchor_.size() != positions.size();
  // Two points each moved at most skin/2 cannot have closed a gap of more than skin.
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t i = 0; i < positions.size() && !stale; ++i) {
    stale = (positions[i] - anchor_[i]).squaredNorm() > limit2;
  }
  if (stale) rebuild(positions);
  const std::size_t n = positions.size();
  offsets_.assign(n + 1, 0);
  // Every neighbour is a candidate, so candIds_.size() bounds the output and the writer needs
  // no per-pair capacity checks; never shrunk, so no step re-zeroes them.
  if (ids_.size() < candIds_.size()) {
    ids_.resize(candIds_.size());
    dist2_.resize(candIds_.size());
  }
  nearest_.resize(n);
  ListWriter out{ids_.data(), dist2_.data(), 0, range_ * range_};
  const Vec3* pos = positions.data();
  const int* cand = candIds_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double px = pos[i].x(), py = pos[i].y(), pz = pos[i].z();
    for (std::size_t k = candOffsets_[i]; k < candOffsets_[i + 1]; ++k) {
      const int j = cand[k];
      const Vec3& q = pos[j];
      // Written out in the order Eigen's squaredNorm() sums, so callers can compare bits.
      const double dx = q.x() - px, dy = q.y() - py, dz = q.z() - pz;
      out.offer(j, (dx * dx + dy * dy) + dz * dz);
    }
    offsets_[i + 1] = out.m;
    nearest_[i] = out.takeNearest();
  }
  count_ = out.m;
}

}  // namespace vmcs::swarm
