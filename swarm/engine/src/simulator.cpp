#include "vmcs/swarm/simulator.hpp"

#include "vmcs/swarm/start_room.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <sstream>
#include <stdexcept>

namespace vmcs::swarm {

namespace {
constexpr int kMaxPlacementTries = 10000;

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
    : scenario_(std::move(scenario)), env_(env), controller_(controller), sensor_(sensor) {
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
  targets_ = std::make_unique<TargetField>(scenario_, env_);  // draws nothing yet (its own stream)
  placeUvs();
  if (targets_->continuous()) throughputBound_ = swarm::throughputBound(scenario_, env_);

  MissionInfo info;
  info.numUvs = scenario_.uvs.count;
  info.seed = scenario_.seed;
  info.dt = scenario_.time.dt;
  controller_.reset(info);

  ops_.resize(n);
  observations_.resize(n);
  obstacles_.resize(n);
  broadcast_.resize(n);
  colliding_.assign(n, false);
  inContact_.assign(n, false);
  metrics_ = std::make_unique<StandardMetrics>(std::llround(scenario_.time.sampleInterval / scenario_.time.dt),
                                               std::llround(scenario_.time.uvSampleInterval / scenario_.time.dt),
                                               controller_.levelChannels(), n, scenario_.time.dt, scenario_.stall);

  radio_ = std::make_unique<RadioGraph>(scenario_.network.commRange, scenario_.network.linkOptions(), env_,
                                        scenario_.uvs.count);
  if (scenario_.world.sensingMap) {
    if (sensor_ == nullptr)
      throw std::invalid_argument(
          "world.sensing_map: expected a world with a map (world.map) and sensor.enabled "
          "true, got open space or sensing off");
    const double res = scenario_.world.sensingResolution > 0.0 ? scenario_.world.sensingResolution
                       : env_.resolution() > 0.0               ? env_.resolution()
                                                               : 0.5;
    const double range = sensor_->range();
    if (std::sqrt(3.0) * range / res > 99000.0)  // OctoMap walks a ray into a 100000-key buffer
      throw std::invalid_argument(
          "world.sensing_resolution_m: expected at least " + mapping::formatNumber(std::sqrt(3.0) * range / 99000.0) +
          " m for a sensor range of " + mapping::formatNumber(range) + " m, got " + mapping::formatNumber(res));
    sensing_ = std::make_unique<SensingMaps>(scenario_.uvs.count, res, scenario_.world.sensingPrior);
    sensor_->keepScans(true);
  }
  faults_ = std::make_unique<FaultInjector>(scenario_.faults, scenario_.seed, scenario_.uvs.count, scenario_.time.dt,
                                            crashes());
}

Simulator::~Simulator() = default;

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
  const ReachableSpace& reach = targets_->reachable();  // starts the swarm can fly from
  auto spaced = [&](std::size_t i, const Vec3& p) {
    for (std::size_t j = 0; j < i; ++j)
      if ((uvs_[j].position - p).squaredNorm() < spacing2) return false;
    return true;
  };
  // Where random draws in the ball fail (a map whose free space with room is a small share of
  // it: a corridor, a room under a low ceiling), the remaining UVs are placed on the points of a
  // lattice over the ball that have room, in an order drawn from the same stream. Runs whose
  // draws succeed never get here, so they place as they always did.
  std::vector<Vec3> lattice;
  std::vector<std::size_t> order;  // the lattice's points in the order drawn
  std::size_t next = 0;
  bool fallback = false;
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kMaxPlacementTries && !placed && !fallback; ++attempt) {
      // One draw per statement: the order of a function's arguments is unspecified (GCC evaluates
      // them right to left, clang left to right), so Vec3(u(rng), u(rng), u(rng)) gave each
      // compiler other positions. z, y, x is the order GCC used, kept so results stay the same.
      const double oz = u(rng);
      const double oy = u(rng);
      const double ox = u(rng);
      const Vec3 offset(ox, oy, oz);
      if (offset.squaredNorm() > 1.0) continue;  // uniform in the ball by rejection
      const Vec3 p = gateway_ + r * offset;
      if (!env_.isFree(p, body) || !spaced(i, p) || !reach.contains(p)) continue;
      uvs_[i].position = p;
      placed = true;
    }
    if (!placed && !fallback) {
      fallback = true;
      lattice = startLattice(env_, box_, gateway_, r, body, reach);
      order.resize(lattice.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
      for (std::size_t k = order.size(); k > 1; --k) {  // Fisher-Yates with the placement stream
        std::uniform_int_distribution<std::size_t> pick(0, k - 1);
        std::swap(order[k - 1], order[pick(rng)]);
      }
    }
    for (; !placed && next < order.size(); ++next) {
      if (!spaced(i, lattice[order[next]])) continue;
      uvs_[i].position = lattice[order[next]];
      placed = true;
    }
    if (placed) continue;
    // Last resort: the lattice filled in its own order (first fit) packs more starts than a
    // random order; it is what the fit's UV count is capped by (start_room.hpp), so a count the
    // fit chose always places. Every UV is placed again from it.
    const std::vector<Vec3> packed = firstFit(lattice, scenario_.uvs.startSpacing, uvs_.size());
    if (packed.size() == uvs_.size()) {
      for (std::size_t k = 0; k < packed.size(); ++k) uvs_[k].position = packed[k];
      break;
    }
    throw std::invalid_argument(
        "uvs.start_radius_m: expected room for " + std::to_string(uvs_.size()) +
        " UVs spaced uvs.start_spacing_m apart, world.placement_clearance_m from obstacles, reachable from and "
        "within " +
        mapping::formatNumber(r) + " m of the gateway; packed on a lattice it holds " + std::to_string(packed.size()) +
        " (" + std::to_string(lattice.size()) +
        " points with room in the ball; fewer UVs, a smaller "
        "uvs.start_spacing_m or world.placement_clearance_m, or a larger uvs.start_radius_m would help)");
  }
}

