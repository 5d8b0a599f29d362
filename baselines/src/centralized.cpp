#include "vmcs/baselines/centralized.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/baselines/separation.hpp"
#include "vmcs/mapping/sensed_map.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace vmcs::baselines {

namespace {
constexpr std::array<std::pair<RouteMap, const char*>, 2> kRouteMapNames{
    {{RouteMap::Truth, "truth"}, {RouteMap::Sensed, "sensed"}}};
constexpr std::array<std::pair<bool, const char*>, 2> kUnknownNames{{{true, "occupied"}, {false, "free"}}};
constexpr std::array<std::pair<bool, const char*>, 2> kSeparationNames{{{false, "none"}, {true, "hold"}}};
}  // namespace

void RoutePlanningOptions::describe(swarm::SettingList& l) {
  using swarm::SettingRange;
  l.text("planner", planner, "scheme centralized-ompl: OMPL planner (vmcs plan --help lists them)")
      .real("time_budget_s", timeBudget, "s", SettingRange::closed(1e-3, 60.0),
            "wall-clock cap on planning per route: a route it cuts short (routes_cut_by_clock) makes the run "
            "depend on the machine")
      .integer("iteration_budget", iterationBudget, "", SettingRange::closed(0, 1e8),
               "planner iterations per route, for solving and again for simplifying: ends planning by a count, "
               "so runs depend on their seed alone (0 = the clock alone, time_budget_s)")
      .boolean("simplify", simplify, "shortcut and smooth each path")
      .boolean("planning_time_as_delay", planningTimeAsDelay,
               "planning time adds to the command delay (wall clock: not reproducible)")
      .textMap("params", params, "planner parameters by OMPL name")
      .choice("map", map, kRouteMapNames,
              "plan in the true world, or in the station's sensed map (needs world.sensing_map: true)")
      .choice("unknown", unknownOccupied, kUnknownNames, "map: sensed: cells no UV has reported count as")
      .real("map_update_interval_s", mapUpdateInterval, "s", SettingRange::closed(0.0, 3600.0),
            "map: sensed: the station copies its sensed map for planning at most this often (0 = every step "
            "with new scans)")
      .choice("separation", separationHold, kSeparationNames,
              "none; hold: a UV holds for a step rather than come closer than 2 uvs.body_radius_m + "
              "separation_margin_m to another UV (Rule S; beyond the paper)")
      .real("separation_margin_m", separationMargin, "m", SettingRange::closed(0.0, 100.0),
            "separation hold: the gap kept between bodies")
      .real("separation_yield_s", separationYield, "s", SettingRange::closed(0.0, 3600.0),
            "separation hold: a UV held this long steps to its right of the nearest UV until it has moved "
            "the separation (a head-on pair passes)");
}

using swarm::Vec3;

const char* toString(CentralTask t) {
  switch (t) {
    case CentralTask::Idle:
      return "idle";
    case CentralTask::ToTarget:
      return "to_target";
    case CentralTask::Return:
      return "return";
    case CentralTask::Relay:
      return "relay";
    case CentralTask::Hold:
      return "hold";
  }
  return "?";
}

CentralizedController::CentralizedController(const swarm::Scenario& s, RouteOptions routes)
    : routes_(std::move(routes)),
      maxSpeed_(s.uvs.maxSpeed),
      oneHop_(baselines::oneHopDelay(s)),
      capacity_(s.uvs.capacity),
      rng_(swarm::makeStream(s.seed, swarm::streams::kController)),
      commandLoss_(s.faults.messageLoss),
      lossRng_(swarm::makeStream(s.seed, swarm::streams::kCommandLoss)),
      truthResolution_(routes_.mapResolution),
      truthBodyRadius_(routes_.bodyRadius) {}

CentralizedController::~CentralizedController() = default;

