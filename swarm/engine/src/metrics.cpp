#include "vmcs/swarm/metrics.hpp"

#include "vmcs/swarm/sensing_map.hpp"

#include <algorithm>
#include <cmath>

namespace vmcs::swarm {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Next-hop changes between @p prev and the current broadcasts (then @p prev := current).
int countChanges(std::vector<TopologyState>& prev, const std::vector<TopologyState>& now) {
  if (prev.empty()) prev = now;  // the first step: the controller's state after reset
  int changes = 0;
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (!(now[i].nextHops == prev[i].nextHops)) ++changes;
    prev[i] = now[i];
  }
  return changes;
}
}  // namespace

SeriesRecorder::SeriesRecorder(long long sampleEvery, long long uvSampleEvery, const NetworkMetrics& network)
    : sampleEvery_(std::max<long long>(1, sampleEvery)),
      uvSampleEvery_(std::max<long long>(1, uvSampleEvery)),
      network_(&network) {}

void SeriesRecorder::onDecided(const StepView& sim, double t) {
  changesSinceSample_ += network_->changesLastStep();
  const auto& uvs = sim.uvs();
  const auto& hops = sim.trueHops();
  const auto& nearest = sim.nearestUvDistances();
  const std::size_t n = uvs.size();
  const long long k = sim.stepIndex();
  if (k % sampleEvery_ == 0) {
    TimeSample s;
    s.time = t;
    s.load = sim.ledger();
    s.activeTargets = static_cast<int>(sim.activeTargets().size());
    int connected = 0;
    double hopSum = 0.0, speedSum = 0.0;
    double minD = kInf;
    for (std::size_t i = 0; i < n; ++i) {
      if (hops[i] > 0) {
        ++connected;
        hopSum += hops[i];
      }
      speedSum += uvs[i].velocity.norm();
      minD = std::min(minD, nearest[i]);
    }
    s.connectedFraction = static_cast<double>(connected) / static_cast<double>(n);
    if (const SensingMaps* m = sim.sensingMaps()) s.mappedVolume = m->stationVolume();
    s.meanTrueHops = connected > 0 ? hopSum / connected : 0.0;
    s.meanSpeed = speedSum / static_cast<double>(n);
    s.minUvDistance = minD;
    s.topologyChanges = changesSinceSample_;
    changesSinceSample_ = 0;
    timeSeries_.push_back(s);
  }
  if (k % uvSampleEvery_ == 0) {
    const auto& broadcast = sim.broadcasts();
    const auto& ops = sim.operations();
    for (std::size_t i = 0; i < n; ++i) {
      UvSample u;
      u.time = t;
      u.uv = static_cast<UvId>(i);
      u.position = uvs[i].position;
      u.load = uvs[i].load;
      u.collected = uvs[i].collected;
      u.delivered = uvs[i].delivered;
      u.nearestUvDistance = nearest[i];
      u.trueHops = hops[i];
      u.believedHops = broadcast[i].hopCount;
      u.nextHops = broadcast[i].nextHops;
      u.levels = ops[i].levels;
      uvSeries_.push_back(std::move(u));
    }
  }
}

void NetworkMetrics::onDecided(const StepView& sim, double /*t*/) {
  const auto& hops = sim.trueHops();
  const auto& nearest = sim.nearestUvDistances();
  const std::size_t n = hops.size();
  const auto& contact = sim.inContact();  // the simulator's contact state at t
  const bool spawned = !sim.targets().empty();
  wasInContact_.resize(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (hops[i] > 0) ++connectedUvSteps_;
    minUvDistance_ = std::min(minUvDistance_, nearest[i]);
    if (contact[i] && !wasInContact_[i]) ++contacts_;
    wasInContact_[i] = contact[i];
    if (spawned) minUvDistanceAfterSpawn_ = std::min(minUvDistanceAfterSpawn_.value_or(kInf), nearest[i]);
  }
  changesLastStep_ = countChanges(prev_, sim.broadcasts());
  topologyChanges_ += changesLastStep_;
  uvSteps_ += static_cast<long long>(n);
  neighborEntries_ += sim.neighborEntries();
}

void NetworkMetrics::contribute(RunSummary& s) const {
  s.minUvDistance = minUvDistance_;
  s.minUvDistanceAfterSpawn = minUvDistanceAfterSpawn_;
  s.connectivityFraction = uvSteps_ > 0 ? static_cast<double>(connectedUvSteps_) / static_cast<double>(uvSteps_) : 0.0;
  s.topologyChanges = topologyChanges_;
  s.uvContacts = contactEvents();
  s.meanNeighbors = uvSteps_ > 0 ? static_cast<double>(neighborEntries_) / static_cast<double>(uvSteps_) : 0.0;
}

