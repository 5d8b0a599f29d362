#include "vmcs/swarm/simulator.hpp"

#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/fit.hpp"
#include "vmcs/swarm/network.hpp"
#include "vmcs/swarm/ray_sensor.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace vmcs::swarm {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxPlacementTries = 10000;
constexpr std::size_t kBruteForceTargets = 64;

std::string fmtPoint(const Vec3& p) {
  std::ostringstream os;
  os << "[" << p.x() << ", " << p.y() << ", " << p.z() << "]";
  return os.str();
}
}  // namespace

double jainIndex(std::span<const double> x) {
  double s = 0.0, s2 = 0.0;
  for (double v : x) {
    s += v;
    s2 += v * v;
  }
  if (x.empty() || s2 <= 0.0) return 1.0;
  return s * s / (static_cast<double>(x.size()) * s2);
}

Simulator::Simulator(Scenario scenario, const mapping::Environment& env, Controller& controller, ObstacleSensor* sensor)
    : scenario_(std::move(scenario)),
      env_(env),
      controller_(controller),
      sensor_(sensor),
      targetRng_(makeStream(scenario_.seed, streams::kTargets)),
      neighbors_(std::max(scenario_.network.commRange, 1e-9), std::max(0.05 * scenario_.network.commRange, 1e-6)) {
  scenario_.validate();
  box_ = env_.bounds();
  const mapping::Aabb want = scenario_.box();
  const double tol = 1e-9 * std::max(1.0, want.size().cwiseAbs().maxCoeff() + want.min.cwiseAbs().maxCoeff());
  if (((box_.min - want.min).array().abs() > tol).any() || ((box_.max - want.max).array().abs() > tol).any()) {
    throw std::invalid_argument("world.bounds_m: expected the environment's box [" + fmtPoint(box_.min) + ", " +
                                fmtPoint(box_.max) + "], got [" + fmtPoint(want.min) + ", " + fmtPoint(want.max) + "]");
  }
  if (!scenario_.worldFitted) {  // the box is known now: check what depends on it
    scenario_.worldFitted = true;
    scenario_.validate();
  }
  gateway_ = scenario_.gatewayPosition();
  station_ = scenario_.stationPosition();
  const double keepOut = scenario_.uvs.bodyRadius + scenario_.world.placementClearance;
  if (!env_.isFree(gateway_, keepOut))
    throw std::invalid_argument("mission.gateway_m: expected a point at least " + mapping::formatNumber(keepOut) +
                                " m from obstacles and the world boundary, got " + fmtPoint(gateway_) +
                                " (in or too close to an obstacle; set mission.gateway_m)");
  if (!env_.isFree(station_, keepOut))
    throw std::invalid_argument("mission.station_m: expected a point at least " + mapping::formatNumber(keepOut) +
                                " m from obstacles and the world boundary, got " + fmtPoint(station_) +
                                " (in or too close to an obstacle; set mission.station_m)");
  bodyChecker_ = env_.makeBodyChecker(std::max(scenario_.uvs.bodyRadius, 1e-3));

  const auto n = static_cast<std::size_t>(scenario_.uvs.count);
  uvs_.resize(n);
  placeUvs();
  if (scenario_.mission.schedule == TargetSchedule::Batch) {
    plannedTargets_ = scenario_.mission.targetCount;
  } else {
    plannedTargets_ = -1;
    throughputBound_ = swarm::throughputBound(scenario_, env_);
  }
  nextSpawnTime_ = scenario_.mission.spawnTime;

  MissionInfo info;
  info.numUvs = scenario_.uvs.count;
  info.seed = scenario_.seed;
  info.dt = scenario_.time.dt;
  controller_.reset(info);

  ops_.resize(n);
  observations_.resize(n);
  obstacles_.resize(n);
  broadcast_.resize(n);
  nearest_.assign(n, kInf);
  colliding_.assign(n, false);
  inContact_.assign(n, false);
  networkMetrics_ = std::make_unique<NetworkMetrics>();
  series_ = std::make_unique<SeriesRecorder>(std::llround(scenario_.time.sampleInterval / scenario_.time.dt),
                                             std::llround(scenario_.time.uvSampleInterval / scenario_.time.dt),
                                             *networkMetrics_);
  collisionMetrics_ = std::make_unique<CollisionMetrics>();
  loadMetrics_ = std::make_unique<LoadMetrics>(controller_.levelChannels(), n, scenario_.time.dt);
  stallMetrics_ = std::make_unique<StallMetrics>(scenario_.stall, n, scenario_.time.dt);

  links_ = std::make_unique<LinkTable>(scenario_.network.linkOptions(), env_, scenario_.uvs.count);
  if (scenario_.world.sensingMap) {
    if (sensor_ == nullptr)
      throw std::invalid_argument(
          "world.sensing_map: expected a world with a map (world.map) and sensor.enabled "
          "true, got open space or sensing off");
    const double res = scenario_.world.sensingResolution > 0.0 ? scenario_.world.sensingResolution
                       : env_.resolution() > 0.0               ? env_.resolution()
                                                               : 0.5;
    const double range =
        scenario_.sensor.range > 0.0 ? scenario_.sensor.range : vmcsOptionsFor(scenario_).potentials.collisionRange;
    if (std::sqrt(3.0) * range / res > 99000.0)  // OctoMap walks a ray into a 100000-key buffer
      throw std::invalid_argument(
          "world.sensing_resolution_m: expected at least " + mapping::formatNumber(std::sqrt(3.0) * range / 99000.0) +
          " m for a sensor range of " + mapping::formatNumber(range) + " m, got " + mapping::formatNumber(res));
    sensing_ = std::make_unique<SensingMaps>(scenario_.uvs.count, res, scenario_.world.sensingPrior);
    sensor_->keepScans(true);
  }
  gatewayLinked_.assign(n, 1);
  faultsOn_ = scenario_.faults.any();
  if (faultsOn_) {
    failed_.assign(n, 0);
    scheduled_ = scenario_.faults.scheduledFailures(scenario_.uvs.count);
    believed_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      failureRng_.push_back(makeStream(scenario_.seed, streams::kFailures, i));
      lossRng_.push_back(makeStream(scenario_.seed, streams::kBroadcastLoss, i));
      positionRng_.push_back(makeStream(scenario_.seed, streams::kPositionError, i));
    }
  }
}

