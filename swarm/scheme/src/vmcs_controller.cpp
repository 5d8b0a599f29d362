#include "vmcs/swarm/vmcs_controller.hpp"

#include "vmcs/swarm/scenario.hpp"

#include "vmcs/swarm/limits.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace vmcs::swarm {

namespace {
/// The escape methods, in the canonical order of scheme names.
constexpr const char* kEscapes[] = {"commit", "geodesic", "yield"};

/// The nearest target of M_i (remaining load, closer than D_m: @p dm2 = D_m^2) from @p obs's
/// position, target @p skip left out; ties go to the first heard; nullptr when M_i is empty. Both
/// commit and yield pick by it.
const TargetBroadcast* nearestTarget(const Observation& obs, double dm2, int skip = -1) {
  const TargetBroadcast* nearest = nullptr;
  double best = dm2;
  for (const TargetBroadcast& t : obs.targets) {
    const double d2 = (t.position - obs.position).squaredNorm();
    if (t.remaining > 0.0 && d2 < best && static_cast<int>(t.id) != skip) {
      best = d2;
      nearest = &t;
    }
  }
  return nearest;
}
}  // namespace

std::string VmcsOptions::escapeName() const {
  std::string out;
  for (const char* m : kEscapes)
    if (escapes(m)) {
      if (!out.empty()) out += '-';
      out += m;
    }
  return out;
}

void VmcsOptions::describe(SettingList& l) {
  PotentialOptions& p = potentials;
  l.real("collision_range_m", p.collisionRange, "m", SettingRange::upTo(limits::kMaxLength), "D_c (eq. 3)")
      .real("collision_range_per_comm_range", collisionRangeFraction, "", SettingRange::closed(0.0, 1.0),
            "> 0: D_c = this x network.range_m instead of collision_range_m")
      .real("obstacle_horizon_s", obstacleHorizon, "s", SettingRange::closed(0.0, 1e6),
            "t_o: sensed obstacle points (not UVs) repel within D_o = min(max(r + t_o x V_max, "
            "obstacle_range_min_radii x r), D_c) (r: body radius) "
            "(eq. 3 with D_o); 0 = D_c, the paper's reading (beyond the paper)")
      .real("obstacle_range_min_radii", obstacleRangeMinRadii, "", SettingRange::closed(0.0, 1e6),
            "with obstacle_horizon_s > 0, D_o is at least this many body radii, whatever V_max: the push of a "
            "wall at the body must beat the home pull of eq. 6 (0 = no floor; beyond the paper)")
      .real("mission_range_m", p.missionRange, "m", SettingRange::upTo(limits::kMaxLength), "D_m (eq. 5)")
      .real("gain_collision", p.gainCollision, "", SettingRange::closed(0.0, limits::kMaxGain), "G_c (eq. 2)")
      .real("gain_mission", p.gainMission, "", SettingRange::closed(0.0, limits::kMaxGain), "G_m (eq. 2)")
      .real("gain_network", p.gainNetwork, "", SettingRange::closed(0.0, limits::kMaxGain), "G_n (eq. 2)")
      .real("load_threshold_fraction", p.thresholdFraction, "", SettingRange::closed(0.0, 1.0),
            "C_thresh / C_max (eq. 6)")
      .real("station_exponent_cap", p.stationExponentCap, "", SettingRange::closed(0.0, 700.0),
            "cap of C_i - C_thresh inside exp() in eq. 6")
      .real("collision_min_distance_m", p.collisionMinDistance, "m", SettingRange::upTo(limits::kMaxLength),
            "eq. 3 is evaluated at least at this distance (log diverges at 0)")
      .integer("max_next_hops", topology.maxNextHops, "", SettingRange::closed(1, kMaxNextHopsCapacity),
               "|H| limit (Sec. IV-C)")
      .real("gateway_reconnect_probability", topology.gatewayReconnectProbability, "", SettingRange::closed(0.0, 1.0),
            "chance per loop to run Alg. 1 lines 5-8")
      .integer("max_hop_count", topology.maxHopCount, "", SettingRange::closed(2, 1000000),
               "cap of c (no route believed)")
      .real("strain_ratio", topology.strainRatio, "", SettingRange::closed(0.0, 10.0), "kappa in Alg. 1 line 4")
      .boolean("return_when_idle", returnWhenIdle, "loaded UVs that know of no target head home")
      .boolean("full_ignores_targets", fullIgnoresTargets, "a full UV is not attracted by targets")
      .choiceList("mappings", extraMappings, {"tx_power"}, "non-movement mappings besides move")
      .choiceList("escape", escape, {std::begin(kEscapes), std::end(kEscapes)},
                  "beyond the paper, methods to combine (none = the paper): commit (a stalled UV attends to its "
                  "nearest target alone until it is empty or out of range); geodesic (eq. 5-6 along shortest paths "
                  "through the map); yield (a stalled UV that hears a UV nearer to its nearest target leaves that "
                  "target to it for one stall window)",
                  "none")
      .real("geodesic_cell_m", geodesicCell, "m", SettingRange::closed(0.0, 100.0),
            "escape geodesic: cell edge of the shortest-path grid; 0 = geodesic_cell_radii x uvs.body_radius_m")
      .real("geodesic_refresh_s", geodesicRefresh, "s", SettingRange::closed(0.0, 1e6),
            "escape geodesic with world.sensing_map: a UV remakes its grid and fields from its own sensed map at "
            "most this often, when the map has changed")
      .real("geodesic_cell_radii", geodesicCellRadii, "", SettingRange::closed(0.1, 1000.0),
            "escape geodesic with geodesic_cell_m 0: the cell edge in body radii");
  SettingList tp = l.section("tx_power");
  tp.real("min_dbm", txPower.minDbm, "dBm", SettingRange::closed(-1000.0, 1000.0), "P_min at |A| = 0")
      .real("max_dbm", txPower.maxDbm, "dBm", SettingRange::closed(-1000.0, 1000.0), "P_max at |A| >= saturation")
      .real("saturation", txPower.saturation, "", SettingRange::upTo(limits::kMaxPotential), "|A| giving max_dbm");
}

