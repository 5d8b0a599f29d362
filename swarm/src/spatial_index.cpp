#include "vmcs/swarm/spatial_index.hpp"

#include <nanoflann.hpp>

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
  bool kdtree_get_bbox(B& /*bb*/) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3,
                                                   std::uint32_t>;
}  // namespace

struct SpatialIndex::Tree {
  Cloud cloud;
  KdTree kd;
  explicit Tree(const std::vector<Vec3>* p)
      : cloud{p}, kd(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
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

NeighborList::NeighborList(double range, double skin) : range_(range), skin_(skin) {}

void NeighborList::rebuild(std::span<const Vec3> positions) {
  anchor_.assign(positions.begin(), positions.end());
  index_.build(positions);
  candOffsets_.assign(positions.size() + 1, 0);
  candIds_.clear();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    index_.radiusSearch(positions[i], range_ + skin_, scratch_, false);
    for (const auto& [j, d] : scratch_) {
      if (static_cast<std::size_t>(j) != i) candIds_.push_back(j);
    }
    candOffsets_[i + 1] = candIds_.size();
  }
  ++rebuilds_;
}

void NeighborList::update(std::span<const Vec3> positions) {
  bool stale = anchor_.size() != positions.size();
  // Two points each moved at most skin/2 cannot have closed a gap of more than skin.
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t i = 0; i < positions.size() && !stale; ++i) {
    stale = (positions[i] - anchor_[i]).squaredNorm() > limit2;
  }
  if (stale) rebuild(positions);
  // Every neighbour is a candidate, so candIds_.size() bounds the output: write through raw
  // pointers with no per-pair capacity checks.
  offsets_.assign(positions.size() + 1, 0);
  ids_.resize(candIds_.size());
  dists_.resize(candIds_.size());
  int* outId = ids_.data();
  double* outD = dists_.data();
  std::size_t m = 0;
  const double r2 = range_ * range_;
  const Vec3* pos = positions.data();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vec3 p = pos[i];
    for (std::size_t k = candOffsets_[i]; k < candOffsets_[i + 1]; ++k) {
      const int j = candIds_[k];
      const double d2 = (pos[j] - p).squaredNorm();
      if (d2 < r2) {
        outId[m] = j;
        outD[m] = std::sqrt(d2);
        ++m;
      }
    }
    offsets_[i + 1] = m;
  }
  ids_.resize(m);
  dists_.resize(m);
}

}  // namespace vmcs::swarm