void Simulator::failDue(double t) {
  auto fail = [&](std::size_t i) {
    if (failed_[i] != 0) return;
    failed_[i] = 1;
    ++failedCount_;
    lostLoad_ += uvs_[i].load;  // accounted, never silently vanished (ledger().lost)
    uvs_[i].load = 0.0;
    uvs_[i].velocity = Vec3::Zero();
  };
  while (nextScheduled_ < scheduled_.size() && scheduled_[nextScheduled_].first <= t + 1e-9)
    fail(static_cast<std::size_t>(scheduled_[nextScheduled_++].second));
  const double rate = scenario_.faults.failureRate;
  if (rate > 0.0) {
    const double p = -std::expm1(-rate * scenario_.time.dt);  // 1 - exp(-rate tau)
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t i = 0; i < uvs_.size(); ++i) {
      if (failed_[i] == 0 && u(failureRng_[i]) < p) fail(i);
    }
  }
}

void Simulator::filterForFaults(std::span<const std::size_t> offs, std::span<const int> ids,
                                std::span<const double> dist2) {
  const std::size_t n = uvs_.size();
  // The real graph without failed UVs (they relay nothing), then what each UV heard of it.
  graphOffsets_.assign(n + 1, 0);
  graphIds_.clear();
  heardOffsets_.assign(n + 1, 0);
  heardIds_.clear();
  heardDist2_.clear();
  const double loss = scenario_.faults.messageLoss;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (failed_[i] == 0) {
      for (std::size_t k = offs[i]; k < offs[i + 1]; ++k) {
        const int j = ids[k];
        if (failed_[static_cast<std::size_t>(j)] != 0) continue;
        graphIds_.push_back(j);
        if (loss > 0.0 && u(lossRng_[i]) < loss) {
          ++broadcastsLost_;
          continue;
        }
        heardIds_.push_back(j);
        heardDist2_.push_back(dist2[k]);
      }
    }
    graphOffsets_[i + 1] = graphIds_.size();
    heardOffsets_[i + 1] = heardIds_.size();
  }
}

