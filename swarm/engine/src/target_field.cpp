#include "vmcs/swarm/target_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace vmcs::swarm {

namespace {
constexpr int kMaxPlacementTries = 10000;
constexpr std::size_t kBruteForceTargets = 64;  // a scan beats a tree query for few targets
}  // namespace

TargetField::TargetField(const Scenario& s, const mapping::Environment& env)
    : env_(env),
      mission_(s.mission),
      box_(env.bounds()),
      keepOut_(s.uvs.bodyRadius + s.world.placementClearance),
      timeout_(s.time.timeout),
      reach_(env, s.gatewayPosition(), s.uvs.bodyRadius),
      rng_(makeStream(s.seed, streams::kTargets)),
      planned_(s.mission.schedule == TargetSchedule::Batch ? s.mission.targetCount : -1),
      nextSpawnTime_(s.mission.spawnTime) {}

TargetState TargetField::draw(double t) {
  const double m = mission_.targetMargin;
  const Vec3 lo = box_.min + Vec3::Constant(m);
  const Vec3 hi = box_.max - Vec3::Constant(m);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uz(lo.z(), hi.z());
  std::uniform_real_distribution<double> load(mission_.loadMin, mission_.loadMax);
  TargetState tg;
  tg.id = static_cast<TargetId>(targets_.size());
  tg.spawnTime = t;
  for (int attempt = 0; attempt < kMaxPlacementTries; ++attempt) {
    // One draw per statement, z first (see Simulator's UV placement).
    const double pz = uz(rng_);
    const double py = uy(rng_);
    const double px = ux(rng_);
    const Vec3 p(px, py, pz);
    if (env_.isFree(p, keepOut_) && reach_.contains(p)) {
      tg.position = p;
      tg.initialLoad = tg.remaining = load(rng_);
      return tg;
    }
  }
  // Free space with room is a small share of the box (a corridor, a room under a low ceiling):
  // the target goes to a point of a lattice over the box with room, drawn from the same stream.
  // Runs whose draws succeed never get here.
  if (!latticeBuilt_) {
    latticeBuilt_ = true;
    lattice_ = pointsWithRoom(env_, lo, hi, keepOut_, 1e6, [this](const Vec3& p) { return reach_.contains(p); });
  }
  if (lattice_.empty())
    throw std::runtime_error("could not place target " + std::to_string(tg.id) +
                             " in free space: no point of the world box with room (mission.target_margin_m inside "
                             "the box, uvs.body_radius_m + world.placement_clearance_m from obstacles) that a UV "
                             "can reach from the gateway");
  std::uniform_int_distribution<std::size_t> pick(0, lattice_.size() - 1);
  tg.position = lattice_[pick(rng_)];
  tg.initialLoad = tg.remaining = load(rng_);
  return tg;
}

void TargetField::spawnDue(double t) {
  const double eps = 1e-9;
  if (planned_ >= 0) {
    if (static_cast<int>(targets_.size()) < planned_ && t + eps >= nextSpawnTime_) {
      for (int k = 0; k < planned_; ++k) targets_.push_back(draw(t));
      dirty_ = true;
    }
    return;
  }
  while (t + eps >= nextSpawnTime_ && nextSpawnTime_ < timeout_) {
    targets_.push_back(draw(t));
    dirty_ = true;
    nextSpawnTime_ = mission_.spawnTime + mission_.interval * static_cast<double>(targets_.size());
  }
}

void TargetField::refreshActive() {
  if (dirty_) {
    active_.clear();
    activeIndex_.clear();
    std::vector<Vec3> pts;
    for (std::size_t k = 0; k < targets_.size(); ++k) {
      const TargetState& tg = targets_[k];
      if (tg.remaining > 0.0) {
        active_.push_back({tg.id, tg.position, tg.remaining});
        activeIndex_.push_back(k);
        pts.push_back(tg.position);
      }
    }
    index_.build(pts);
    dirty_ = false;
  } else {
    for (std::size_t a = 0; a < active_.size(); ++a) active_[a].remaining = targets_[activeIndex_[a]].remaining;
  }
}

void TargetField::gatherHeard(std::span<const Vec3> positions) {
  const double range = mission_.targetBroadcastRange;
  if (!std::isfinite(range)) return;
  const std::size_t n = positions.size();
  heard_.clear();
  heardOffset_.assign(n + 1, 0);
  const bool scan = active_.size() <= kBruteForceTargets;
  const double r2 = range * range;
  for (std::size_t i = 0; i < n; ++i) {
    if (scan) {
      for (const TargetBroadcast& tb : active_) {
        if ((tb.position - positions[i]).squaredNorm() < r2) heard_.push_back(tb);
      }
    } else {
      index_.radiusSearch(positions[i], range, scratch_, false);
      for (const auto& [a, d] : scratch_) heard_.push_back(active_[static_cast<std::size_t>(a)]);
    }
    heardOffset_[i + 1] = heard_.size();
  }
}

std::span<const TargetBroadcast> TargetField::heardBy(std::size_t i) const {
  if (!std::isfinite(mission_.targetBroadcastRange)) return active_;
  return {heard_.data() + heardOffset_[i], heardOffset_[i + 1] - heardOffset_[i]};
}

void TargetField::collect(UvState& u, double budget, double tAfter) {
  if (budget <= 0.0 || active_.empty()) return;
  // The pickup test is d <= pickupDistance; the index query is strict, so widen it by a hair.
  const double pickQuery = mission_.pickupDistance * (1.0 + 1e-12);
  if (active_.size() <= kBruteForceTargets) {
    scratch_.clear();
    for (std::size_t a = 0; a < active_.size(); ++a) {
      const double d2 = (active_[a].position - u.position).squaredNorm();
      if (d2 <= pickQuery * pickQuery) scratch_.emplace_back(static_cast<int>(a), std::sqrt(d2));
    }
    std::sort(scratch_.begin(), scratch_.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
  } else {
    index_.radiusSearch(u.position, pickQuery, scratch_);  // sorted nearest first
  }
  for (const auto& [a, d] : scratch_) {
    if (budget <= 0.0) break;
    TargetState& tg = targets_[activeIndex_[static_cast<std::size_t>(a)]];
    if (tg.remaining <= 0.0 || d > mission_.pickupDistance) continue;
    double amount = std::min(budget, tg.remaining);
    tg.remaining -= amount;
    if (tg.remaining <= 1e-12 * tg.initialLoad) {
      amount += tg.remaining;  // absorb rounding dust so targets reach exactly 0
      tg.remaining = 0.0;
      tg.emptiedTime = tAfter;
      dirty_ = true;
    }
    u.load += amount;
    u.collected += amount;
    budget -= amount;
  }
}

}  // namespace vmcs::swarm
