#include "vmcs/swarm/geodesic.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>

namespace vmcs::swarm {

namespace {
/// Whether a move from cell @p c by (@p dx, @p dy, @p dz) (each -1, 0 or 1) cuts no blocked
/// corner: a diagonal move needs every other cell of its sub-cube free. The wavefront and its
/// descent both step by it, so no path squeezes through a thin wall's corner.
bool cornerClear(const FreeGrid& g, const std::array<int, 3>& c, int dx, int dy, int dz) {
  if (std::abs(dx) + std::abs(dy) + std::abs(dz) <= 1) return true;
  for (int m = 1; m < 7; ++m) {
    const int ox = (m & 1) ? dx : 0, oy = (m & 2) ? dy : 0, oz = (m & 4) ? dz : 0;
    if ((ox == dx && oy == dy && oz == dz) || (ox == 0 && oy == 0 && oz == 0)) continue;
    if (!g.free(g.index({c[0] + ox, c[1] + oy, c[2] + oz}))) return false;
  }
  return true;
}
}  // namespace

void FreeGrid::sizeOver(const mapping::Aabb& b) {
  if (!(cell_ > 0.0) || !std::isfinite(cell_))
    throw std::invalid_argument("geodesic cell: expected a positive edge in m");
  origin_ = b.min;
  std::array<double, 3> n{};
  double total = 1.0;
  for (int a = 0; a < 3; ++a) {
    n[static_cast<std::size_t>(a)] = std::max(1.0, std::ceil((b.max[a] - b.min[a]) / cell_ - 1e-9));
    total *= n[static_cast<std::size_t>(a)];
  }
  // Counted in double first: a tiny cell must not overflow the int dimensions.
  if (!(total <= static_cast<double>(1U << 27)))
    throw std::invalid_argument(
        "vmcs.geodesic_cell_m / vmcs.geodesic_cell_radii: expected at most 2^27 cells over "
        "the world box, got " +
        std::to_string(static_cast<long long>(std::min(total, 9e18))) + " cells of " + mapping::formatNumber(cell_) +
        " m (use larger cells)");
  for (std::size_t a = 0; a < 3; ++a) dims_[a] = static_cast<int>(n[a]);
  free_.assign(static_cast<std::size_t>(total), 0);
}

FreeGrid::FreeGrid(const mapping::Environment& env, double cell, double bodyRadius, double repulsionRange)
    : cell_(cell) {
  sizeOver(env.bounds());
  if (repulsionRange > 0.0) cost_.assign(free_.size(), 1.0F);
  for (int k = 0; k < dims_[2]; ++k)
    for (int j = 0; j < dims_[1]; ++j)
      for (int i = 0; i < dims_[0]; ++i) {
        const std::array<int, 3> c{i, j, k};
        const std::size_t at = index(c);
        free_[at] = env.isFree(centre(c), bodyRadius) ? 1 : 0;
        if (repulsionRange > 0.0 && free_[at] != 0) {
          const double clear = std::max(env.clearance(centre(c)), 1e-3);
          if (clear < repulsionRange) cost_[at] = static_cast<float>(1.0 + std::log(repulsionRange / clear));
        }
      }
}

FreeGrid::FreeGrid(const mapping::Aabb& box, std::span<const mapping::Aabb> occupied, double cell, double bodyRadius,
                   double repulsionRange)
    : cell_(cell) {
  sizeOver(box);
  std::fill(free_.begin(), free_.end(), std::uint8_t{1});
  const double reach = std::max(bodyRadius, repulsionRange);
  std::vector<float> clear(repulsionRange > 0.0 ? free_.size() : 0, std::numeric_limits<float>::infinity());
  for (const mapping::Aabb& o : occupied) {
    std::array<int, 3> lo{}, hi{};
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      // Cells whose centre (origin + (i + 0.5) cell) lies within reach of the box on this axis.
      lo[ua] = std::max(0, static_cast<int>(std::ceil((o.min[a] - reach - origin_[a]) / cell_ - 0.5)));
      hi[ua] = std::min(dims_[ua] - 1, static_cast<int>(std::floor((o.max[a] + reach - origin_[a]) / cell_ - 0.5)));
      inside = inside && lo[ua] <= hi[ua];
    }
    if (!inside) continue;
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) {
          const std::array<int, 3> c{i, j, k};
          const Vec3 p = centre(c);
          const double d = (p - p.cwiseMax(o.min).cwiseMin(o.max)).norm();  // to the box (0 inside)
          const std::size_t at = index(c);
          if (d < bodyRadius) free_[at] = 0;
          if (!clear.empty() && d < clear[at]) clear[at] = static_cast<float>(d);
        }
  }
  if (repulsionRange > 0.0) {
    cost_.assign(free_.size(), 1.0F);
    for (std::size_t at = 0; at < free_.size(); ++at) {
      const double c = std::max(static_cast<double>(clear[at]), 1e-3);
      if (free_[at] != 0 && c < repulsionRange) cost_[at] = static_cast<float>(1.0 + std::log(repulsionRange / c));
    }
  }
}