long long Simulator::neighborEntries() const { return static_cast<long long>(neighbors_.ids().size()); }

Simulator::~Simulator() = default;

std::unique_ptr<mapping::Environment> makeEnvironment(Scenario& s) {
  if (s.world.map.empty()) return std::make_unique<mapping::OpenSpace>(s.box());
  auto w = mapping::OccupancyWorld::load(
      s.world.map, s.world.unknownIsOccupied ? mapping::UnknownPolicy::Occupied : mapping::UnknownPolicy::Free,
      s.world.bounds);
  s.setBox(w->bounds());
  fitScenarioToWorld(s, *w);
  s.worldFitted = true;
  s.validate();
  return w;
}

std::unique_ptr<ObstacleSensor> makeSensor(const Scenario& s, const mapping::Environment& env, bool worldHasObstacles) {
  if (!s.sensor.enabled || !worldHasObstacles) return nullptr;
  const double range = s.sensor.range > 0.0 ? s.sensor.range : vmcsOptionsFor(s).potentials.collisionRange;
  return std::make_unique<RaySensor>(env, s.sensor, range, s.uvs.count, s.seed);
}

void Simulator::setUvPosition(UvId id, const Vec3& p) {
  const Vec3 lo = box_.min + Vec3::Constant(scenario_.uvs.bodyRadius);
  const Vec3 hi = box_.max - Vec3::Constant(scenario_.uvs.bodyRadius);
  uvs_.at(static_cast<std::size_t>(id)).position = p.cwiseMax(lo).cwiseMin(hi);
}

void Simulator::placeUvs() {
  Rng rng = makeStream(scenario_.seed, streams::kPlacement);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = scenario_.uvs.startRadius;
  const double body = scenario_.uvs.bodyRadius + scenario_.world.placementClearance;
  const double spacing2 = scenario_.uvs.startSpacing * scenario_.uvs.startSpacing;
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kMaxPlacementTries && !placed; ++attempt) {
      // One draw per statement: the order of a function's arguments is unspecified (GCC evaluates
      // them right to left, clang left to right), so Vec3(u(rng), u(rng), u(rng)) gave each
      // compiler other positions. z, y, x is the order GCC used, kept so results stay the same.
      const double oz = u(rng);
      const double oy = u(rng);
      const double ox = u(rng);
      const Vec3 offset(ox, oy, oz);
      if (offset.squaredNorm() > 1.0) continue;  // uniform in the ball by rejection
      const Vec3 p = gateway_ + r * offset;
      if (!env_.isFree(p, body)) continue;
      bool clear = true;
      for (std::size_t j = 0; j < i && clear; ++j) clear = (uvs_[j].position - p).squaredNorm() >= spacing2;
      if (!clear) continue;
      uvs_[i].position = p;
      placed = true;
    }
    if (!placed) {
      throw std::invalid_argument(
          "uvs.start_radius_m: expected room for " + std::to_string(uvs_.size()) +
          " UVs spaced uvs.start_spacing_m apart, world.placement_clearance_m from obstacles, within " +
          mapping::formatNumber(r) + " m of the gateway; could not place UV " + std::to_string(i));
    }
  }
}