LoadLedger Simulator::ledger() const {
  LoadLedger l;
  for (const TargetState& t : targets_->all()) {
    l.spawned += t.initialLoad;
    l.remaining += t.remaining;
  }
  for (const UvState& u : uvs_) {
    l.carried += u.load;
    l.delivered += u.delivered;
  }
  l.lost = faults_->lostLoad();
  return l;
}

void Simulator::observe(double t) {
  const std::size_t n = uvs_.size();
  const double range = scenario_.network.commRange;
  const bool faultsOn = faults_->on();
  positions_.resize(n);
  loads_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions_[i] = uvs_[i].position;
    loads_[i] = uvs_[i].load;
  }
  // Position error: what each UV believes of itself (and broadcasts, and reports).
  if (faultsOn) faults_->believe(positions_);
  const std::vector<Vec3>& believed = faults_->believed();
  for (std::size_t i = 0; i < n; ++i) broadcast_[i] = controller_.broadcastState(static_cast<UvId>(i));
  targets_->refreshActive();

  // One neighbour list serves the broadcasts, the nearest-UV metric and the real graph.
  radio_->connect(t, positions_);
  const std::span<const std::size_t> offs = radio_->offsets();
  const std::span<const int> ids = radio_->ids();
  const std::span<const double> dist2 = radio_->squaredDistances();
  neighborFlat_.resize(n);  // what each UV broadcasts this step; observations index into it
  for (std::size_t j = 0; j < n; ++j) {
    neighborFlat_[j] = {static_cast<UvId>(j), faultsOn ? believed[j] : positions_[j], broadcast_[j].hopCount,
                        broadcast_[j].nextHops};
  }
  if (faultsOn) faults_->filter(offs, ids, dist2);
  radio_->route(positions_, gateway_, *faults_);
  targets_->gatherHeard(positions_);

  for (std::size_t i = 0; i < n; ++i) {
    obstacles_[i].clear();
    const bool down = faults_->failed(i);
    if (sensor_ != nullptr && !down) sensor_->sense(static_cast<UvId>(i), positions_[i], t, obstacles_[i]);
    Observation& o = observations_[i];
    o.time = t;
    o.self = static_cast<UvId>(i);
    o.position = positions_[i];
    if (faultsOn) {
      // Hits are measured from the body, so they sit where the UV believes they are.
      const Vec3 shift = believed[i] - positions_[i];
      for (WeightedPoint& w : obstacles_[i]) w.position += shift;
      o.position = believed[i];
    }
    o.load = uvs_[i].load;
    o.capacity = scenario_.uvs.capacity;
    o.gateway = gateway_;
    o.gatewayLinked = radio_->gatewayLinked(i);
    o.station = station_;
    if (faultsOn) {
      // With position error the broadcast positions are beliefs: distances come from them.
      const std::span<const double> d2 = faults_->positionError() ? std::span<const double>() : faults_->heardDist2(i);
      o.neighbors = NeighborView(neighborFlat_, faults_->heard(i), static_cast<UvId>(i), o.position, range, d2, true);
    } else {
      o.neighbors = NeighborView(neighborFlat_, ids.subspan(offs[i], offs[i + 1] - offs[i]), static_cast<UvId>(i),
                                 positions_[i], range, dist2.subspan(offs[i], offs[i + 1] - offs[i]));
    }
    o.targets = targets_->heardBy(i);
    o.obstacles = obstacles_[i];
    if (sensing_) o.ownMap = &sensing_->uv(static_cast<UvId>(i));
  }
  if (sensing_) {
    // What each UV saw goes into its own map, and to the station over the real network.
    for (std::size_t i = 0; i < n; ++i) {
      if (faults_->failed(i)) continue;
      if (const SensorScan* scan = sensor_->lastScan(static_cast<UvId>(i)))
        sensing_->record(static_cast<UvId>(i), *scan, t, scenario_.world.sensingRate);
    }
    sensing_->deliver(radio_->trueHops(), t);
  }
}

