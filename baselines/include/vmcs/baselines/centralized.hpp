#pragma once
/// @file
/// The paper's centralized reactive-assignment scheme (Sec. V-A): a station at the
/// gateway commands every UV over the multi-hop network, each command delayed by
/// eq. 20 (t_onehop x N_hops).

#include "vmcs/baselines/delay.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/scenario.hpp"

#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vmcs::baselines {

/// What a UV is doing under the centralized scheme.
enum class CentralTask : std::uint8_t {
  Idle,      ///< hovering, waiting for a command
  ToTarget,  ///< flying to / loading at its assigned target
  Return,    ///< full (or nothing left to do): flying to the station to unload
  Relay,     ///< holding a relay point between the station and a disconnected UV
  Hold,      ///< lost its route to the station on the way to a target: holds position
};
[[nodiscard]] const char* toString(CentralTask t);

/// Which map the station plans routes in.
enum class RouteMap : std::uint8_t {
  Truth,   ///< the world itself (the station knows every obstacle)
  Sensed,  ///< the station's sensed map (world.sensing_map): only what the UVs reported
};

/// Scenario block `routes:`: route planning of the OMPL-planned centralized scheme.
struct RoutePlanningOptions {
  static constexpr const char* kSection = "routes";
  RouteMap map = RouteMap::Truth;
  /// With map: sensed, cells nobody has seen count as free (optimistic: fly, replan when an
  /// obstacle shows up) or occupied (only through space some UV saw free).
  bool unknownOccupied = false;
  /// With map: sensed, the station rebuilds its planning copy of the map at most this often
  /// (and only after new scans); a UV that stopped short of an obstacle is replanned on the next.
  double mapUpdateInterval = 1.0;      ///< s
  std::string planner = "RRTConnect";  ///< OMPL planner name (vmcs plan --help lists them)
  /// s: wall-clock cap per route; a route it cuts short is counted (routes_cut_by_clock) and
  /// makes the run depend on the machine's speed.
  double timeBudget = 0.2;
  /// Planner iterations per route, for solving and again for simplifying (PlanRequest::
  /// iterationBudget): the budget that ends a route's planning, so a run depends only on its
  /// seed; 0 = the clock alone (timeBudget). RRTConnect solves the shipped worlds' routes in at
  /// most a few dozen iterations of about 15 us each; 2000 leave it room, end a route with no
  /// path in about 30 ms, and stay well inside the 0.2 s cap.
  std::uint64_t iterationBudget = 2000;
  bool simplify = true;  ///< shortcut and smooth each path
  /// Count the station's planning time as extra command delay (the UV waits that long
  /// before it moves). Wall-clock time: runs are then not reproducible bit for bit.
  bool planningTimeAsDelay = false;
  std::map<std::string, std::string> params;  ///< planner parameters by OMPL name
  /// Rule S (separation.hpp): false = none; true = hold: after the routes give each UV its
  /// step, a UV holds for that step rather than come closer than D_s = 2 uvs.body_radius_m +
  /// separationMargin to another UV (positions as the station knows them).
  bool separationHold = false;
  double separationMargin = 0.25;  ///< m, D_s beyond touching bodies
  /// s: a UV held this long steps to its right of the nearest UV, at its speed, until it has
  /// moved D_s (both UVs of a head-on pair do, so they pass), where its body fits in the map.
  double separationYield = 0.5;
  void describe(swarm::SettingList& l);
};

/// How commanded routes are flown: straight lines (the paper) or OMPL-planned paths.
struct RouteOptions {
  /// Set: plan every route with OMPL, through this world (or, with planning.map sensed, through
  /// snapshots of the station's sensed map inside this world's box).
  const mapping::Environment* env = nullptr;
  RoutePlanningOptions planning;  ///< planner, budget, simplification, parameters
  double bodyRadius = 0.5;        ///< m, the UV's body plus the planning padding
  double uvRadius = 0.5;          ///< m, the UV's body alone
  double mapResolution = 0.5;     ///< m, for the edge-check step
};