std::array<int, 3> FreeGrid::cellOf(const Vec3& p) const {
  std::array<int, 3> c{};
  for (int a = 0; a < 3; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    const double f = std::floor((p[a] - origin_[a]) / cell_);
    c[ua] = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(dims_[ua] - 1)));
  }
  return c;
}

Vec3 FreeGrid::centre(const std::array<int, 3>& c) const {
  return origin_ + (Vec3(c[0], c[1], c[2]) + Vec3::Constant(0.5)) * cell_;
}

GeodesicField::GeodesicField(std::shared_ptr<const FreeGrid> grid, const Vec3& goal)
    : grid_(std::move(grid)), goal_(goal) {
  const FreeGrid& g = *grid_;
  constexpr float inf = std::numeric_limits<float>::infinity();
  dist_.assign(g.size(), inf);
  len_.assign(g.size(), inf);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const auto dims = g.dims();
  const std::array<int, 3> gc = g.cellOf(goal);
  // Seeds: the goal's cell, or (blocked) the free cells within two cells of it.
  const int reach = g.free(g.index(gc)) ? 0 : 2;
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        const std::array<int, 3> c{gc[0] + dx, gc[1] + dy, gc[2] + dz};
        if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= dims[0] || c[1] >= dims[1] || c[2] >= dims[2]) continue;
        const std::size_t i = g.index(c);
        if (!g.free(i)) continue;
        const double d = (g.centre(c) - goal).norm();
        if (d < dist_[i]) {
          dist_[i] = static_cast<float>(d);
          len_[i] = static_cast<float>(d);
          open.emplace(d, i);
        }
      }
  const double step[4] = {0.0, g.cell(), g.cell() * std::sqrt(2.0), g.cell() * std::sqrt(3.0)};
  const std::size_t nx = static_cast<std::size_t>(dims[0]), nxy = nx * static_cast<std::size_t>(dims[1]);
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (static_cast<float>(d) > dist_[i]) continue;  // a stale entry (the field is stored as float)
    const int k = static_cast<int>(i / nxy), j = static_cast<int>((i % nxy) / nx), x = static_cast<int>(i % nx);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int n = std::abs(dx) + std::abs(dy) + std::abs(dz);
          if (n == 0) continue;
          const int a = x + dx, b = j + dy, c = k + dz;
          if (a < 0 || b < 0 || c < 0 || a >= dims[0] || b >= dims[1] || c >= dims[2]) continue;
          const std::size_t q = g.index({a, b, c});
          if (!g.free(q)) continue;
          if (!cornerClear(g, {x, j, k}, dx, dy, dz)) continue;
          const double nd = d + step[n] * 0.5 * static_cast<double>(g.cost(i) + g.cost(q));
          if (static_cast<float>(nd) < dist_[q]) {
            dist_[q] = static_cast<float>(nd);
            len_[q] = len_[i] + static_cast<float>(step[n]);  // the path's true length
            open.emplace(nd, q);
          }
        }
  }
}