TargetState Simulator::drawTarget(double t) {
  const double m = scenario_.mission.targetMargin;
  const Vec3 lo = box_.min + Vec3::Constant(m);
  const Vec3 hi = box_.max - Vec3::Constant(m);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uz(lo.z(), hi.z());
  std::uniform_real_distribution<double> load(scenario_.mission.loadMin, scenario_.mission.loadMax);
  TargetState tg;
  tg.id = static_cast<TargetId>(targets_.size());
  tg.spawnTime = t;
  for (int attempt = 0; attempt < kMaxPlacementTries; ++attempt) {
    // One draw per statement, z first (see placeUvs).
    const double pz = uz(targetRng_);
    const double py = uy(targetRng_);
    const double px = ux(targetRng_);
    const Vec3 p(px, py, pz);
    if (env_.isFree(p, scenario_.uvs.bodyRadius + scenario_.world.placementClearance)) {
      tg.position = p;
      tg.initialLoad = tg.remaining = load(targetRng_);
      return tg;
    }
  }
  throw std::runtime_error("could not place target " + std::to_string(tg.id) + " in free space");
}

void Simulator::spawnDueTargets(double t) {
  const double eps = 1e-9;
  if (scenario_.mission.schedule == TargetSchedule::Batch) {
    if (static_cast<int>(targets_.size()) < plannedTargets_ && t + eps >= nextSpawnTime_) {
      for (int k = 0; k < plannedTargets_; ++k) targets_.push_back(drawTarget(t));
      targetsDirty_ = true;
    }
    return;
  }
  while (t + eps >= nextSpawnTime_ && nextSpawnTime_ < scenario_.time.timeout) {
    targets_.push_back(drawTarget(t));
    targetsDirty_ = true;
    nextSpawnTime_ = scenario_.mission.spawnTime + scenario_.mission.interval * static_cast<double>(targets_.size());
  }
}

LoadLedger Simulator::ledger() const {
  LoadLedger l;
  for (const TargetState& t : targets_) {
    l.spawned += t.initialLoad;
    l.remaining += t.remaining;
  }
  for (const UvState& u : uvs_) {
    l.carried += u.load;
    l.delivered += u.delivered;
  }
  l.lost = lostLoad_;
  return l;
}

void Simulator::refreshActiveTargets() {
  if (targetsDirty_) {
    activeTargets_.clear();
    activeTargetIndex_.clear();
    std::vector<Vec3> pts;
    for (std::size_t k = 0; k < targets_.size(); ++k) {
      const TargetState& tg = targets_[k];
      if (tg.remaining > 0.0) {
        activeTargets_.push_back({tg.id, tg.position, tg.remaining});
        activeTargetIndex_.push_back(k);
        pts.push_back(tg.position);
      }
    }
    targetIndex_.build(pts);
    targetsDirty_ = false;
  } else {
    for (std::size_t a = 0; a < activeTargets_.size(); ++a)
      activeTargets_[a].remaining = targets_[activeTargetIndex_[a]].remaining;
  }
}

