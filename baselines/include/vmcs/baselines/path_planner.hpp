#pragma once
/// @file
/// Single-query path planning through an Environment with OMPL (OMPL lives only in the
/// baselines module). A UV body (sphere) is valid where it is inside the world box and
/// its collision checker (FCL against the octree for OctoMap worlds) reports no contact.

#include "vmcs/mapping/environment.hpp"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vmcs::baselines {

using mapping::Vec3;

/// One planning query. Units: m, s.
struct PlanRequest {
  Vec3 from = Vec3::Zero();
  Vec3 to = Vec3::Zero();
  std::string planner = "RRTConnect";  ///< see plannerNames()
  double timeBudget = 1.0;             ///< s of planning time at most
  /// Planner iterations at most (turns of the planner's loop: OMPL termination checks), for
  /// solving and again for simplifying; 0 = the clock alone (timeBudget). With a budget a
  /// query's answer depends only on its seed, as long as timeBudget (then a wall-clock cap)
  /// does not end it first (PlanResult::clockCut); for the single-threaded planners only
  /// (PRM and PRMstar grow their roadmap in a second thread that counts too).
  std::uint64_t iterationBudget = 0;
  bool simplify = true;     ///< shortcut + smooth the path after solving
  double bodyRadius = 0.5;  ///< UV sphere radius, m
  /// Motion validity is checked every `resolutionFactor` x (map resolution) along edges
  /// (OMPL's default, 1% of the space extent, is 1 m on a 100 m map: too coarse).
  double resolutionFactor = 0.5;
  std::map<std::string, std::string> params;  ///< planner parameters by OMPL name ("range", "goal_bias", ...)
  /// m; > 0: a start or goal where the body does not fit is moved to the nearest point within
  /// this distance where it does (nearestValidPoint), and the answer says where
  /// (PlanResult::snappedFrom/To); 0: such an end is refused.
  double snapRadius = 0.0;
};

/// How a query ended. Front ends decide by this (exit status, HTTP status, exception), never
/// by the status text.
enum class PlanStatus : std::uint8_t {
  Solved,        ///< an exact solution
  InvalidStart,  ///< the start is outside the box or its body collides
  InvalidGoal,   ///< the goal is
  NoSolution,    ///< none within the budget (time or iterations)
  Failed,        ///< the planner ended otherwise (OMPL's status in the text)
};

struct PlanResult {
  bool solved = false;  ///< an exact solution was found (outcome == Solved)
  PlanStatus outcome = PlanStatus::Failed;
  std::string status;         ///< "solved", "invalid start", "invalid goal", "no solution within the time budget", ...
  double planningTime = 0.0;  ///< s
  double simplificationTime = 0.0;  ///< s
  /// The time budget, not the iteration budget, ended solving or simplifying: the answer
  /// then depends on the machine's speed (always false without an iteration budget, where
  /// the clock is the budget).
  bool clockCut = false;
  std::uint64_t iterations = 0;  ///< termination checks while solving (the iteration budget's count)
  double length = 0.0;           ///< m, of the returned path
  std::vector<Vec3> waypoints;   ///< m, from start to goal
  bool snapAsked = false;        ///< the request had a snap radius
  /// Where a start or goal the body did not fit at was moved to (snapping); empty when the
  /// requested point was used as it was.
  std::optional<Vec3> snappedFrom, snappedTo;
};

/// Accepted ranges of a query's numbers (the CLI's flags and the service's fields).
struct ValueRange {
  double min, max;
  [[nodiscard]] bool contains(double v) const { return v >= min && v <= max; }
};
inline constexpr ValueRange kTimeBudgetRange{1e-3, 3600.0};        ///< s
inline constexpr ValueRange kBodyRadiusRange{1e-3, 100.0};         ///< m
inline constexpr ValueRange kResolutionFactorRange{0.01, 10.0};    ///< fraction of the map resolution
inline constexpr std::uint64_t kMaxIterationBudget = 100'000'000;  ///< planner iterations
inline constexpr ValueRange kSnapRange{0.0, 10.0};                 ///< m (0: no snapping)

/// The nearest point to @p p, within @p within m, where a body of @p radius is valid (inside
/// the box, no collision by env's body checker and its unknown policy): searched on a lattice
/// around @p p at the map's resolution (coarser when that would be more than about 300 000
/// points), nearest first, ties in lexicographic order; @p p itself when it is valid. Empty
/// when there is none (or @p p is not finite). Reads @p env only.
[[nodiscard]] std::optional<Vec3> nearestValidPoint(const mapping::Environment& env, const Vec3& p, double radius,
                                                    double within);

/// The message for a start or goal @p p (named @p field) PathPlanner::plan refused as outside
/// the map or in an obstacle: "FIELD: expected a point inside the map [min] to [max] m, at
/// least R m (RADIUSFIELD) from obstacles; got [x, y, z]: REASON", the reason from
/// mapping::checkBody (outside the box by how much, in an occupied or unknown cell, how close).
/// Then what would work, under the front end's name @p snapField for the snap radius: with
/// @p snap > 0 (the request snapped and found nothing) "; no valid point within S m (SNAP)";
/// with 0 and a @p snapField, the nearest valid point within 2 m and how far ("; the nearest
/// valid point is [x, y, z], 0.3 m away: SNAP 0.3 plans from it").
[[nodiscard]] std::string endpointMessage(const mapping::Environment& env, const Vec3& p, double radius,
                                          const std::string& field, const std::string& radiusField, double snap = 0.0,
                                          const std::string& snapField = "");