void VmcsOptions::validate(const Scenario& s) const {
  auto num = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  if (collisionRangeFraction == 0.0 && potentials.collisionRange > s.network.commRange)
    throw std::invalid_argument("vmcs.collision_range_m: expected at most network.range_m (" +
                                num(s.network.commRange) + ": UVs only hear UVs in radio range), got " +
                                num(potentials.collisionRange));
  {
    // Every sum the agent forms stays finite (limits.hpp).
    const VmcsOptions o = vmcsOptionsFor(s);
    const double obstacles = static_cast<double>(s.uvs.count - 1) + (s.sensor.enabled ? s.sensor.referenceRays : 0.0);
    const double bound =
        potentialBound(o.potentials, obstacles, static_cast<double>(s.targetsInRun()), o.topology.maxNextHops);
    if (!(bound <= limits::kMaxPotential))
      throw std::invalid_argument(
          "vmcs.gain_network: expected gains small enough that |A| (eq. 2) stays below " + num(limits::kMaxPotential) +
          " (G_n x vmcs.max_next_hops x e^700 + G_m x (targets x D_m + e^cap) + G_c x obstacle weight x log(D_c / "
          "d_min)), got a bound of " +
          num(bound) + " with G_c " + num(o.potentials.gainCollision) + ", G_m " + num(o.potentials.gainMission) +
          ", G_n " + num(o.potentials.gainNetwork));
  }
  if (geodesicCell != 0.0 && geodesicCell < 0.05)
    throw std::invalid_argument("vmcs.geodesic_cell_m: expected 0 (from the body radius) or at least 0.05 m, got " +
                                num(geodesicCell));
  if (const VmcsOptions o = vmcsOptionsFor(s); o.escapes("geodesic") && o.geodesicCell < 0.05)
    throw std::invalid_argument("vmcs.geodesic_cell_radii: expected a cell of at least 0.05 m (x uvs.body_radius_m " +
                                num(s.uvs.bodyRadius) + "), got " + num(o.geodesicCell) + " m");
  for (std::size_t k = 0; k < escape.size(); ++k)
    if (std::find(escape.begin(), escape.begin() + static_cast<std::ptrdiff_t>(k), escape[k]) !=
        escape.begin() + static_cast<std::ptrdiff_t>(k))
      throw std::invalid_argument("vmcs.escape[" + std::to_string(k) + "]: expected each method at most once, got " +
                                  escape[k] + " twice");
  if (txPower.maxDbm < txPower.minDbm)
    throw std::invalid_argument("vmcs.tx_power.max_dbm: expected a finite value >= vmcs.tx_power.min_dbm, got " +
                                num(txPower.maxDbm));
}