void CentralizedController::reset(const swarm::MissionInfo& info) {
  uvs_.assign(static_cast<std::size_t>(info.numUvs), Uv{});
  route_.assign(static_cast<std::size_t>(info.numUvs), Route{});
  if (routes_.env != nullptr && !planner_) {
    planner_ = std::make_unique<PathPlanner>(*routes_.env, routes_.mapResolution, info.seed);
  }
  if (sensed()) {                              // the first decide() copies the station's map
    routes_.mapResolution = truthResolution_;  // a previous run's copies may have changed them
    routes_.bodyRadius = truthBodyRadius_;
    if (planner_) planner_->setEnvironment(*routes_.env, routes_.mapResolution);
    sensedCopy_.reset();
    sensedRevision_ = -1;
    nextMapUpdate_ = 0.0;
    mapUpdates_ = 0;
    sensorStops_ = 0;
  }
  pending_.clear();
  rng_ = swarm::makeStream(info.seed, swarm::streams::kController);
  lossRng_ = swarm::makeStream(info.seed, swarm::streams::kCommandLoss);
  commandsSent_ = 0;
  commandsLost_ = 0;
  separationHolds_ = 0;
  sidesteps_ = 0;
  heldFor_.clear();
  sidestep_.clear();
}

int CentralizedController::nearestTarget(const swarm::WorldView& w, const Vec3& from) const {
  int best = -1;
  double bestD = std::numeric_limits<double>::infinity();
  for (const swarm::TargetBroadcast& t : w.targets) {
    const double d = (t.position - from).squaredNorm();
    if (t.remaining > 0.0 && d < bestD) {
      bestD = d;
      best = t.id;
    }
  }
  return best;
}

void CentralizedController::send(const swarm::WorldView& w, int uv, CentralTask task, int target, const Vec3& goal,
                                 int relayFor) {
  const int hops = w.uvTrueHops[static_cast<std::size_t>(uv)];
  if (hops < 0) return;  // no route: the command cannot reach it; tried again next step
  bool lost = false;
  if (commandLoss_ > 0.0) {  // it crosses `hops` links, each losing it with commandLoss_
    lost = std::uniform_real_distribution<double>(0.0, 1.0)(lossRng_) >= std::pow(1.0 - commandLoss_, hops);
  }
  pending_.push_back({w.time + commandDelay(oneHop_, hops), uv, task, target, goal, relayFor, lost});
  uvs_[static_cast<std::size_t>(uv)].commandPending = true;
  uvs_[static_cast<std::size_t>(uv)].pendingRelayFor = task == CentralTask::Relay ? relayFor : -1;
  ++commandsSent_;
}