void Simulator::observe(double t) {
  const std::size_t n = uvs_.size();
  const double range = scenario_.network.commRange;
  positions_.resize(n);
  loads_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions_[i] = uvs_[i].position;
    loads_[i] = uvs_[i].load;
  }
  if (faultsOn_) {
    // Position error: what each UV believes of itself (and broadcasts, and reports).
    const double sd = scenario_.faults.positionErrorStd;
    std::normal_distribution<double> e(0.0, sd > 0.0 ? sd : 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      believed_[i] = positions_[i];
      if (sd > 0.0 && failed_[i] == 0) {
        const double ex = e(positionRng_[i]);  // one draw per statement: a fixed order
        const double ey = e(positionRng_[i]);
        const double ez = e(positionRng_[i]);
        believed_[i] += Vec3(ex, ey, ez);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) broadcast_[i] = controller_.broadcastState(static_cast<UvId>(i));
  refreshActiveTargets();

  // One neighbour list serves the broadcasts, the nearest-UV metric and the real graph.
  neighbors_.update(positions_);
  std::span<const std::size_t> offs = neighbors_.offsets();
  std::span<const int> ids = neighbors_.ids();
  std::span<const double> dist2 = neighbors_.squaredDistances();
  const auto nearest = neighbors_.nearestDistances();
  if (links_->filters()) {
    // Pairs in range whose link the map obstructs are dropped from everything below: the
    // real graph, the broadcasts heard, the station's view.
    links_->beginStep(t);
    linkOffsets_.assign(n + 1, 0);
    linkIds_.clear();
    linkDist2_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = offs[i]; k < offs[i + 1]; ++k) {
        const int j = ids[k];
        if (!links_->linked(static_cast<int>(i), j, positions_[i], positions_[static_cast<std::size_t>(j)])) continue;
        linkIds_.push_back(j);
        linkDist2_.push_back(dist2[k]);
      }
      linkOffsets_[i + 1] = linkIds_.size();
    }
    offs = linkOffsets_;
    ids = linkIds_;
    dist2 = linkDist2_;
  }
  neighborFlat_.resize(n);  // what each UV broadcasts this step; observations index into it
  for (std::size_t j = 0; j < n; ++j) {
    neighborFlat_[j] = {static_cast<UvId>(j), faultsOn_ ? believed_[j] : positions_[j], broadcast_[j].hopCount,
                        broadcast_[j].nextHops};
  }
  if (faultsOn_) filterForFaults(offs, ids, dist2);
  bool isolated = false;
  for (std::size_t i = 0; i < n; ++i) {
    nearest_[i] = nearest[i];
    isolated = isolated || (nearest_[i] == kInf && n > 1);
  }
  if (isolated) {
    index_.build(positions_);
    for (std::size_t i = 0; i < n; ++i) {
      if (nearest_[i] == kInf) nearest_[i] = index_.nearest(positions_[i], static_cast<int>(i)).second;
    }
  }
  gatewayNeighbors_.clear();
  const double range2 = range * range;
  for (std::size_t i = 0; i < n; ++i) {
    if ((positions_[i] - gateway_).squaredNorm() >= range2) continue;
    if (links_->filters())
      gatewayLinked_[i] = links_->linked(static_cast<int>(i), links_->gatewayNode(), positions_[i], gateway_) ? 1 : 0;
    if (gatewayLinked_[i] != 0 && !(faultsOn_ && failed_[i] != 0)) gatewayNeighbors_.push_back(static_cast<int>(i));
  }
  if (faultsOn_)
    computeTrueHops(gatewayNeighbors_, graphOffsets_, graphIds_, trueHops_);
  else
    computeTrueHops(gatewayNeighbors_, offs, ids, trueHops_);

  const double targetRange = scenario_.mission.targetBroadcastRange;
  const bool everywhere = !std::isfinite(targetRange);
  if (!everywhere) {
    targetFlat_.clear();
    targetOffset_.assign(n + 1, 0);
    const bool scan = activeTargets_.size() <= kBruteForceTargets;  // a scan beats a tree query for few targets
    const double tr2 = targetRange * targetRange;
    for (std::size_t i = 0; i < n; ++i) {
      if (scan) {
        for (const TargetBroadcast& tb : activeTargets_) {
          if ((tb.position - positions_[i]).squaredNorm() < tr2) targetFlat_.push_back(tb);
        }
      } else {
        targetIndex_.radiusSearch(positions_[i], targetRange, nbScratch_, false);
        for (const auto& [a, d] : nbScratch_) targetFlat_.push_back(activeTargets_[static_cast<std::size_t>(a)]);
      }
      targetOffset_[i + 1] = targetFlat_.size();
    }
  }

  for (std::size_t i = 0; i < n; ++i) {
    obstacles_[i].clear();
    const bool down = faultsOn_ && failed_[i] != 0;
    if (sensor_ != nullptr && !down) sensor_->sense(static_cast<UvId>(i), positions_[i], t, obstacles_[i]);
    Observation& o = observations_[i];
    o.time = t;
    o.self = static_cast<UvId>(i);
    o.position = positions_[i];
    if (faultsOn_) {
      // Hits are measured from the body, so they sit where the UV believes they are.
      const Vec3 shift = believed_[i] - positions_[i];
      for (WeightedPoint& w : obstacles_[i]) w.position += shift;
      o.position = believed_[i];
    }
    o.load = uvs_[i].load;
    o.capacity = scenario_.uvs.capacity;
    o.gateway = gateway_;
    o.gatewayLinked = gatewayLinked_[i] != 0;
    o.station = station_;
    if (faultsOn_) {
      const std::span<const int> heard(heardIds_.data() + heardOffsets_[i], heardOffsets_[i + 1] - heardOffsets_[i]);
      // With position error the broadcast positions are beliefs: distances come from them.
      const std::span<const double> d2 =
          scenario_.faults.positionErrorStd > 0.0
              ? std::span<const double>()
              : std::span<const double>(heardDist2_.data() + heardOffsets_[i], heard.size());
      o.neighbors = NeighborView(neighborFlat_, heard, static_cast<UvId>(i), o.position, range, d2, true);
    } else {
      o.neighbors = NeighborView(neighborFlat_, ids.subspan(offs[i], offs[i + 1] - offs[i]), static_cast<UvId>(i),
                                 positions_[i], range, dist2.subspan(offs[i], offs[i + 1] - offs[i]));
    }
    o.targets = everywhere ? std::span<const TargetBroadcast>(activeTargets_)
                           : std::span<const TargetBroadcast>(targetFlat_.data() + targetOffset_[i],
                                                              targetOffset_[i + 1] - targetOffset_[i]);
    o.obstacles = obstacles_[i];
    if (sensing_) o.ownMap = &sensing_->uv(static_cast<UvId>(i));
  }
  if (sensing_) {
    // What each UV saw goes into its own map, and to the station over the real network.
    for (std::size_t i = 0; i < n; ++i) {
      if (faultsOn_ && failed_[i] != 0) continue;
      if (const SensorScan* scan = sensor_->lastScan(static_cast<UvId>(i)))
        sensing_->record(static_cast<UvId>(i), *scan, t, scenario_.world.sensingRate);
    }
    sensing_->deliver(trueHops_, t);
  }
}