/// Sec. V-A as implemented (docs/model.md, "Centralized baseline"):
/// - the station assigns each idle UV the nearest unfinished target (first assignment
///   and every reassignment after a target empties or a UV unloads);
/// - a UV that fills up returns to the station on its own (no delay) and is reassigned
///   after unloading; with no target left, a loaded idle UV is sent home (a command);
/// - a UV flying to its target that loses its route holds position (no delay); the
///   station sends an idle UV (else a random one that is not holding or returning) to
///   the relay point midway between the station and it (or 0.9 D_n from it toward the
///   station when midway is still out of range; a relay that reaches its point without a
///   route gets a relay of its own, so chains form); relays are released when the UV they
///   serve no longer needs them;
/// - every command from the station (assign, relay, send home) arrives after
///   t_onehop x N_hops (eq. 20) over the real graph; a UV with no route gets none.
/// UVs fly straight to their goal at V_max, or along OMPL routes (RouteOptions). With
/// routes.map sensed the routes go through the station's sensed map, are checked again on
/// every new copy of it and replanned when blocked, and a UV stops short of an obstacle its
/// own sensor sees on its next move (the station then replans). Randomness from the scenario seed.
class CentralizedController final : public swarm::Controller {
 public:
  explicit CentralizedController(const swarm::Scenario& s, RouteOptions routes = {});
  ~CentralizedController() override;
  void reset(const swarm::MissionInfo& info) override;
  void decide(const swarm::StepContext& ctx, std::span<swarm::Operation> ops) override;
  [[nodiscard]] std::string name() const override { return routes_.env ? "centralized-ompl" : "centralized"; }
  [[nodiscard]] long long routesPlanned() const { return routesPlanned_; }
  [[nodiscard]] long long routesFailed() const { return routesFailed_; }
  /// Routes whose planning or simplification the time budget ended before the iteration budget.
  [[nodiscard]] long long routesCutByClock() const { return routesCutByClock_; }
  /// With routes.map sensed: planning copies of the station's map made, and steps a UV's own
  /// sensor stopped it short of an obstacle the station had not mapped.
  [[nodiscard]] long long mapUpdates() const { return mapUpdates_; }
  [[nodiscard]] long long sensorStops() const { return sensorStops_; }
  /// UV-steps routes.separation hold held a UV, and sidesteps held UVs began.
  [[nodiscard]] long long separationHolds() const { return separationHolds_; }
  [[nodiscard]] long long separationSidesteps() const { return sidesteps_; }
  /// routes_planned, routes_failed and routes_cut_by_clock (with OMPL routes); map_copies and sensor_stop_steps
  /// (routes.map sensed); separation_holds and separation_sidesteps (routes.separation hold).
  [[nodiscard]] std::vector<std::pair<std::string, long long>> counters() const override;

  [[nodiscard]] CentralTask task(swarm::UvId id) const { return uvs_.at(static_cast<std::size_t>(id)).task; }
  [[nodiscard]] int targetOf(swarm::UvId id) const { return uvs_.at(static_cast<std::size_t>(id)).target; }
  /// The UV this relay serves (-1 if not a relay) / the relay serving this UV (-1 if none).
  [[nodiscard]] int relayFor(swarm::UvId id) const { return uvs_.at(static_cast<std::size_t>(id)).relayFor; }
  [[nodiscard]] int relayedBy(swarm::UvId id) const { return uvs_.at(static_cast<std::size_t>(id)).relayedBy; }
  [[nodiscard]] double oneHopDelay() const { return oneHop_; }
  [[nodiscard]] long long commandsSent() const { return commandsSent_; }
  [[nodiscard]] long long commandsLost() const override { return commandsLost_; }
  /// With OMPL routes: the route UV @p id follows and how many plans it has had.
  [[nodiscard]] swarm::RouteView route(swarm::UvId id) const override;

 private:
  struct Uv {
    CentralTask task = CentralTask::Idle;
    int target = -1;  // TargetId for ToTarget / Hold
    swarm::Vec3 goal = swarm::Vec3::Zero();
    int relayFor = -1;   // Relay: the held UV it serves
    int relayedBy = -1;  // Hold: the UV sent to relay for it
    bool commandPending = false;
    int pendingRelayFor = -1;  // a relay command for this UV is on its way
  };
  struct Command {
    double arrival;
    int uv;
    CentralTask task;
    int target;
    swarm::Vec3 goal;
    int relayFor;
    bool lost = false;  ///< faults.message_loss: it never arrives (the station resends once it sees no effect)
  };
  void send(const swarm::WorldView& w, int uv, CentralTask task, int target, const swarm::Vec3& goal, int relayFor);
  [[nodiscard]] int nearestTarget(const swarm::WorldView& w, const swarm::Vec3& from) const;