void CentralizedController::decide(const swarm::StepContext& ctx, std::span<swarm::Operation> ops) {
  if (ctx.world == nullptr) throw std::logic_error("centralized: needs the station's world view");
  const swarm::WorldView& w = *ctx.world;
  const double t = ctx.time;
  auto targetRemaining = [&](int id) {
    for (const auto& tg : w.targets) {
      if (tg.id == id) return tg.remaining;
    }
    return 0.0;  // not broadcast any more: empty
  };
  auto targetPos = [&](int id) {
    for (const auto& tg : w.targets) {
      if (tg.id == id) return tg.position;
    }
    return w.station;
  };

  // Commands that arrive now take effect.
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const Command& a, const Command& b) { return a.arrival < b.arrival; });
  std::size_t done = 0;
  for (; done < pending_.size() && pending_[done].arrival <= t + 1e-12; ++done) {
    const Command& c = pending_[done];
    Uv& u = uvs_[static_cast<std::size_t>(c.uv)];
    u.commandPending = false;
    u.pendingRelayFor = -1;
    if (c.lost) {
      ++commandsLost_;
      continue;  // never arrived: the UV keeps its task, and the station decides again
    }
    if (u.task == CentralTask::Return || u.task == CentralTask::Hold) continue;  // its own rules win
    u.task = c.task;
    u.target = c.target;
    u.goal = c.goal;
    u.relayFor = c.relayFor;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(done));

  // The UVs' own rules (no network delay: Sec. V-A).
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    Uv& u = uvs_[i];
    if (!w.uvFailed.empty() && w.uvFailed[i] != 0) {  // failed: the station stops counting on it
      u = Uv{};
      continue;
    }
    const double load = w.uvLoads[i];
    const bool connected = w.uvTrueHops[i] > 0;
    if (load >= capacity_ * (1.0 - 1e-12) && u.task != CentralTask::Return) {
      u.task = CentralTask::Return;  // full: home to unload
      u.goal = w.station;
    } else if ((u.task == CentralTask::Return && load <= 0.0) ||
               (u.task == CentralTask::ToTarget && targetRemaining(u.target) <= 0.0)) {
      u.task = CentralTask::Idle;  // unloaded, or its target emptied: wait for the next assignment
    } else if (u.task == CentralTask::ToTarget && !connected) {
      u.task = CentralTask::Hold;  // lost the route: hold position (its relay, if any, is moved below)
      u.goal = w.uvPositions[i];
    } else if (u.task == CentralTask::Hold) {
      if (targetRemaining(u.target) <= 0.0) {
        u.task = CentralTask::Idle;
      } else if (connected) {
        u.task = CentralTask::ToTarget;  // route restored: carry on
        u.goal = targetPos(u.target);
      }
    }
  }
  // Relays whose served UV no longer needs them are released (a chain unwinds from its end).
  for (Uv& u : uvs_) {
    if (u.task != CentralTask::Relay) continue;
    const CentralTask served = uvs_[static_cast<std::size_t>(u.relayFor)].task;
    if (served != CentralTask::Hold && served != CentralTask::ToTarget && served != CentralTask::Relay) {
      u.task = CentralTask::Idle;
      u.relayedBy = -1;
    }
  }

  // The station's decisions (commands, delayed by eq. 20).
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    Uv& u = uvs_[i];
    // A held UV, or a relay that reached its point and still has no route, needs a relay.
    const bool arrivedRelay = u.task == CentralTask::Relay && (w.uvPositions[i] - u.goal).norm() < 1e-6;
    const bool wantsRelay = u.task == CentralTask::Hold || (arrivedRelay && w.uvTrueHops[i] < 0);
    if (!wantsRelay) continue;
    if (u.relayedBy >= 0) {
      // Its relay is still serving it: once that relay has arrived and the route is still
      // lost, move the same relay to the new point (no new UV is taken).
      Uv& r = uvs_[static_cast<std::size_t>(u.relayedBy)];
      const bool serving = (r.task == CentralTask::Relay && r.relayFor == static_cast<int>(i)) ||
                           r.pendingRelayFor == static_cast<int>(i);
      if (serving &&
          (r.commandPending || (w.uvPositions[static_cast<std::size_t>(u.relayedBy)] - r.goal).norm() > 1e-6))
        continue;
      if (!serving) u.relayedBy = -1;
    }
    // Midway to the station, or 0.9 D_n toward it when midway would still be out of range
    // (that relay then asks for its own: a chain of links shorter than D_n).
    const Vec3 toStation = w.station - w.uvPositions[i];
    const double dist = toStation.norm();
    const double step = std::min(0.5 * dist, 0.9 * w.commRange);
    const Vec3 relayPoint = dist > 1e-9 ? Vec3(w.uvPositions[i] + step * (toStation / dist)) : w.station;
    int pick = -1;
    double bestD = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < uvs_.size(); ++j) {  // prefer a UV with no target
      if (j == i || uvs_[j].task != CentralTask::Idle || uvs_[j].commandPending || w.uvTrueHops[j] < 0) continue;
      const double d = (w.uvPositions[j] - relayPoint).squaredNorm();
      if (d < bestD) {
        bestD = d;
        pick = static_cast<int>(j);
      }
    }
    if (u.relayedBy >= 0) {
      if ((uvs_[static_cast<std::size_t>(u.relayedBy)].goal - relayPoint).norm() > 1.0) {
        send(w, u.relayedBy, CentralTask::Relay, -1, relayPoint, static_cast<int>(i));
      }
      continue;
    }
    if (pick < 0) {  // else a random UV that can take it
      std::vector<int> able;
      for (std::size_t j = 0; j < uvs_.size(); ++j) {
        const CentralTask tj = uvs_[j].task;
        if (j != i && tj != CentralTask::Hold && tj != CentralTask::Return && tj != CentralTask::Relay &&
            !uvs_[j].commandPending && w.uvTrueHops[j] > 0) {
          able.push_back(static_cast<int>(j));
        }
      }
      if (!able.empty()) pick = able[std::uniform_int_distribution<std::size_t>(0, able.size() - 1)(rng_)];
    }
    if (pick >= 0) {
      send(w, pick, CentralTask::Relay, -1, relayPoint, static_cast<int>(i));
      u.relayedBy = pick;
    }
  }
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    Uv& u = uvs_[i];
    if (u.task != CentralTask::Idle || u.commandPending) continue;
    const int target = nearestTarget(w, w.uvPositions[i]);
    if (target >= 0) {
      send(w, static_cast<int>(i), CentralTask::ToTarget, target, targetPos(target), -1);
    } else if (w.uvLoads[i] > 0.0) {
      send(w, static_cast<int>(i), CentralTask::Return, -1, w.station, -1);  // nothing left: bring the load home
    }
  }

  // Flight to the goal at up to V_max, arriving exactly: straight, or along a planned route.
  if (sensed()) refreshSensedMap(w, t);
  for (std::size_t i = 0; i < uvs_.size(); ++i) {
    const Uv& u = uvs_[i];
    ops[i].levels.clear();
    if (u.task == CentralTask::Idle) {
      ops[i].velocity = Vec3::Zero();
      continue;
    }
    const Vec3 goal = u.task == CentralTask::ToTarget ? targetPos(u.target) : u.goal;
    ops[i].velocity = routeVelocity(i, w.uvPositions[i], goal, t, ctx.dt);
    if (sensed() && i < ctx.observations.size() && sensorSaysStop(ctx.observations[i], ops[i].velocity, ctx.dt)) {
      ops[i].velocity = Vec3::Zero();
      route_[i].stopped = true;  // replanned on the next copy of the station's map
      ++sensorStops_;
    }
  }
  if (routes_.env != nullptr && routes_.planning.separationHold) separate(w, ctx.dt, ops);
}