void Simulator::transferLoads(double tAfter) {
  // Unload at the station, then load from targets (UVs in id order; nearest target first).
  const double stationR2 = scenario_.mission.stationDistance * scenario_.mission.stationDistance;
  const double cap = scenario_.uvs.capacity;
  const double perStep = scenario_.mission.transferRate * scenario_.time.dt;
  // The pickup test is d <= pickupDistance; the index query is strict, so widen it by a hair.
  const double pickQuery = scenario_.mission.pickupDistance * (1.0 + 1e-12);
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    UvState& u = uvs_[i];
    if (faultsOn_ && failed_[i] != 0) continue;  // a failed UV neither unloads nor loads
    if (u.load > 0.0 && (u.position - station_).squaredNorm() <= stationR2) {
      u.delivered += u.load;
      u.load = 0.0;
    }
    double budget = std::min(perStep, cap - u.load);
    if (budget <= 0.0 || activeTargets_.empty()) continue;
    if (activeTargets_.size() <= kBruteForceTargets) {  // a scan beats a tree query for few targets
      nbScratch_.clear();
      for (std::size_t a = 0; a < activeTargets_.size(); ++a) {
        const double d2 = (activeTargets_[a].position - u.position).squaredNorm();
        if (d2 <= pickQuery * pickQuery) nbScratch_.emplace_back(static_cast<int>(a), std::sqrt(d2));
      }
      std::sort(nbScratch_.begin(), nbScratch_.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
    } else {
      targetIndex_.radiusSearch(u.position, pickQuery, nbScratch_);  // sorted nearest first
    }
    for (const auto& [a, d] : nbScratch_) {
      if (budget <= 0.0) break;
      TargetState& tg = targets_[activeTargetIndex_[static_cast<std::size_t>(a)]];
      if (tg.remaining <= 0.0 || d > scenario_.mission.pickupDistance) continue;
      double amount = std::min(budget, tg.remaining);
      tg.remaining -= amount;
      if (tg.remaining <= 1e-12 * tg.initialLoad) {
        amount += tg.remaining;  // absorb rounding dust so targets reach exactly 0
        tg.remaining = 0.0;
        tg.emptiedTime = tAfter;
        targetsDirty_ = true;
      }
      u.load += amount;
      u.collected += amount;
      budget -= amount;
    }
  }
}