/// A result as `vmcs plan --json`, the service's /v1/plan and the Python `plan()` give it:
/// solved, status, planning_time_s, simplification_time_s, path_length_m, waypoints_m.
[[nodiscard]] nlohmann::json planResultJson(const PlanResult& r);

/// Checks @p params against planner @p planner's declared parameters: each name one of its
/// own, each value one OMPL reads and within the range OMPL declares for it ("0.:1.:10000."
/// for RRTConnect's range). Throws std::invalid_argument naming the planner or the parameter.
void checkPlannerParams(const std::string& planner, const std::map<std::string, std::string>& params);

/// Planner names accepted by PathPlanner::plan.
[[nodiscard]] std::vector<std::string> plannerNames();
/// True for planners whose queries solve beside other threads' queries (the rest plan one
/// at a time process-wide; see PathPlanner).
[[nodiscard]] bool solvesInParallel(const std::string& planner);
/// True for the multi-query planners a Roadmap can keep (PRM, PRMstar, LazyPRMstar).
[[nodiscard]] bool keepsRoadmap(const std::string& planner);

/// Plans in @p env for a body of the request's radius. Never hangs: every query ends
/// within its time budget (plus simplification). Thread-safety rule: one PathPlanner per
/// thread; planners in different threads may plan at the same time. OMPL's seed generator
/// is process-wide, so every query makes its OMPL objects under one process-wide lock;
/// RRTConnect queries (solvesInParallel()) then solve and simplify beside each other, the
/// other planners hold the lock to the end of the query.
/// Throws std::invalid_argument for an unknown planner or parameter.
class PathPlanner {
 public:
  /// @p seed: query k of this planner seeds OMPL's random numbers from stream
  /// (seed, streams::kPlanner, k), so the same seed and the same queries give the same
  /// samples whatever other threads plan. Results still depend on the clock where a planner
  /// uses its whole time budget (RRTstar, BITstar, PRM, ...) or simplification is cut short.
  PathPlanner(const mapping::Environment& env, double mapResolution, std::uint64_t seed = 1);
  [[nodiscard]] PlanResult plan(const PlanRequest& request);

  /// Whether a body of @p radius at @p p is valid (inside the box, no collision).
  [[nodiscard]] bool valid(const Vec3& p, double radius);
  /// The next query is planned as query 0 of a new PathPlanner with @p seed would plan it
  /// (the body checker is kept: a server reuses one planner per thread and map).
  void reseed(std::uint64_t seed) {
    seed_ = seed;
    queries_ = 0;
  }
  /// Plans in @p env from now on (a new copy of a changing map), edges checked by its
  /// @p mapResolution (m); the query seeds go on where they were, so replanning never repeats
  /// an earlier query's samples.
  void setEnvironment(const mapping::Environment& env, double mapResolution);

 private:
  [[nodiscard]] std::uint32_t nextQuerySeed();
  /// The body checker for @p radius (made when the radius changes; FCL objects are per thread).
  [[nodiscard]] mapping::BodyChecker& checkerFor(double radius);

  const mapping::Environment* env_;
  double resolution_;
  std::uint64_t seed_;
  std::uint64_t queries_ = 0;
  std::unique_ptr<mapping::BodyChecker> checker_;
  double checkerRadius_ = -1.0;
};

/// A multi-query planner (keepsRoadmap(): PRM, PRMstar, LazyPRMstar) whose roadmap is kept
/// across queries: the first query grows it from nothing, later ones add their start and
/// goal and reuse (and grow) what is there. For one (map, body radius, planner, parameters).
/// Thread-safety rule: one thread at a time per Roadmap (the caller serialises); queries of
/// different roadmaps plan one at a time process-wide (these planners make RNGs as they go).
class Roadmap {
 public:
  /// @p env must outlive the roadmap. The OMPL objects are seeded from stream
  /// (seed, streams::kPlanner, 0), so the same seed and the same queries in the same order
  /// give the same roadmap, up to what the clock decides (PRM grows until a query is solved,
  /// watched by a second thread; PRMstar uses its whole budget). Throws std::invalid_argument
  /// for a planner that keeps no roadmap, an unknown parameter or a bad value.
  Roadmap(const mapping::Environment& env, double mapResolution, const std::string& planner, double bodyRadius,
          double resolutionFactor, const std::map<std::string, std::string>& params, std::uint64_t seed = 1);
  ~Roadmap();
  Roadmap(const Roadmap&) = delete;
  Roadmap& operator=(const Roadmap&) = delete;

  /// One query on the roadmap (validation, snapping within @p snapRadius m and statuses as
  /// PathPlanner::plan).
  [[nodiscard]] PlanResult plan(const Vec3& from, const Vec3& to, double timeBudget, bool simplify = true,
                                double snapRadius = 0.0);
  [[nodiscard]] std::size_t vertices() const;  ///< milestones in the roadmap
  [[nodiscard]] std::size_t edges() const;
  [[nodiscard]] std::size_t queries() const { return queries_; }  ///< queries planned (not refused)
  [[nodiscard]] const std::string& planner() const { return planner_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string planner_;
  std::size_t queries_ = 0;
};

}  // namespace vmcs::baselines