void CentralizedController::separate(const swarm::WorldView& w, double dt, std::span<swarm::Operation> ops) {
  const std::size_t n = uvs_.size();
  const double ds = 2.0 * routes_.uvRadius + routes_.planning.separationMargin;
  steps_.resize(n);
  heldFor_.resize(n, 0.0);
  sidestep_.resize(n, Sidestep{});
  for (std::size_t i = 0; i < n; ++i) {
    const bool failed = i < w.uvFailed.size() && w.uvFailed[i] != 0;
    steps_[i] = failed ? Vec3::Zero() : Vec3(dt * ops[i].velocity);
    if (failed || steps_[i].isZero(0.0)) {
      sidestep_[i].steps = 0;  // not held: heldFor_ restarts below
      continue;
    }
    // A UV held for routes.separation_yield_s gives way: it steps to its right of the UV
    // nearest to it (both of a head-on pair do, so they pass each other), at its speed, for
    // as many steps as cover D_s, where its body fits in the map.
    Sidestep& side = sidestep_[i];
    if (side.steps == 0 && heldFor_[i] >= routes_.planning.separationYield) {
      int nearest = -1;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n; ++j) {
        const double d = (w.uvPositions[j] - w.uvPositions[i]).norm();
        if (j != i && d < best) {
          best = d;
          nearest = static_cast<int>(j);
        }
      }
      if (nearest >= 0 && best > 0.0) {
        const Vec3 toward = (w.uvPositions[static_cast<std::size_t>(nearest)] - w.uvPositions[i]) / best;
        Vec3 right = toward.cross(Vec3::UnitZ());
        if (right.norm() < 0.1) right = toward.cross(Vec3::UnitX());  // the other UV is above or below
        side.direction = right.normalized();
        side.steps = static_cast<int>(std::ceil(ds / steps_[i].norm()));
        ++sidesteps_;
      }
    }
    if (side.steps > 0) {
      --side.steps;
      const Vec3 step = steps_[i].norm() * side.direction;
      if (planner_->valid(w.uvPositions[i] + step, routes_.bodyRadius)) {
        steps_[i] = step;
      } else {
        side.steps = 0;  // a wall on that side: back to the route
      }
    }
  }
  separationHolds_ += holdForSeparation(w.uvPositions, steps_, ds);
  for (std::size_t i = 0; i < n; ++i) {
    const bool wantsToMove = !ops[i].velocity.isZero(0.0);
    ops[i].velocity = steps_[i] / dt;
    heldFor_[i] = wantsToMove && steps_[i].isZero(0.0) ? heldFor_[i] + dt : 0.0;
  }
}

swarm::RouteView CentralizedController::route(swarm::UvId id) const {
  const auto i = static_cast<std::size_t>(id);
  if (i >= route_.size()) return {};  // straight-line flight: no planned routes
  const Route& r = route_[i];
  return {&r.waypoints, r.plans, r.reason};
}

std::vector<std::pair<std::string, long long>> CentralizedController::counters() const {
  if (routes_.env == nullptr) return {};
  std::vector<std::pair<std::string, long long>> c{
      {"routes_planned", routesPlanned_}, {"routes_failed", routesFailed_}, {"routes_cut_by_clock", routesCutByClock_}};
  if (sensed()) {
    c.emplace_back("map_copies", mapUpdates_);
    c.emplace_back("sensor_stop_steps", sensorStops_);
  }
  if (routes_.planning.separationHold) {
    c.emplace_back("separation_holds", separationHolds_);
    c.emplace_back("separation_sidesteps", sidesteps_);
  }
  return c;
}