void Simulator::step() {
  beginStep();
  finishStep();
}

void Simulator::beginStep() {
  if (done_ || begun_) return;
  const double t = time();
  const std::size_t n = uvs_.size();

  spawnDueTargets(t);
  if (faultsOn_) failDue(t);
  observe(t);

  // Contact state at time t: bodies overlap (the metrics count the events).
  for (std::size_t i = 0; i < n; ++i) inContact_[i] = nearest_[i] < 2.0 * scenario_.uvs.bodyRadius;
  begun_ = true;
}

void Simulator::finishStep() {
  if (done_) return;
  if (!begun_) beginStep();
  begun_ = false;
  const double t = time();
  const double dt = scenario_.time.dt;
  const std::size_t n = uvs_.size();

  WorldView world;
  world.time = t;
  world.uvPositions = positions_;
  world.uvLoads = loads_;
  world.uvTrueHops = trueHops_;
  if (faultsOn_) {
    world.uvPositions = believed_;  // the station knows what the UVs report
    world.uvFailed = failed_;
  }
  world.targets = activeTargets_;
  world.gateway = gateway_;
  world.station = station_;
  world.capacity = scenario_.uvs.capacity;
  world.commRange = scenario_.network.commRange;
  if (sensing_) world.stationMap = &sensing_->station();
  StepContext ctx;
  ctx.time = t;
  ctx.dt = dt;
  ctx.observations = observations_;
  ctx.world = &world;
  controller_.decide(ctx, ops_);

  networkMetrics_->onDecided(*this, t);  // before the series: it reads this step's next-hop changes
  series_->onDecided(*this, t);
  loadMetrics_->onDecided(*this, t);
  stallMetrics_->onDecided(*this, t);
  for (StepObserver* o : observers_) o->onDecided(*this, t);

  // Move: the simulator enforces V_max and the world box whatever the controller asks.
  const double vmax = scenario_.uvs.maxSpeed;
  const Vec3 lo = box_.min + Vec3::Constant(scenario_.uvs.bodyRadius);
  const Vec3 hi = box_.max - Vec3::Constant(scenario_.uvs.bodyRadius);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 v = ops_[i].velocity;
    if (faultsOn_ && failed_[i] != 0) v = Vec3::Zero();  // failed: stays where it stopped
    if (!v.allFinite()) {
      throw std::runtime_error("controller '" + controller_.name() + "' commanded a non-finite velocity to UV " +
                               std::to_string(i) + " at t = " + mapping::formatNumber(t) + " s");
    }
    const double speed = v.norm();
    if (speed > vmax) v *= vmax / speed;
    const Vec3 before = uvs_[i].position;
    const Vec3 after = (before + dt * v).cwiseMax(lo).cwiseMin(hi);
    uvs_[i].velocity = (after - before) / dt;
    uvs_[i].distanceFlown += (after - before).norm();
    uvs_[i].position = after;
  }

  const double tAfter = static_cast<double>(stepIndex_ + 1) * dt;
  // Real collisions of the bodies (FCL against the octree in a map; the box in open space).
  for (std::size_t i = 0; i < n; ++i) colliding_[i] = bodyChecker_->collides(uvs_[i].position);
  transferLoads(tAfter);
  collisionMetrics_->onStepped(*this, tAfter);
  loadMetrics_->onStepped(*this, tAfter);
  for (StepObserver* o : observers_) o->onStepped(*this, tAfter);
  ++stepIndex_;
  finishIfDone(tAfter);
}

void Simulator::finishIfDone(double tAfter) {
  const bool allSpawned = plannedTargets_ >= 0 && static_cast<int>(targets_.size()) >= plannedTargets_;
  if (allSpawned) {
    bool empty = true;
    for (const TargetState& tg : targets_) empty = empty && tg.remaining <= 0.0;
    if (empty && !targetsEmptyTime_) targetsEmptyTime_ = tAfter;
    if (empty && !allDeliveredTime_) {
      bool unloaded = true;
      for (const UvState& u : uvs_) unloaded = unloaded && u.load <= 0.0;
      if (unloaded) allDeliveredTime_ = tAfter;
    }
  }
  const bool complete = scenario_.mission.completion == CompletionRule::Delivered ? allDeliveredTime_.has_value()
                                                                                  : targetsEmptyTime_.has_value();
  if (complete) {
    done_ = true;
    endReason_ = "completed";
  } else if (tAfter >= scenario_.time.timeout - 1e-9) {
    done_ = true;
    endReason_ = plannedTargets_ < 0 ? "duration" : "timeout";
  }
}