GeodesicField::Step GeodesicField::best(const Vec3& p) const {
  const FreeGrid& g = *grid_;
  const std::array<int, 3> c = g.cellOf(p);
  if (c == g.cellOf(goal_)) return {(goal_ - p).norm(), goal_};
  const auto dims = g.dims();
  double bestD = std::numeric_limits<double>::infinity(), bestLen = bestD;
  Vec3 bestP = p;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const std::array<int, 3> n{c[0] + dx, c[1] + dy, c[2] + dz};
        if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= dims[0] || n[1] >= dims[1] || n[2] >= dims[2]) continue;
        const double f = dist_[g.index(n)];
        if (!std::isfinite(f)) continue;
        if (!cornerClear(g, c, dx, dy, dz)) continue;  // as in the wavefront
        const Vec3 centre = g.centre(n);
        const double leg = (centre - p).norm();
        const double d = f + leg * g.cost(g.index(n));
        if (d < bestD) {
          bestD = d;
          bestLen = static_cast<double>(len_[g.index(n)]) + leg;
          bestP = centre;
        }
      }
  return {bestLen, bestP};
}

double GeodesicField::distance(const Vec3& p) const { return best(p).length; }

Vec3 GeodesicField::direction(const Vec3& p) const {
  const Step s = best(p);
  const Vec3 to = s.next - p;
  const double n = to.norm();
  return std::isfinite(s.length) && n > 1e-12 ? Vec3(to / n) : Vec3(Vec3::Zero());
}

GeodesicAttraction::GeodesicAttraction(const mapping::Environment& env, double cell, double bodyRadius,
                                       double repulsionRange)
    : env_(&env), box_(env.bounds()), cell_(cell), bodyRadius_(bodyRadius), repulsionRange_(repulsionRange) {}

GeodesicAttraction::GeodesicAttraction(const mapping::SensedMap& map, const mapping::Aabb& box, double cell,
                                       double bodyRadius, double repulsionRange, double refresh)
    : map_(&map), box_(box), cell_(cell), bodyRadius_(bodyRadius), repulsionRange_(repulsionRange), refresh_(refresh) {}

GeodesicAttraction::Pull GeodesicAttraction::toward(std::uint64_t key, const Vec3& goal, const Vec3& p, double time) {
  Pull out;
  const Vec3 to = goal - p;
  out.distance = to.norm();
  if (out.distance <= 0.0) return out;
  // In view: the paper's straight line (in open space always, so nothing is ever built there).
  const bool inView =
      env_ != nullptr ? !env_->castRay(p, to / out.distance, out.distance).has_value() : map_->segmentClear(p, goal);
  if (inView) {
    out.direction = to / out.distance;
    return out;
  }
  out.straight = false;
  const auto t0 = std::chrono::steady_clock::now();
  // A sensed map that has changed is made anew, at most every refresh_ s: its fields with it.
  if (map_ != nullptr && grid_ && map_->revision() != revision_ && time >= nextRemake_) {
    grid_.reset();
    fields_.clear();
  }
  if (!grid_) {
    if (env_ != nullptr) {
      grid_ = std::make_shared<const FreeGrid>(*env_, cell_, bodyRadius_, repulsionRange_);
    } else {
      const std::vector<mapping::Aabb> occupied = map_->occupiedBoxes();
      grid_ = std::make_shared<const FreeGrid>(box_, occupied, cell_, bodyRadius_, repulsionRange_);
      revision_ = map_->revision();
      nextRemake_ = time + refresh_;
    }
    ++gridsMade_;
  }
  auto it = std::find_if(fields_.begin(), fields_.end(), [&](const auto& f) { return f.first == key; });
  if (it == fields_.end() || !(it->second->goal() - goal).isZero(0.0)) {
    if (it != fields_.end()) fields_.erase(it);  // a goal that moved (never for targets): made anew
    fields_.emplace_back(key, std::make_unique<GeodesicField>(grid_, goal));
    it = std::prev(fields_.end());
    ++fieldsMade_;
  }
  buildSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.distance = it->second->distance(p);
  out.direction = it->second->direction(p);
  return out;
}

}  // namespace vmcs::swarm