  /// Velocity along UV @p i's route to @p goal (planning or replanning it when needed).
  swarm::Vec3 routeVelocity(std::size_t i, const swarm::Vec3& position, const swarm::Vec3& goal, double t, double dt);

  struct Route {
    swarm::Vec3 goal = swarm::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    std::vector<swarm::Vec3> waypoints;
    std::size_t next = 0;
    double retryAt = 0.0;            // s: after a failed plan, try again then
    double startAt = 0.0;            // s: with planning time as delay, the UV moves from then on
    bool recheck = false;            // the planning map changed: check the whole route once
    bool stopped = false;            // its sensor stopped it: replan on the next map copy
    std::size_t escapeWaypoint = 0;  // 1: waypoint 1 is an escape point (escapePoint()); 0: none
    std::uint64_t plans = 0;         // plans made so far (recordings mark each)
    const char* reason = "";         // why the last one was made
  };
  [[nodiscard]] bool sensed() const { return routes_.env != nullptr && routes_.planning.map == RouteMap::Sensed; }
  /// A point near @p position valid for planning, reached in a straight line the body alone can
  /// fly, when the planning map counts @p position itself as blocked; none within two cells.
  [[nodiscard]] std::optional<swarm::Vec3> escapePoint(const swarm::Vec3& position);
  /// With routes.map sensed: a new planning copy of the station's map when one is due.
  void refreshSensedMap(const swarm::WorldView& w, double t);
  /// Whether the route from @p position through its remaining waypoints (all of them, or only
  /// the next leg) meets an obstacle of the planning map.
  [[nodiscard]] bool routeBlocked(const Route& r, const swarm::Vec3& position, bool wholeRoute);
  /// With routes.map sensed: the UV's own last scan shows an obstacle its body would touch on
  /// this step's move @p v (s: dt): it stops rather than fly into what the station missed.
  [[nodiscard]] bool sensorSaysStop(const swarm::Observation& o, const swarm::Vec3& v, double dt) const;
  /// routes.separation hold: Rule S over the steps in @p ops, after held UVs' sidesteps.
  void separate(const swarm::WorldView& w, double dt, std::span<swarm::Operation> ops);
  struct Sidestep {
    swarm::Vec3 direction = swarm::Vec3::Zero();  // unit, world frame
    int steps = 0;                                // steps of it left
  };
  RouteOptions routes_;
  std::unique_ptr<class PathPlanner> planner_;
  std::vector<Route> route_;
  long long routesPlanned_ = 0, routesFailed_ = 0, routesCutByClock_ = 0;
  long long sensorStops_ = 0;                            // steps a UV's own sensor stopped it (routes.map sensed)
  long long separationHolds_ = 0;                        // UV-steps Rule S held (routes.separation hold)
  long long sidesteps_ = 0;                              // sidesteps begun by held UVs
  std::vector<swarm::Vec3> steps_;                       // Rule S: each UV's step this decision, m
  std::vector<double> heldFor_;                          // s each UV has been held without a break
  std::vector<Sidestep> sidestep_;                       // a held UV's way out
  std::unique_ptr<mapping::OccupancyWorld> sensedCopy_;  // planning copy of the station's map
  long long sensedRevision_ = -1;
  double nextMapUpdate_ = 0.0;  // s
  long long mapUpdates_ = 0;
  double maxSpeed_;
  double oneHop_;
  double capacity_;
  std::vector<Uv> uvs_;
  std::vector<Command> pending_;
  swarm::Rng rng_;
  long long commandsSent_ = 0, commandsLost_ = 0;
  double commandLoss_ = 0.0;  // faults.message_loss, per hop
  swarm::Rng lossRng_;
  double truthResolution_, truthBodyRadius_;  // routes_' values before any sensed copy (m)
};

}  // namespace vmcs::baselines
