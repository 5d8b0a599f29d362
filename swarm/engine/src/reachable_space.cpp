#include "vmcs/swarm/reachable_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vmcs::swarm {

ReachableSpace::ReachableSpace(const mapping::Environment& env, const Vec3& from, double radius, double maxPoints)
    : box_(env.bounds()) {
  const double res = env.resolution();
  if (!(res > 0.0)) {
    open_ = true;
    return;
  }
  const Vec3 size = box_.size();
  h_ = std::max(res, std::cbrt(size.prod() / maxPoints));
  nx_ = std::max(1, static_cast<int>(std::floor(size.x() / h_)) + 1);
  ny_ = std::max(1, static_cast<int>(std::floor(size.y() / h_)) + 1);
  nz_ = std::max(1, static_cast<int>(std::floor(size.z() / h_)) + 1);
  mask_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nz_), 0);
  // A point counts when a body less one step fits there; never a point inside an obstacle
  // (clearance 0), even when the step is wider than the body.
  const double need = radius - h_;
  for (int k = 0; k < nz_; ++k)
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        const Vec3 p = (box_.min + h_ * Vec3(i, j, k)).cwiseMin(box_.max);
        const double c = env.clearance(p);
        mask_[index(i, j, k)] = (need > 0.0 ? c >= need : c > 0.0) ? 1 : 0;
      }
  // The seed: the lattice point nearest @p from that is free enough (the gateway has room, so
  // one of its cell's corners is).
  auto clampIndex = [](double v, int n) { return std::clamp(static_cast<int>(std::lround(v)), 0, n - 1); };
  const Vec3 g = (from - box_.min) / h_;
  std::size_t seed = mask_.size();
  double best = std::numeric_limits<double>::infinity();
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int i = clampIndex(g.x() + di, nx_), j = clampIndex(g.y() + dj, ny_), k = clampIndex(g.z() + dk, nz_);
        const double d = (box_.min + h_ * Vec3(i, j, k) - from).squaredNorm();
        if (mask_[index(i, j, k)] != 0 && d < best) {
          best = d;
          seed = index(i, j, k);
        }
      }
  if (seed == mask_.size()) return;  // nothing reachable: the caller's own checks say why
  std::vector<std::size_t> queue{seed};
  mask_[seed] = 2;
  const auto sx = static_cast<std::size_t>(nx_), sxy = sx * static_cast<std::size_t>(ny_);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t c = queue[q];
    const std::size_t i = c % sx, j = (c / sx) % static_cast<std::size_t>(ny_), k = c / sxy;
    auto visit = [&](std::size_t n) {
      if (mask_[n] == 1) {
        mask_[n] = 2;
        queue.push_back(n);
      }
    };
    if (i > 0) visit(c - 1);
    if (i + 1 < sx) visit(c + 1);
    if (j > 0) visit(c - sx);
    if (j + 1 < static_cast<std::size_t>(ny_)) visit(c + sx);
    if (k > 0) visit(c - sxy);
    if (k + 1 < static_cast<std::size_t>(nz_)) visit(c + sxy);
  }
  reached_ = queue.size();
}

bool ReachableSpace::contains(const Vec3& p) const {
  if (open_) return ((p - box_.min).array() >= 0.0).all() && ((box_.max - p).array() >= 0.0).all();
  if (mask_.empty()) return false;
  const Vec3 g = (p - box_.min) / h_;
  const int i0 = std::clamp(static_cast<int>(std::floor(g.x())), 0, nx_ - 1);
  const int j0 = std::clamp(static_cast<int>(std::floor(g.y())), 0, ny_ - 1);
  const int k0 = std::clamp(static_cast<int>(std::floor(g.z())), 0, nz_ - 1);
  for (int dk = 0; dk <= 1; ++dk)
    for (int dj = 0; dj <= 1; ++dj)
      for (int di = 0; di <= 1; ++di) {
        const int i = std::min(i0 + di, nx_ - 1), j = std::min(j0 + dj, ny_ - 1), k = std::min(k0 + dk, nz_ - 1);
        if (mask_[index(i, j, k)] == 2) return true;
      }
  return false;
}

}  // namespace vmcs::swarm