namespace {
/// CPU time (s) of the calling thread.
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

void Simulator::run(const std::function<void(const Simulator&)>& progress, double progressWallSeconds) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const double cpuStart = threadCpuSeconds();
  auto lastReport = start;
  const double wallBudget = scenario_.time.maxWall;
  while (!done_) {
    step();
    if ((progress || wallBudget > 0.0) && (stepIndex_ & 63) == 0) {
      const auto now = Clock::now();
      if (wallBudget > 0.0 && !done_ && std::chrono::duration<double>(now - start).count() >= wallBudget) {
        done_ = true;  // the run's wall-clock budget (time.max_wall_s): it ends here, not completed
        endReason_ = "wall_budget";
      }
      if (progress && std::chrono::duration<double>(now - lastReport).count() >= progressWallSeconds) {
        lastReport = now;
        wallTime_ = std::chrono::duration<double>(now - start).count();
        progress(*this);
      }
    }
  }
  wallTime_ = std::chrono::duration<double>(Clock::now() - start).count();
  cpuTime_ = threadCpuSeconds() - cpuStart;
}

RunSummary Simulator::summary() const {
  RunSummary s;
  s.scheme = controller_.name();
  s.seed = scenario_.seed;
  s.numUvs = static_cast<int>(uvs_.size());
  s.numTargets = static_cast<int>(targets_.size());
  s.completionRule = toString(scenario_.mission.completion);
  s.targetsEmptyTime = targetsEmptyTime_;
  s.allDeliveredTime = allDeliveredTime_;
  s.completed = done_ && endReason_ == "completed";
  if (s.completed) {
    s.completionTime =
        scenario_.mission.completion == CompletionRule::Delivered ? allDeliveredTime_ : targetsEmptyTime_;
  }
  s.endReason = done_ ? endReason_ : "running";
  const LoadLedger l = ledger();
  s.totalLoad = l.spawned;
  s.deliveredLoad = l.delivered;
  s.carriedLoad = l.carried;
  s.remainingLoad = l.remaining;
  s.lostLoad = l.lost;
  s.failedUvs = failedCount_;
  s.broadcastsLost = broadcastsLost_;
  s.commandsLost = controller_.commandsLost();
  s.schemeCounters = controller_.counters();
  s.simTime = time();
  s.wallTime = wallTime_;
  s.cpuTime = cpuTime_;
  s.steps = stepIndex_;
  double flown = 0.0;
  for (const UvState& u : uvs_) {
    s.perUvCollected.push_back(u.collected);
    s.perUvDelivered.push_back(u.delivered);
    flown += u.distanceFlown;
  }
  if (throughputBound_) {
    s.arrivalRate = arrivalRate(scenario_);
    s.throughputBound = throughputBound_->swarm;
  }
  if (sensor_ != nullptr) s.raysCast = sensor_->raysCast();
  s.linkChecks = links_->checks();
  if (sensing_) {
    s.stationMappedVolume = sensing_->stationVolume();
    s.sensingScans = sensing_->inserted();
    s.sensingScansPending = sensing_->pending();
  }
  s.meanDistanceFlown = uvs_.empty() ? 0.0 : flown / static_cast<double>(uvs_.size());
  s.jainFairness = jainIndex(s.perUvCollected);
  networkMetrics_->contribute(s);
  collisionMetrics_->contribute(s);
  loadMetrics_->contribute(s);
  stallMetrics_->contribute(s);
  for (const StepObserver* o : observers_) o->contribute(s);
  return s;
}

}  // namespace vmcs::swarm