VmcsOptions vmcsOptionsFor(const Scenario& s) {
  VmcsOptions o = s.options<VmcsOptions>();
  o.potentials.commRange = s.network.commRange;
  if (o.collisionRangeFraction > 0.0) o.potentials.collisionRange = o.collisionRangeFraction * s.network.commRange;
  o.potentials.capacity = s.uvs.capacity;
  o.move.maxSpeed = s.uvs.maxSpeed;
  // D_o from the body surface: the body radius plus t_o at V_max, at least obstacle_range_min_radii
  // body radii (t_o = 0: D_c, obstacleRange()).
  if (o.obstacleHorizon > 0.0)
    o.potentials.obstacleRange =
        std::max(s.uvs.bodyRadius + o.obstacleHorizon * s.uvs.maxSpeed, o.obstacleRangeMinRadii * s.uvs.bodyRadius);
  o.stall = s.stall;
  o.bodyRadius = s.uvs.bodyRadius;
  if (o.geodesicCell == 0.0) o.geodesicCell = o.geodesicCellRadii * o.bodyRadius;
  o.geodesicOnSensedMap = s.world.sensingMap;
  return o;
}

std::unique_ptr<OperationMapping> makeMapping(const std::string& name, const VmcsOptions& o) {
  if (name == "move") return std::make_unique<MoveMapping>(o.move);
  if (name == "tx_power") return std::make_unique<TxPowerMapping>(o.txPower);
  throw std::invalid_argument("unknown operation mapping '" + name + "' (expected move or tx_power)");
}

VmcsAgent::VmcsAgent(UvId id, const VmcsOptions* options,
                     const std::vector<std::unique_ptr<OperationMapping>>* mappings, Rng rng)
    : id_(id), options_(options), mappings_(mappings), rng_(rng), stall_(options->stall) {
  hopLastKnown_.fill(Vec3::Zero());
  hopKnown_.fill(false);
}

void VmcsAgent::collectHopPositions(const Observation& obs) {
  const auto hops = topology_.nextHops.view();
  nHopPositions_ = 0;
  for (std::size_t k = 0; k < hops.size(); ++k) {
    if (hops[k] == kGatewayNode) {
      hopLastKnown_[k] = obs.gateway;
      hopKnown_[k] = true;
    } else if (const NeighborBroadcast* n = obs.neighbors.find(hops[k])) {
      hopLastKnown_[k] = n->position;
      hopKnown_[k] = true;
    }
    // A hop out of radio range pulls toward where it was last heard.
    if (hopKnown_[k]) hopPositions_[nHopPositions_++] = hopLastKnown_[k];
  }
}

void VmcsAgent::updateYield(const Observation& obs, bool stuck, bool full, double dm2) {
  // Escape by yielding: two UVs on either side of one target push each other out of its
  // pickup distance (eq. 3 between them beats eq. 5). Once stalled, the UV that is farther from
  // its nearest target, and hears a UV nearer to it, leaves the target to that UV for one stall
  // window, renewed while such a UV is still heard (equal distances: the lower id keeps it).
  auto nearerHeard = [&](const TargetBroadcast& t) {
    const double mine = (t.position - obs.position).squaredNorm();
    for (std::size_t k = 0; k < obs.neighbors.size(); ++k) {
      const NeighborBroadcast& n = obs.neighbors[k];
      const double d2 = (t.position - n.position).squaredNorm();
      if (d2 < mine || (d2 == mine && n.id < id_)) return true;
    }
    return false;
  };
  if (yielded_ >= 0 && obs.time >= yieldUntil_) {
    const TargetBroadcast* kept = nullptr;
    for (const TargetBroadcast& t : obs.targets)
      if (static_cast<int>(t.id) == yielded_ && t.remaining > 0.0) kept = &t;
    if (kept != nullptr && nearerHeard(*kept))
      yieldUntil_ = obs.time + options_->stall.window;
    else
      yielded_ = -1;
  }
  if (yielded_ >= 0 || !stuck || full) return;
  const TargetBroadcast* nearest = nearestTarget(obs, dm2);
  if (nearest != nullptr && nearerHeard(*nearest)) {
    yielded_ = static_cast<int>(nearest->id);
    yieldUntil_ = obs.time + options_->stall.window;
  }
}