void CollisionMetrics::onStepped(const StepView& sim, double tAfter) {
  const auto& hit = sim.colliding();
  const auto& uvs = sim.uvs();
  const double body = sim.scenario().uvs.bodyRadius;
  const mapping::Environment& env = sim.environment();
  colliding_.resize(hit.size(), false);
  for (std::size_t i = 0; i < hit.size(); ++i) {
    if (hit[i]) {
      ++collisionUvSteps_;
      if (!colliding_[i]) {
        ++collisions_;
        if (!firstCollisionTime_) firstCollisionTime_ = tAfter;
      }
    }
    colliding_[i] = hit[i];
    const double c = env.clearance(uvs[i].position);
    if (std::isfinite(c)) minClearance_ = std::min(minClearance_, hit[i] ? 0.0 : std::max(0.0, c - body));
  }
}

void CollisionMetrics::contribute(RunSummary& s) const {
  s.collisions = collisions_;
  s.collisionUvSteps = collisionUvSteps_;
  s.firstCollisionTime = firstCollisionTime_;
  if (std::isfinite(minClearance_)) s.minObstacleClearance = minClearance_;
}

LoadMetrics::LoadMetrics(std::vector<std::pair<std::string, std::string>> channels, std::size_t numUvs, double dt)
    : handled_(numUvs, 0.0), dt_(dt), levelSums_(channels.size(), 0.0), channels_(std::move(channels)) {}

void LoadMetrics::onDecided(const StepView& sim, double /*t*/) {
  const auto& ops = sim.operations();
  for (const Operation& op : ops) {
    for (std::size_t c = 0; c < levelSums_.size() && c < op.levels.size(); ++c) levelSums_[c] += op.levels[c];
  }
  ++levelSamples_;
}

void LoadMetrics::onStepped(const StepView& sim, double /*tAfter*/) {
  const auto& uvs = sim.uvs();
  // Targets live during this step's transfer (the active set is refreshed next step).
  const bool liveTargets = !sim.activeTargets().empty();
  const double cap = sim.scenario().uvs.capacity;
  const auto& failed = sim.failed();
  for (std::size_t i = 0; i < uvs.size(); ++i) {
    const UvState& u = uvs[i];
    if (!failed.empty() && failed[i] != 0) continue;  // a failed UV is down, not stalled
    const double handled = u.collected + u.delivered;
    const bool moved = handled != handled_[i];
    handled_[i] = handled;
    if (liveTargets && !moved && u.velocity.squaredNorm() < kStallSpeed * kStallSpeed) ++stalledUvSteps_;
    if (u.load >= cap) ++fullUvSteps_;
  }
}

void LoadMetrics::contribute(RunSummary& s) const {
  s.stalledUvSteps = stalledUvSteps_;
  s.fullNotUnloadingUvSeconds = static_cast<double>(fullUvSteps_) * dt_;
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const double denom = static_cast<double>(levelSamples_) * static_cast<double>(handled_.size());
    s.meanLevels.emplace_back(channels_[c].first + "_" + channels_[c].second, denom > 0 ? levelSums_[c] / denom : 0.0);
  }
}

StallMetrics::StallMetrics(const StallOptions& o, std::size_t numUvs, double dt)
    : uvs_(numUvs, StallDetector(o)), dt_(dt) {}

void StallMetrics::onDecided(const StepView& sim, double t) {
  const auto& obs = sim.observations();
  const auto& failed = sim.failed();
  for (std::size_t i = 0; i < uvs_.size() && i < obs.size(); ++i) {
    // What the UV itself knows (stall.hpp); a failed UV has no goal.
    const bool goal = hasGoal(obs[i]) && (failed.empty() || failed[i] == 0);
    if (uvs_[i].update(t, obs[i].position, obs[i].load, goal)) ++stalledUvSteps_;
  }
}

void StallMetrics::contribute(RunSummary& s) const {
  s.stalls = 0;
  for (const StallDetector& d : uvs_) s.stalls += d.episodes();
  s.stalledUvSeconds = static_cast<double>(stalledUvSteps_) * dt_;
}

StandardMetrics::StandardMetrics(long long sampleEvery, long long uvSampleEvery,
                                 std::vector<std::pair<std::string, std::string>> channels, std::size_t numUvs,
                                 double dt, const StallOptions& stall)
    : series_(sampleEvery, uvSampleEvery, network_),
      load_(std::move(channels), numUvs, dt),
      stall_(stall, numUvs, dt),
      order_{&network_, &series_, &collisions_, &load_, &stall_} {}

}  // namespace vmcs::swarm