void CentralizedController::refreshSensedMap(const swarm::WorldView& w, double t) {
  if (w.stationMap == nullptr)
    throw std::logic_error("centralized-ompl: routes.map sensed needs the station's sensed map (world.sensing_map)");
  const long long revision = w.stationMap->revision();
  if (sensedCopy_ && (revision == sensedRevision_ || t + 1e-12 < nextMapUpdate_)) return;
  auto copy = w.stationMap->snapshot(
      routes_.planning.unknownOccupied ? mapping::UnknownPolicy::Occupied : mapping::UnknownPolicy::Free,
      routes_.env->bounds());
  // Edge checks, padding and the sensor stop follow the sensed map's cells (a prior map may
  // have its own resolution).
  routes_.mapResolution = copy->resolution();
  routes_.bodyRadius = routes_.uvRadius + 0.25 * routes_.mapResolution;
  planner_->setEnvironment(*copy, routes_.mapResolution);  // before the old copy goes: its checker reads it
  sensedCopy_ = std::move(copy);
  sensedRevision_ = revision;
  nextMapUpdate_ = t + routes_.planning.mapUpdateInterval;
  ++mapUpdates_;
  for (Route& r : route_) r.recheck = true;
}

bool CentralizedController::routeBlocked(const Route& r, const Vec3& position, bool wholeRoute) {
  Vec3 a = position;
  const std::size_t last = wholeRoute ? r.waypoints.size() : std::min(r.next + 1, r.waypoints.size());
  for (std::size_t w = r.next; w < last; ++w) {
    const Vec3& b = r.waypoints[w];
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * routes_.mapResolution))));
    // The move out of a start the map came to block is held to the body alone (escapePoint()).
    const double radius = w == r.escapeWaypoint ? routes_.uvRadius : routes_.bodyRadius;
    for (int k = 1; k <= n; ++k)
      if (!planner_->valid(a + (b - a) * (static_cast<double>(k) / n), radius)) return true;
    a = b;
  }
  return false;
}

bool CentralizedController::sensorSaysStop(const swarm::Observation& o, const Vec3& v, double dt) const {
  // The body swept over this step against every point the UV's sensor hit. Rays hit a surface
  // at points a few tenths of a metre apart, so:
  // - a hit on an obstacle the station's planning copy does not hold stops the UV when the
  //   body comes within one cell of it (the surface around the point is not mapped);
  // - a hit on a cell the copy holds is what the route was planned around, but the surface
  //   may go on into cells the copy does not know (a tree top seen at one corner): the UV
  //   stops when its body would come within an eighth of a cell of such an unknown neighbour.
  const double res = routes_.mapResolution;
  const double reach = routes_.uvRadius + res;
  const double nearReach = routes_.uvRadius + 0.125 * res;
  const Vec3 a = o.position;
  const Vec3 step = v * dt;
  const Vec3 end = a + step;
  const double len2 = step.squaredNorm();
  if (len2 <= 0.0) return false;
  const Vec3& origin = sensedCopy_->gridOrigin();
  for (const swarm::WeightedPoint& h : o.obstacles) {
    const Vec3 rel = h.position - a;
    if (rel.dot(step) <= 0.0) continue;  // behind: moving away from it
    const double s = std::clamp(rel.dot(step) / len2, 0.0, 1.0);
    if ((h.position - (a + s * step)).squaredNorm() >= reach * reach) continue;
    // The hit lies on a face (edge, corner) of the cell it hit: known when a cell touching the
    // point is occupied in the copy. Exact hits only: with range noise or position error
    // (sensor.noise_std_m, faults.position_error_std_m) mapped surfaces can look new, and a UV
    // then stops near walls it may pass (docs/worlds.md).
    std::optional<Vec3> known;
    const double e = 1e-2 * res;
    for (int c = 0; c < 8 && !known; ++c) {
      const Vec3 q = h.position + Vec3((c & 1) ? e : -e, (c & 2) ? e : -e, (c & 4) ? e : -e);
      if (sensedCopy_->cellAt(q) == mapping::Cell::Occupied) known = q;
    }
    if (!known) return true;
    const Vec3 centre = origin + (((*known - origin) / res).array().floor() + 0.5).matrix() * res;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Vec3 n = centre + Vec3(dx, dy, dz) * res;
          const Vec3 lo = n - Vec3::Constant(0.5 * res), hi = n + Vec3::Constant(0.5 * res);
          if ((end.cwiseMax(lo).cwiseMin(hi) - end).norm() >= nearReach) continue;
          if (sensedCopy_->cellAt(n) == mapping::Cell::Unknown) return true;
        }
  }
  return false;
}