void VmcsAgent::decide(const Observation& obs, Operation& op) {
  const VmcsOptions& o = *options_;
  const PotentialOptions& po = o.potentials;

  // F_c (eq. 3-4): sensed obstacle points plus UVs within D_c (positions are broadcast,
  // weight 1 each; collisionTerm is zero beyond D_c).
  last_.collision = collisionPotential(obs.position, obs.obstacles, po);
  const double dc2 = po.collisionRange * po.collisionRange;
  const NeighborView& nb = obs.neighbors;
  // Most heard UVs are beyond D_c (D_c < D_n): first pick those within it from the known
  // |P_i - P_k|^2 without branching, then sum eq. 3 over them in the neighbours' order.
  const std::size_t nn = nb.size();
  near_.resize(nn);
  std::size_t nNear = 0;
  for (std::size_t k = 0; k < nn; ++k) {
    near_[nNear] = static_cast<std::uint32_t>(k);
    nNear += static_cast<std::size_t>(nb.squaredDistance(k, obs.position) < dc2);
  }
  Vec3 fc = last_.collision;
  for (std::size_t q = 0; q < nNear; ++q) {
    const std::size_t k = near_[q];
    fc += collisionTermFromOffset(obs.position - nb[k].position, nb.squaredDistance(k, obs.position), po);
  }
  last_.collision = fc;

  // F_m (eq. 5-7) over M_i = targets within D_m with R_k != 0: the sum of eq. 5 terms
  // (zero beyond D_m) plus eq. 6, as missionPotential() computes it, in one pass.
  Vec3 fm = Vec3::Zero();
  bool idle = true;
  const double dm2 = po.missionRange * po.missionRange;
  // A full UV cannot load (Sec. IV-A), so no target attracts it (docs/model.md, "Full UVs").
  const bool full = o.fullIgnoresTargets && obs.load >= obs.capacity * (1.0 - 1e-12);
  // The escape methods combine (vmcs.escape): yield filters M_i, commit picks from what is
  // left, geodesic bends every attraction along the shortest path. One stall detector serves all.
  const bool commit = o.escapes("commit"), yield = o.escapes("yield");
  const bool stuck = (commit || yield) && stall_.update(obs.time, obs.position, obs.load, hasGoal(obs));
  if (yield) updateYield(obs, stuck, full, dm2);
  if (ownGeodesicWanted_ && !ownGeodesic_) {
    if (obs.ownMap == nullptr) throw std::logic_error("vmcs.escape geodesic on sensed maps: no map in the observation");
    ownGeodesic_ = std::make_unique<GeodesicAttraction>(*obs.ownMap, ownGeodesicBox_, o.geodesicCell, o.bodyRadius,
                                                        obstacleRange(po), o.geodesicRefresh);
    geodesic_ = ownGeodesic_.get();
  }
  // Eq. 5 toward @p t into @p term (false: it does not attract). With geodesic, along the
  // shortest path, D_m applying to its length (never shorter than the line).
  auto attraction = [&](const TargetBroadcast& t, Vec3& term) {
    if (geodesic_ != nullptr) {
      const GeodesicAttraction::Pull g = geodesic_->toward(t.id, t.position, obs.position, obs.time);
      if (!g.straight) {
        if (!(g.distance < po.missionRange)) return false;
        term = (po.missionRange - g.distance) * g.direction;
        return true;
      }
    }
    term = missionTerm(obs.position, t.position, po);
    return true;
  };
  Vec3 term;
  if (commit) {
    // Escape by commitment: once the UV's own detector says it is stuck, the nearest target in
    // M_i alone attracts it, until that target is empty or leaves D_m (then the plain sum again),
    // or (with yield) is left to a nearer UV.
    const TargetBroadcast* kept = nullptr;
    for (const TargetBroadcast& t : obs.targets) {
      if (static_cast<int>(t.id) == committed_ && static_cast<int>(t.id) != yielded_ && t.remaining > 0.0 && !full &&
          (t.position - obs.position).squaredNorm() < dm2)
        kept = &t;
    }
    if (kept == nullptr) committed_ = -1;
    if (kept == nullptr && stuck && !full) {
      kept = nearestTarget(obs, dm2, yielded_);
      if (kept != nullptr) committed_ = static_cast<int>(kept->id);
    }
    if (kept != nullptr && attraction(*kept, term)) {
      idle = false;
      fm = term;
    } else if (kept != nullptr) {
      committed_ = -1;  // with geodesic, a path longer than D_m: nothing to attend to, the plain sum again
    }
  }
  for (const TargetBroadcast& t : obs.targets) {
    if (full || committed_ >= 0) break;
    if (static_cast<int>(t.id) == yielded_) continue;
    if (t.remaining > 0.0 && (t.position - obs.position).squaredNorm() < dm2 && attraction(t, term)) {
      idle = false;
      fm += term;
    }
  }
  const double stationLoad = (o.returnWhenIdle && idle && obs.load > 0.0) ? obs.capacity : obs.load;
  Vec3 fs = stationPotential(obs.position, obs.station, stationLoad, obs.capacity, po);
  if (geodesic_ != nullptr && !fs.isZero(0.0)) {  // eq. 6 home along the shortest path
    const GeodesicAttraction::Pull g =
        geodesic_->toward(GeodesicAttraction::kStationKey, obs.station, obs.position, obs.time);
    if (!g.straight) fs = fs.norm() * g.direction;
  }
  last_.mission = fm + fs;

  // F_n (eq. 8) with the current H, then Algorithm 1, then F_n again if H changed.
  TopologyInput tin;
  tin.self = id_;
  tin.position = obs.position;
  tin.gateway = obs.gateway;
  tin.gatewayLinked = obs.gatewayLinked;
  tin.commRange = po.commRange;
  tin.neighbors = obs.neighbors;
  refreshHopCount(tin, topology_, o.topology);
  collectHopPositions(obs);
  last_.network = networkPotential(obs.position, hopPositions(), po);

  tin.networkMagnitude = po.gainNetwork * last_.network.norm();
  tin.missionMagnitude = po.gainMission * last_.mission.norm();
  tin.collisionMagnitude = po.gainCollision * last_.collision.norm();
  tin.uniformDraw = unitDraw(rng_);
  lastEvent_ = updateTopology(tin, topology_, o.topology);
  if (lastEvent_ != TopologyEvent::None) {
    hopKnown_.fill(false);
    collectHopPositions(obs);
    last_.network = networkPotential(obs.position, hopPositions(), po);
  }

  const Vec3 a = totalPotential(last_, po);  // eq. 2
  op.levels.clear();
  op.velocity = Vec3::Zero();
  for (const auto& m : *mappings_) m->apply(a, op);
}

