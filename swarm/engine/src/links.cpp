#include "vmcs/swarm/links.hpp"

#include <algorithm>
#include <cmath>

namespace vmcs::swarm {

double multiWallReach(double commRange, int walls, double wallLossDb) {
  return commRange * std::pow(10.0, -static_cast<double>(walls) * wallLossDb / 20.0);
}

LinkTable::LinkTable(const LinkOptions& o, const mapping::Environment& env, int nodes)
    : o_(o), env_(env), nodes_(nodes) {}

void LinkTable::beginStep(double t) {
  if (!filters() || t + 1e-12 < nextUpdate_) return;
  cache_.clear();
  nextUpdate_ = t + o_.updateInterval;
}

bool LinkTable::linked(int a, int b, const Vec3& pa, const Vec3& pb) {
  if (!filters()) return true;
  const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
  const std::uint64_t key = lo * static_cast<std::uint64_t>(nodes_ + 1) + hi;
  if (const auto it = cache_.find(key); it != cache_.end()) return it->second;
  ++checks_;
  const int walls = env_.wallsCrossed(pa, pb, o_.unknownBlocks);
  bool up = walls == 0;
  if (o_.model == LinkModel::MultiWall) up = (pa - pb).norm() < multiWallReach(o_.commRange, walls, o_.wallLossDb);
  cache_.emplace(key, up);
  return up;
}

}  // namespace vmcs::swarm