std::optional<Vec3> CentralizedController::escapePoint(const Vec3& position) {
  // The nearest valid point on rays along the 26 grid directions, a quarter cell apart, up to
  // two cells, reached by a straight move the UV's own body (no padding) can make.
  const double step = 0.25 * routes_.mapResolution;
  for (int k = 1; k <= 8; ++k) {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Vec3 dir = Vec3(dx, dy, dz).normalized();
          const Vec3 q = position + dir * (k * step);
          if (!planner_->valid(q, routes_.bodyRadius)) continue;
          bool clear = true;
          for (int m = 1; m <= 2 * k && clear; ++m)
            clear = planner_->valid(position + dir * (m * 0.5 * step), routes_.uvRadius);
          if (clear) return q;
        }
  }
  return std::nullopt;
}

Vec3 CentralizedController::routeVelocity(std::size_t i, const Vec3& position, const Vec3& goal, double t, double dt) {
  auto toward = [&](const Vec3& g) {
    const Vec3 to = g - position;
    const double d = to.norm();
    return d > 1e-9 ? Vec3(std::min(maxSpeed_, d / dt) * (to / d)) : Vec3(Vec3::Zero());
  };
  if (!planner_) return toward(goal);
  Route& r = route_[i];
  const bool newGoal = !((r.goal - goal).norm() < 1e-9);
  // The next leg is re-checked every step, the whole route after the planning map changed:
  // a blocked leg (or a new goal, or a stop by the UV's own sensor) means a new plan.
  bool blocked = false;
  if (!newGoal && r.next < r.waypoints.size()) blocked = routeBlocked(r, position, r.recheck);
  const bool stoppedBySensor = r.recheck && r.stopped;
  if (stoppedBySensor) blocked = true;  // the station replans from where it stopped
  if (r.recheck) r.recheck = false;
  if (newGoal || blocked || (r.waypoints.empty() && t >= r.retryAt)) {
    ++r.plans;
    r.reason = newGoal ? "new goal" : stoppedBySensor ? "stopped by its sensor" : blocked ? "blocked" : "retry";
    r.goal = goal;
    r.waypoints.clear();
    r.next = 0;
    r.stopped = false;
    // A start the planning map now counts as blocked (an obstacle mapped after the UV came
    // close, within the planning padding): leave it along a short straight move first.
    const std::optional<Vec3> exit =
        planner_->valid(position, routes_.bodyRadius) ? std::optional<Vec3>(position) : escapePoint(position);
    PlanRequest q;
    q.from = exit.value_or(position);
    q.to = goal;
    q.planner = routes_.planning.planner;
    q.timeBudget = routes_.planning.timeBudget;
    q.iterationBudget = routes_.planning.iterationBudget;
    q.bodyRadius = routes_.bodyRadius;
    q.simplify = routes_.planning.simplify;
    q.params = routes_.planning.params;
    const PlanResult res = planner_->plan(q);
    ++routesPlanned_;
    if (res.clockCut) ++routesCutByClock_;
    r.escapeWaypoint = 0;
    if (res.solved) {
      r.waypoints = res.waypoints;
      if (res.waypoints.front() != position) {  // from an escape point: fly there first
        r.waypoints.insert(r.waypoints.begin(), position);
        r.escapeWaypoint = 1;
      }
      r.next = 1;
      r.startAt = routes_.planning.planningTimeAsDelay ? t + res.planningTime + res.simplificationTime : t;
    } else {
      ++routesFailed_;
      r.retryAt = t + 1.0;  // hold and try again in a second
    }
  }
  if (r.waypoints.empty() || t < r.startAt) return Vec3::Zero();
  while (r.next < r.waypoints.size() && (r.waypoints[r.next] - position).norm() < 1e-9) ++r.next;
  if (r.next >= r.waypoints.size()) return Vec3::Zero();
  return toward(r.waypoints[r.next]);
}

}  // namespace vmcs::baselines