VmcsController::~VmcsController() = default;

VmcsController::VmcsController(VmcsOptions options, const mapping::Environment* env)
    : options_(std::move(options)), env_(env) {
  if (options_.escapes("geodesic") && !options_.geodesicOnSensedMap) {
    if (env_ == nullptr) throw std::invalid_argument("vmcs.escape: geodesic needs the world (a map) to plan in");
    geodesic_ = std::make_unique<GeodesicAttraction>(*env_, options_.geodesicCell, options_.bodyRadius,
                                                     obstacleRange(options_.potentials));
  }
  mappings_.push_back(makeMapping("move", options_));
  for (const std::string& name : options_.extraMappings) {
    auto m = makeMapping(name, options_);
    if (m->movesVehicle())
      throw std::invalid_argument("mapping '" + name + "' moves the vehicle; only one move mapping is allowed");
    mappings_.push_back(std::move(m));
  }
}

void VmcsController::reset(const MissionInfo& info) {
  agents_.clear();
  agents_.reserve(static_cast<std::size_t>(info.numUvs));
  for (UvId i = 0; i < info.numUvs; ++i) {
    agents_.emplace_back(i, &options_, &mappings_,
                         makeStream(info.seed, streams::kUvDecision, static_cast<std::uint64_t>(i)));
    agents_.back().setGeodesic(geodesic_.get());
    if (options_.escapes("geodesic") && options_.geodesicOnSensedMap) {
      if (env_ == nullptr) throw std::invalid_argument("vmcs.escape: geodesic needs the world box to plan in");
      agents_.back().useOwnGeodesic(env_->bounds());  // the box is known a priori, the map is sensed
    }
  }
}

void VmcsController::decide(const StepContext& ctx, std::span<Operation> ops) {
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    agents_[i].decide(ctx.observations[i], ops[i]);
  }
}

TopologyState VmcsController::broadcastState(UvId id) const {
  return agents_.at(static_cast<std::size_t>(id)).topology();
}

std::vector<std::pair<std::string, long long>> VmcsController::counters() const {
  if (!options_.escapes("geodesic")) return {};
  long long grids = geodesic_ ? geodesic_->gridsMade() : 0, fields = geodesic_ ? geodesic_->fieldsMade() : 0;
  for (const VmcsAgent& a : agents_)
    if (const GeodesicAttraction* g = a.ownGeodesic()) {
      grids += g->gridsMade();
      fields += g->fieldsMade();
    }
  return {{"geodesic_grids", grids}, {"geodesic_fields", fields}};
}

std::vector<std::pair<std::string, std::string>> VmcsController::levelChannels() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t k = 1; k < mappings_.size(); ++k) out.emplace_back(mappings_[k]->name(), mappings_[k]->unit());
  return out;
}

}  // namespace vmcs::swarm
