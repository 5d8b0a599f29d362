#include "vmcs/mapping/sensed_map.hpp"

#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace vmcs::mapping {

namespace {
octomap::point3d f(const Vec3& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}
}  // namespace

struct SensedMap::Times {
  std::unordered_map<octomap::OcTreeKey, double, octomap::OcTreeKey::KeyHash> first;
};

SensedMap::SensedMap(double resolution) : tree_(std::make_unique<octomap::OcTree>(resolution)) {
  if (!(resolution >= 1e-3 && resolution <= 100.0))
    throw std::invalid_argument("sensed map resolution: expected [0.001, 100] m, got " + formatNumber(resolution));
}

SensedMap::SensedMap(std::unique_ptr<octomap::OcTree> tree) : tree_(std::move(tree)) {}

SensedMap::~SensedMap() = default;

std::unique_ptr<SensedMap> SensedMap::fromPrior(const std::string& priorPath) {
  const auto w = OccupancyWorld::load(priorPath, UnknownPolicy::Free);
  return std::unique_ptr<SensedMap>(new SensedMap(std::make_unique<octomap::OcTree>(w->tree())));
}

void SensedMap::insertScan(const Vec3& origin, std::span<const Vec3> hits, std::span<const Vec3> missEnds,
                           double /*range*/, double time) {
  // OctoMap's update of one scan (as its insertPointCloud does it): the cells along every ray
  // free, the end cells of hits occupied, each cell updated once per scan and occupied winning.
  // Misses free their ray up to their end (where the ray left the range or the world box) and
  // mark no end. Points at the sensor itself are no measurement (and trip OctoMap's float ray
  // walk: see point_cloud.cpp).
  const double atSensor = 1e-3 * tree_->getResolution();
  const octomap::point3d o = f(origin);
  octomap::KeySet freeCells, occupied;
  octomap::KeyRay ray;
  for (const Vec3& surface : hits) {
    const double d = (surface - origin).norm();
    if (d < atSensor) continue;
    // A hit is where the ray enters the obstacle cell's face: the occupied cell is the one the
    // ray is in just beyond it, not the free one in front that the face also bounds. Per axis,
    // a point within a hair of a cell boundary counts as on it, and the cell is the one on the
    // ray's side. (A fixed nudge along the ray was wrong for a ray entering near an edge: it
    // can cross the thin sliver of the hit cell into a free neighbour.)
    const double res = tree_->getResolution();
    const Vec3 u = (surface - origin) / d;
    octomap::OcTreeKey k;
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      const double x = surface[a] / res;
      const double cell = u[a] > 0.0 ? std::floor(x + 1e-6) : (u[a] < 0.0 ? std::ceil(x - 1e-6) - 1.0 : std::floor(x));
      inside = inside && tree_->coordToKeyChecked((cell + 0.5) * res, k[static_cast<unsigned>(a)]);
    }
    // The free cells: along the ray to just beyond the surface (the walk stops short of its end
    // cell; the occupied cell wins where the two meet).
    const Vec3 h = surface + u * (1e-2 * res);
    if (tree_->computeRayKeys(o, f(h), ray)) freeCells.insert(ray.begin(), ray.end());
    if (inside) occupied.insert(k);
  }
  for (const Vec3& m : missEnds) {
    if ((m - origin).norm() < atSensor) continue;
    if (tree_->computeRayKeys(o, f(m), ray)) freeCells.insert(ray.begin(), ray.end());
  }
  for (const octomap::OcTreeKey& k : freeCells)
    if (occupied.find(k) == occupied.end()) tree_->updateNode(k, false, /*lazy_eval=*/true);
  for (const octomap::OcTreeKey& k : occupied) {
    const octomap::OcTreeNode* n = tree_->updateNode(k, true, /*lazy_eval=*/true);
    // The time it first became occupied (a cell freed before may need several hits), kept once.
    if (times_ && n != nullptr && tree_->isNodeOccupied(n)) times_->first.emplace(k, time);
  }
  innerStale_ = true;
  ++revision_;
}

void SensedMap::trackOccupiedTimes() {
  if (times_) return;
  times_ = std::make_unique<Times>();
  updateInner();
  const unsigned depth = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    // A pruned leaf stands for all the finest cells inside it.
    const octomap::OcTreeKey k = it.getKey();
    const unsigned span = 1U << (depth - it.getDepth());
    const unsigned base = ~(span - 1U);
    for (unsigned i = 0; i < span; ++i)
      for (unsigned j = 0; j < span; ++j)
        for (unsigned l = 0; l < span; ++l)
          times_->first.emplace(octomap::OcTreeKey(static_cast<octomap::key_type>((k[0] & base) + i),
                                                   static_cast<octomap::key_type>((k[1] & base) + j),
                                                   static_cast<octomap::key_type>((k[2] & base) + l)),
                                0.0);
  }
}