void Simulator::transferLoads(double tAfter) {
  // Unload at the station, then load from targets (UVs in id order; nearest target first).
  const double stationR2 = scenario_.mission.stationDistance * scenario_.mission.stationDistance;
  const double cap = scenario_.uvs.capacity;
  const double perStep = scenario_.mission.transferRate * scenario_.time.dt;
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    UvState& u = uvs_[i];
    if (faults_->failed(i)) continue;  // a failed UV neither unloads nor loads
    if (u.load > 0.0 && (u.position - station_).squaredNorm() <= stationR2) {
      u.delivered += u.load;
      u.load = 0.0;
    }
    targets_->collect(u, std::min(perStep, cap - u.load), tAfter);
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

  targets_->spawnDue(t);
  if (faults_->on()) faults_->failDue(t, uvs_);
  observe(t);

  // Contact state at time t: bodies overlap (the metrics count the events).
  const std::vector<double>& nearest = radio_->nearest();
  for (std::size_t i = 0; i < n; ++i) inContact_[i] = nearest[i] < 2.0 * scenario_.uvs.bodyRadius;
  // world.on_collision: crash: UVs whose bodies touch fail here; they make this step's
  // decisions, but their move is none (as for a UV failed by a fault).
  if (crashes())
    for (std::size_t i = 0; i < n; ++i)
      if (inContact_[i]) faults_->crash(i, uvs_);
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
  world.uvTrueHops = radio_->trueHops();
  if (faults_->on()) {
    world.uvPositions = faults_->believed();  // the station knows what the UVs report
    world.uvFailed = faults_->failedFlags();
  }
  world.targets = targets_->active();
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

  for (StepObserver* o : metrics_->observers()) o->onDecided(*this, t);
  for (StepObserver* o : observers_) o->onDecided(*this, t);

  // Move: the simulator enforces V_max and the world box whatever the controller asks.
  const double vmax = scenario_.uvs.maxSpeed;
  const Vec3 lo = box_.min + Vec3::Constant(scenario_.uvs.bodyRadius);
  const Vec3 hi = box_.max - Vec3::Constant(scenario_.uvs.bodyRadius);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 v = ops_[i].velocity;
    if (faults_->failed(i)) v = Vec3::Zero();  // failed: stays where it stopped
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
    // Real collisions of the body anywhere on its straight move (FCL against the octree in a
    // map, by conservative advancement; the box in open space). A crashed UV has stopped: its
    // collision was counted when it hit.
    colliding_[i] = !(crashes() && faults_->failed(i)) && bodyChecker_->collidesAlong(before, after);
  }
  // world.on_collision: crash: a UV that hit an obstacle fails where it hit, its load lost.
  if (crashes())
    for (std::size_t i = 0; i < n; ++i)
      if (colliding_[i]) faults_->crash(i, uvs_);

  const double tAfter = static_cast<double>(stepIndex_ + 1) * dt;
  transferLoads(tAfter);
  for (StepObserver* o : metrics_->observers()) o->onStepped(*this, tAfter);
  for (StepObserver* o : observers_) o->onStepped(*this, tAfter);
  ++stepIndex_;
  finishIfDone(tAfter);
}

void Simulator::finishIfDone(double tAfter) {
  if (targets_->allSpawned()) {
    bool empty = true;
    for (const TargetState& tg : targets_->all()) empty = empty && tg.remaining <= 0.0;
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
    endReason_ = targets_->continuous() ? "duration" : "timeout";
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
  s.numTargets = static_cast<int>(targets_->all().size());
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
  s.failedUvs = faults_->failedCount();
  s.crashedUvs = faults_->crashedCount();
  s.broadcastsLost = faults_->broadcastsLost();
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
  s.linkChecks = radio_->linkChecks();
  if (sensing_) {
    s.stationMappedVolume = sensing_->stationVolume();
    s.sensingScans = sensing_->inserted();
    s.sensingScansPending = sensing_->pending();
  }
  s.meanDistanceFlown = uvs_.empty() ? 0.0 : flown / static_cast<double>(uvs_.size());
  s.jainFairness = jainIndex(s.perUvCollected);
  for (const StepObserver* o : metrics_->observers()) o->contribute(s);
  for (const StepObserver* o : observers_) o->contribute(s);
  return s;
}

}  // namespace vmcs::swarm