std::vector<SensedMap::TimedCell> SensedMap::occupiedCells() const {
  std::vector<TimedCell> out;
  if (!times_) return out;
  updateInner();
  std::vector<std::pair<octomap::OcTreeKey, double>> keys(times_->first.begin(), times_->first.end());
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(&a.first[0], &a.first[0] + 3, &b.first[0], &b.first[0] + 3);
  });
  for (const auto& [k, t] : keys) {
    const octomap::OcTreeNode* n = tree_->search(k);
    if (n == nullptr || !tree_->isNodeOccupied(n)) continue;  // freed again by later scans
    const octomap::point3d c = tree_->keyToCoord(k);
    out.push_back({Vec3(c.x(), c.y(), c.z()), t});
  }
  return out;
}

std::unique_ptr<OccupancyWorld> SensedMap::snapshot(UnknownPolicy unknown, const Aabb& box) const {
  updateInner();
  return std::make_unique<OccupancyWorld>(std::make_shared<octomap::OcTree>(*tree_), unknown,
                                          "the station's sensed map", kMaxGridBytes, box);
}

void SensedMap::updateInner() const {
  if (!innerStale_) return;
  tree_->updateInnerOccupancy();
  innerStale_ = false;
}

std::vector<Aabb> SensedMap::occupiedBoxes() const {
  updateInner();
  std::vector<Aabb> out;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const Vec3 c(it.getX(), it.getY(), it.getZ());
    out.push_back({c - Vec3::Constant(h), c + Vec3::Constant(h)});
  }
  return out;
}

bool SensedMap::segmentClear(const Vec3& a, const Vec3& b) const {
  const Vec3 d = b - a;
  const double len = d.norm();
  if (!(len > 0.0)) return true;
  updateInner();
  const double res = tree_->getResolution();
  octomap::point3d end;
  // Unknown cells are traversed (ignoreUnknownCells), so only an occupied cell on the way
  // blocks; an origin inside an occupied cell counts as blocked (OctoMap returns true at once).
  // OctoMap's range limit is measured to cell centres, so cast a cell diagonal further and
  // keep a hit only when the segment enters that cell before b.
  if (!tree_->castRay(octomap::point3d(static_cast<float>(a.x()), static_cast<float>(a.y()), static_cast<float>(a.z())),
                      octomap::point3d(static_cast<float>(d.x()), static_cast<float>(d.y()), static_cast<float>(d.z())),
                      end, true, len + std::sqrt(3.0) * res))
    return true;
  const Vec3 c(end.x(), end.y(), end.z());
  double enter = 0.0;  // slab test: where the ray from a enters the hit cell's box
  for (int k = 0; k < 3; ++k) {
    const double lo = c[k] - 0.5 * res, hi = c[k] + 0.5 * res, u = d[k] / len;
    if (std::abs(u) < 1e-15) continue;  // parallel to this slab: inside it, or castRay would not hit
    enter = std::max(enter, std::min((lo - a[k]) / u, (hi - a[k]) / u));
  }
  return enter > len;
}

double SensedMap::knownVolume() const {
  updateInner();
  double v = 0.0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const double s = it.getSize();
    v += s * s * s;
  }
  return v;
}

SensedMap::Agreement SensedMap::agreementWith(const OccupancyWorld& truth, const Aabb& region) const {
  updateInner();
  Agreement a;
  long long agree = 0;
  const double r = truth.resolution();
  const Vec3& o = truth.gridOrigin();
  const auto dims = truth.gridDims();
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Vec3 c = o + (Vec3(i, j, k) + Vec3::Constant(0.5)) * r;
        if (!region.contains(c)) continue;
        const Cell t = truth.cellAt(c);
        if (t == Cell::Unknown) continue;
        const octomap::OcTreeNode* n = tree_->search(f(c));
        if (n == nullptr) continue;
        ++a.cells;
        agree += (tree_->isNodeOccupied(n) == (t == Cell::Occupied)) ? 1 : 0;
      }
  a.fraction = a.cells > 0 ? static_cast<double>(agree) / static_cast<double>(a.cells) : 0.0;
  return a;
}

void SensedMap::write(const std::string& path) const {
  updateInner();
  writeBinaryTree(*tree_, path);
}

double SensedMap::resolution() const { return tree_->getResolution(); }

}  // namespace vmcs::mapping
