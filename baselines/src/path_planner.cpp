#include "vmcs/baselines/path_planner.hpp"

#include "vmcs/mapping/body_check.hpp"

#include "ompl_support.hpp"

#include "vmcs/swarm/types.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace vmcs::baselines {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::vector<std::string> plannerNames() {
  return {"RRTConnect", "RRT", "RRTstar", "InformedRRTstar", "BITstar", "PRM", "PRMstar", "LazyPRMstar"};
}

nlohmann::json planResultJson(const PlanResult& r) {
  nlohmann::json wps = nlohmann::json::array();
  for (const auto& w : r.waypoints) wps.push_back({w.x(), w.y(), w.z()});
  nlohmann::json j{{"solved", r.solved},
                   {"status", r.status},
                   {"planning_time_s", r.planningTime},
                   {"simplification_time_s", r.simplificationTime},
                   {"path_length_m", r.length},
                   {"waypoints_m", wps}};
  if (r.snapAsked) {  // where the ends were moved to (null: planned from the point asked for)
    auto point = [](const std::optional<Vec3>& p) {
      return p ? nlohmann::json::array({p->x(), p->y(), p->z()}) : nlohmann::json(nullptr);
    };
    j["snapped_from_m"] = point(r.snappedFrom);
    j["snapped_to_m"] = point(r.snappedTo);
  }
  return j;
}

std::string endpointMessage(const mapping::Environment& env, const Vec3& p, double radius, const std::string& field,
                            const std::string& radiusField, double snap, const std::string& snapField) {
  const mapping::Aabb b = env.bounds();
  std::string out = field;
  out += ": expected a point inside the map ";
  out += mapping::formatPoint(b.min);
  out += " to ";
  out += mapping::formatPoint(b.max);
  out += " m, at least ";
  out += mapping::formatNumber(radius);
  out += " m (";
  out += radiusField;
  out += ") from obstacles; got ";
  out += p.allFinite() ? mapping::formatPoint(p) : std::string("a point that is not finite");
  out += ": ";
  out += mapping::describeBodyProblem(mapping::checkBody(env, p, radius), env, p, radius);
  if (snapField.empty() || !p.allFinite()) return out;
  if (snap > 0.0) {
    out += "; no valid point within ";
    out += mapping::formatNumber(snap);
    out += " m (";
    out += snapField;
    out += ")";
    return out;
  }
  constexpr double kOffer = 2.0;  // m searched for a point to offer
  if (const auto q = nearestValidPoint(env, p, radius, kOffer)) {
    // Rounded up to a step a user types, at least the distance (the lattice point is within it).
    const double d = std::ceil((*q - p).norm() * 100.0 - 1e-9) / 100.0;
    out += "; the nearest valid point is ";
    out += mapping::formatPoint(*q);
    out += ", ";
    out += mapping::formatNumber(d);
    out += " m away: ";
    out += snapField;
    out += " ";
    out += mapping::formatNumber(d);
    out += " plans from it";
  } else {
    out += "; no valid point within ";
    out += mapping::formatNumber(kOffer);
    out += " m";
  }
  return out;
}

bool solvesInParallel(const std::string& planner) { return planner == "RRTConnect"; }

bool keepsRoadmap(const std::string& planner) {
  return planner == "PRM" || planner == "PRMstar" || planner == "LazyPRMstar";
}

namespace detail {
ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "RRTConnect") return std::make_shared<og::RRTConnect>(si);
  if (name == "RRT") return std::make_shared<og::RRT>(si);
  if (name == "RRTstar") return std::make_shared<og::RRTstar>(si);
  if (name == "InformedRRTstar") return std::make_shared<og::InformedRRTstar>(si);
  if (name == "BITstar") return std::make_shared<og::BITstar>(si);
  if (name == "PRM") return std::make_shared<og::PRM>(si);
  if (name == "PRMstar") return std::make_shared<og::PRMstar>(si);
  if (name == "LazyPRMstar") return std::make_shared<og::LazyPRMstar>(si);
  std::string known;
  for (const auto& n : plannerNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("planner: expected one of " + known + ", got '" + name + "'");
}
Vec3 toVec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return {r->values[0], r->values[1], r->values[2]};
}

/// The bounds of an OMPL range suggestion "lo:step:hi" or "lo:hi" (nullopt for a list "0,1"
/// or anything else).
std::optional<std::pair<double, double>> suggestedBounds(const std::string& range) {
  const std::size_t first = range.find(':');
  if (first == std::string::npos) return std::nullopt;
  const std::size_t last = range.rfind(':');
  try {
    std::size_t used = 0;
    const std::string loText = range.substr(0, first), hiText = range.substr(last + 1);
    const double lo = std::stod(loText, &used);
    if (used != loText.size()) return std::nullopt;
    const double hi = std::stod(hiText, &used);
    if (used != hiText.size()) return std::nullopt;
    return std::pair{lo, hi};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// The domain a value must lie in, read from OMPL's range suggestion: its sign and, for a
/// fraction, its top. A suggestion's other bounds are a GUI's slider ends (RRTConnect's range
/// "0.:1.:10000.", PRM's max_nearest_neighbors "8:1000"), not limits of the parameter, so only
/// these are enforced: lower end 0 -> at least 0; lower end 1 or more -> at least 1 (a count or
/// factor that cannot be 0); a suggestion "lo:...:1" with lo >= 0 -> at most 1 (a fraction).
std::optional<std::pair<double, double>> enforcedDomain(const std::string& range) {
  const auto b = suggestedBounds(range);
  if (!b) return std::nullopt;
  const double inf = std::numeric_limits<double>::infinity();
  double lo = -inf, hi = inf;
  if (b->first >= 1.0)
    lo = 1.0;
  else if (b->first >= 0.0)
    lo = 0.0;
  if (b->first >= 0.0 && b->second == 1.0) hi = 1.0;
  return std::pair{lo, hi};
}

/// "a value >= 0", "a value in [0, 1]", ...
std::string describeDomain(const std::string& range) {
  const auto d = enforcedDomain(range);
  if (!d) return "in {" + range + "}";
  if (std::isinf(d->second)) return ">= " + mapping::formatNumber(d->first);
  return "in [" + mapping::formatNumber(d->first) + ", " + mapping::formatNumber(d->second) + "]";
}

/// Whether @p value lies in the domain OMPL's range suggestion @p range declares (a list
/// such as "0,1", or no suggestion: whatever OMPL itself read).
bool withinSuggestedRange(const std::string& value, const std::string& range) {
  const auto d = enforcedDomain(range);
  if (!d) return true;
  try {
    std::size_t used = 0;
    const double x = std::stod(value, &used);
    return used == value.size() && std::isfinite(x) && x >= d->first && x <= d->second;
  } catch (const std::exception&) {
    return false;
  }
}

/// Sets OMPL planner parameters by name; throws std::invalid_argument naming the one refused.
void setParams(ob::Planner& planner, const std::string& name, const std::map<std::string, std::string>& params) {
  for (const auto& [k, v] : params) {
    if (!planner.params().hasParam(k))
      throw std::invalid_argument("planner parameter '" + mapping::quoteValue(k) + "' is not one of " + name + "'s");
    bool ok = false;
    try {
      ok = planner.params().setParam(k, v);
    } catch (const std::exception&) {  // OMPL throws, not returns false, for a number it cannot read
      ok = false;
    }
    const std::string range = planner.params().getParam(k)->getRangeSuggestion();
    if (ok) ok = withinSuggestedRange(v, range);
    if (!ok) {
      throw std::invalid_argument("planner parameter '" + mapping::quoteValue(k) + "': expected a value " +
                                  (range.empty() ? std::string("OMPL accepts") : describeDomain(range)) + ", got '" +
                                  mapping::quoteValue(v) + "'");
    }
  }
}

/// The R^3 state space over the environment's box.
std::shared_ptr<ob::RealVectorStateSpace> boxSpace(const mapping::Aabb& b) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int k = 0; k < 3; ++k) {
    bounds.setLow(static_cast<unsigned>(k), b.min[k]);
    bounds.setHigh(static_cast<unsigned>(k), b.max[k]);
  }
  space->setBounds(bounds);
  return space;
}

/// Whether a body of @p radius at @p p is inside @p b and clear of obstacles (@p checker).
bool bodyValid(const mapping::Aabb& b, mapping::BodyChecker& checker, const Vec3& p, double radius) {
  const Vec3 r = Vec3::Constant(radius);
  if (!p.allFinite() || ((p - r).array() < b.min.array()).any() || ((p + r).array() > b.max.array()).any())
    return false;
  return !checker.collides(p);
}

/// Ends a solve or a simplification after @p iterations checks (0: never by count) or at
/// @p seconds from now, whichever comes first; clockCut() tells whether the clock did. Checked
/// from PRM's second thread too, hence the atomics.
class Budget {
 public:
  Budget(std::uint64_t iterations, double seconds)
      : iterations_(iterations),
        deadline_(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                         std::chrono::duration<double>(seconds))) {}
  [[nodiscard]] ob::PlannerTerminationCondition condition() {
    return ob::PlannerTerminationCondition([this] {
      if (ended_.load(std::memory_order_relaxed)) return true;
      if (iterations_ > 0 && checks_.fetch_add(1, std::memory_order_relaxed) + 1 > iterations_) {
        ended_.store(true, std::memory_order_relaxed);
        return true;
      }
      if (std::chrono::steady_clock::now() >= deadline_) {
        clockCut_.store(true, std::memory_order_relaxed);
        ended_.store(true, std::memory_order_relaxed);
        return true;
      }
      return false;
    });
  }
  [[nodiscard]] bool clockCut() const { return clockCut_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t checks() const { return std::min(checks_.load(std::memory_order_relaxed), iterations_); }

 private:
  std::uint64_t iterations_;
  std::chrono::steady_clock::time_point deadline_;
  std::atomic<std::uint64_t> checks_{0};
  std::atomic<bool> ended_{false}, clockCut_{false};
};

/// Solves the query set up in @p ss and fills @p out (status, times, path). Without an
/// iteration budget the clock alone ends solving, and simplifying gets what is left of it
/// (OMPL's own timed conditions); with one, each ends by its count or by the clock as a cap.
void solveInto(og::SimpleSetup& ss, double timeBudget, std::uint64_t iterationBudget, bool simplify, PlanResult& out) {
  ob::PlannerStatus st;
  if (iterationBudget == 0) {
    st = ss.solve(timeBudget);
  } else {
    Budget b(iterationBudget, timeBudget);
    st = ss.solve(b.condition());
    out.clockCut = b.clockCut();
    out.iterations = b.checks();
  }
  out.planningTime = ss.getLastPlanComputationTime();
  if (st != ob::PlannerStatus::EXACT_SOLUTION) {
    const bool byCount = iterationBudget > 0 && !out.clockCut;
    out.outcome = st == ob::PlannerStatus::APPROXIMATE_SOLUTION || st == ob::PlannerStatus::TIMEOUT
                      ? PlanStatus::NoSolution
                      : PlanStatus::Failed;
    out.status = st == ob::PlannerStatus::APPROXIMATE_SOLUTION || st == ob::PlannerStatus::TIMEOUT
                     ? (byCount ? "no solution within the iteration budget" : "no solution within the time budget")
                     : std::string("no solution (") + st.asString() + ")";
    return;
  }
  if (simplify) {
    if (iterationBudget == 0) {
      ss.simplifySolution(std::max(0.0, timeBudget - out.planningTime));
    } else {
      Budget b(iterationBudget, std::max(0.0, timeBudget - out.planningTime));
      ss.simplifySolution(b.condition());
      out.clockCut = out.clockCut || b.clockCut();
    }
    out.simplificationTime = ss.getLastSimplificationTime();
  }
  og::PathGeometric& path = ss.getSolutionPath();
  out.solved = true;
  out.outcome = PlanStatus::Solved;
  out.status = "solved";
  out.length = path.length();
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    out.waypoints.push_back(toVec(path.getState(static_cast<unsigned>(i))));
}

/// OMPL's seed generator is reseeded at most once per process without complaint; later
/// reseeds log an error that is intended here.
void reseedOmpl(std::uint32_t seed) {
  const ompl::msg::LogLevel level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  ompl::msg::setLogLevel(level);
}

/// A uniform sampler seeded from (query seed, k), never from OMPL's process-wide generator.
class StreamSeededSampler final : public ob::RealVectorStateSampler {
 public:
  StreamSeededSampler(const ob::StateSpace* space, std::uint32_t querySeed, std::uint64_t k)
      : ob::RealVectorStateSampler(space) {
    swarm::Rng rng = swarm::makeStream(querySeed, swarm::streams::kPlannerSampler, k);
    rng_.setLocalSeed(static_cast<std::uint32_t>(rng() % 0xFFFFFFFEULL) + 1U);
  }
};

/// OMPL seeds every RNG it makes from one process-wide generator, in the order they are
/// made. Each query reseeds that generator and makes and uses all of its OMPL objects under
/// this lock, so a query's random numbers depend only on its own seed, never on what other
/// threads plan (the price: queries in one process plan one at a time).
std::mutex& omplMutex() {
  static std::mutex m;
  return m;
}
/// nearestValidPoint with a checker for the body already made.
std::optional<Vec3> nearestValid(const mapping::Environment& env, mapping::BodyChecker& checker, const Vec3& p,
                                 double radius, double within) {
  const mapping::Aabb b = env.bounds();
  if (!p.allFinite() || !(within >= 0.0)) return std::nullopt;
  if (bodyValid(b, checker, p, radius)) return p;
  // A lattice around p at the map's resolution, at most about 300 000 points in the ball.
  const double res = env.resolution();
  double h = res > 0.0 ? res : within / 20.0;
  h = std::max(h, within / 40.0);
  if (!(h > 0.0)) return std::nullopt;
  const int n = static_cast<int>(std::ceil(within / h));
  const Vec3 r = Vec3::Constant(radius);
  std::vector<std::pair<double, Vec3>> candidates;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const Vec3 q = p + h * Vec3(i, j, k);
        const double d = (q - p).norm();
        if (d > within || ((q - r).array() < b.min.array()).any() || ((q + r).array() > b.max.array()).any()) continue;
        candidates.emplace_back(d, q);
      }
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& c) {
    if (a.first != c.first) return a.first < c.first;
    return std::lexicographical_compare(a.second.data(), a.second.data() + 3, c.second.data(), c.second.data() + 3);
  });
  // The clearance field (exact to about a cell) skips points that cannot fit before the
  // body checker decides.
  const double slack = 1.5 * std::max(res, 0.0);
  for (const auto& [d, q] : candidates)
    if (env.clearance(q) + slack >= radius && !checker.collides(q)) return q;
  return std::nullopt;
}

/// Where an end of a query is planned from: @p p when the body is valid there, else with
/// @p snap > 0 the nearest valid point within it (into @p snapped). Empty: refused.
std::optional<Vec3> endFor(const mapping::Environment& env, mapping::BodyChecker& checker, const Vec3& p, double radius,
                           double snap, std::optional<Vec3>& snapped) {
  if (!(snap > 0.0)) return bodyValid(env.bounds(), checker, p, radius) ? std::optional<Vec3>(p) : std::nullopt;
  auto q = nearestValid(env, checker, p, radius, snap);  // p itself when it is valid
  if (q && *q != p) snapped = q;
  return q;
}

}  // namespace detail

using namespace detail;

std::optional<Vec3> nearestValidPoint(const mapping::Environment& env, const Vec3& p, double radius, double within) {
  const auto checker = env.makeBodyChecker(radius);
  return detail::nearestValid(env, *checker, p, radius, within);
}

namespace {
/// OMPL's info and debug chatter is not ours to print (set once, before any OMPL object).
void quietOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); });
}
}  // namespace

void checkPlannerParams(const std::string& planner, const std::map<std::string, std::string>& params) {
  quietOmpl();
  const auto names = plannerNames();
  if (std::find(names.begin(), names.end(), planner) == names.end()) (void)makePlanner(planner, nullptr);  // throws
  // One planner of each kind over a unit box checks parameters for every request: made once,
  // under OMPL's process-wide lock (its RNGs draw seeds from the process-wide generator, which
  // queries reseed under that lock), then used under a lock of its own, so a request's check
  // never waits for another request's planning.
  struct Validator {
    std::mutex mutex;
    ob::PlannerPtr planner;
  };
  static std::mutex tableMutex;
  static std::map<std::string, std::unique_ptr<Validator>> table;  // one per name of plannerNames()
  Validator* v = nullptr;
  {
    const std::lock_guard<std::mutex> lock(tableMutex);
    std::unique_ptr<Validator>& slot = table[planner];
    if (!slot) {
      const std::lock_guard<std::mutex> ompl(omplMutex());
      mapping::Aabb unit;
      unit.max = Vec3::Ones();
      auto made = std::make_unique<Validator>();
      made->planner = makePlanner(planner, std::make_shared<ob::SpaceInformation>(boxSpace(unit)));
      slot = std::move(made);
    }
    v = slot.get();
  }
  const std::lock_guard<std::mutex> lock(v->mutex);
  setParams(*v->planner, planner, params);
}

PathPlanner::PathPlanner(const mapping::Environment& env, double mapResolution, std::uint64_t seed)
    : env_(&env), resolution_(mapResolution), seed_(seed) {
  quietOmpl();
}

std::uint32_t PathPlanner::nextQuerySeed() {
  swarm::Rng rng = swarm::makeStream(seed_, swarm::streams::kPlanner, queries_++);
  return static_cast<std::uint32_t>(rng() % 0xFFFFFFFEULL) + 1U;  // OMPL seeds are 32-bit and never 0
}

void PathPlanner::setEnvironment(const mapping::Environment& env, double mapResolution) {
  env_ = &env;
  resolution_ = mapResolution;
  checker_.reset();  // it checks against the previous world
  checkerRadius_ = -1.0;
}

mapping::BodyChecker& PathPlanner::checkerFor(double radius) {
  if (!checker_ || checkerRadius_ != radius) {
    checker_ = env_->makeBodyChecker(radius);
    checkerRadius_ = radius;
  }
  return *checker_;
}

bool PathPlanner::valid(const Vec3& p, double radius) {
  return bodyValid(env_->bounds(), checkerFor(radius), p, radius);
}

PlanResult PathPlanner::plan(const PlanRequest& q) {
  PlanResult out;
  if (!(q.timeBudget > 0.0) || !std::isfinite(q.timeBudget))
    throw std::invalid_argument("time: expected a budget > 0 s");
  mapping::BodyChecker& checker = checkerFor(q.bodyRadius);
  out.snapAsked = q.snapRadius > 0.0;
  const std::optional<Vec3> from = endFor(*env_, checker, q.from, q.bodyRadius, q.snapRadius, out.snappedFrom);
  if (!from) {
    out.outcome = PlanStatus::InvalidStart;
    out.status = "invalid start (outside the map or in collision)";
    return out;
  }
  const std::optional<Vec3> to = endFor(*env_, checker, q.to, q.bodyRadius, q.snapRadius, out.snappedTo);
  if (!to) {
    out.outcome = PlanStatus::InvalidGoal;
    out.status = "invalid goal (outside the map or in collision)";
    return out;
  }
  const std::uint32_t querySeed = nextQuerySeed();
  // Held while OMPL objects are made (they draw their seeds from the process-wide generator);
  // for planners whose solve() makes no RNG of its own it is released before solving.
  std::unique_lock<std::mutex> lock(omplMutex());
  reseedOmpl(querySeed);
  auto space = boxSpace(env_->bounds());
  og::SimpleSetup ss(space);
  const double radius = q.bodyRadius;
  ss.setStateValidityChecker([this, radius](const ob::State* s) { return valid(toVec(s), radius); });
  // Validity along edges every resolutionFactor x map resolution, as a fraction of the extent.
  ss.getSpaceInformation()->setStateValidityCheckingResolution(q.resolutionFactor * resolution_ /
                                                               space->getMaximumExtent());
  ob::ScopedState<> start(space), goal(space);
  for (int k = 0; k < 3; ++k) {
    start[static_cast<unsigned>(k)] = (*from)[k];
    goal[static_cast<unsigned>(k)] = (*to)[k];
  }
  ss.setStartAndGoalStates(start, goal);  // before setup(): OMPL 1.5 crashes on setup without a goal
  auto planner = makePlanner(q.planner, ss.getSpaceInformation());
  setParams(*planner, q.planner, q.params);
  ss.setPlanner(planner);
  ss.setup();
  if (solvesInParallel(q.planner)) {
    // RRTConnect makes one RNG after setup(): its state sampler, at the start of solve(). Made
    // here, under the lock, it gets the seed it would get there (so results are the same as
    // when the whole query held the lock); any sampler made later (a path repair during
    // simplification) is seeded from this query's own stream. Nothing left draws from the
    // process-wide generator, so solving and simplifying run beside other threads' queries.
    ob::StateSamplerPtr first = ss.getSpaceInformation()->allocStateSampler();
    auto made = std::make_shared<std::uint64_t>(0);
    space->setStateSamplerAllocator([first, made, querySeed](const ob::StateSpace* sp) -> ob::StateSamplerPtr {
      if ((*made)++ == 0) return first;
      return std::make_shared<StreamSeededSampler>(sp, querySeed, *made);
    });
    lock.unlock();
  }
  solveInto(ss, q.timeBudget, q.iterationBudget, q.simplify, out);
  return out;
}

struct Roadmap::Impl {
  const mapping::Environment* env;
  double radius;
  std::unique_ptr<mapping::BodyChecker> checker;
  std::shared_ptr<ob::RealVectorStateSpace> space;
  std::unique_ptr<og::SimpleSetup> ss;
  ob::PlannerPtr planner;

  [[nodiscard]] bool valid(const Vec3& p) const { return bodyValid(env->bounds(), *checker, p, radius); }
};

namespace {
/// OMPL's PRM with the query phase of a multi-query roadmap (Kavraki et al. 1996): a query
/// first connects its start and goal to the kept roadmap's nearest milestones (PRM's own
/// connection strategy and motion check) and searches the roadmap between them (PRM's own
/// A*), without adding the query's points to the roadmap; only when the roadmap does not
/// join them are they added as milestones and PRM::solve grows it, as it always does.
/// OMPL's solve() alone starts a second thread and grows the roadmap until that thread
/// sees the start and goal joined, even when they already are: 1.5-4 ms per later query on
/// forest.bt, most of it growth (tens of milestones) the answer did not need; and a kept
/// roadmap that kept every query's start and goal grew by two milestones (about 3 KB) per
/// query forever, which the service's soak saw as RSS growth.
class QueryPhasePrm final : public og::PRM {
 public:
  using og::PRM::PRM;
  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    if (milestoneCount() > 0 && startM_.empty() && goalM_.empty()) {
      checkValidity();
      if (dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get()) != nullptr) {
        const ob::State* st = pis_.nextStart();
        const ob::State* g = pis_.nextGoal();
        if (st != nullptr && g != nullptr) {
          if (ob::PathPtr sol = queryPhase(st, g)) {
            bestCost_ = sol->cost(opt_);
            ob::PlannerSolution psol(sol);
            psol.setPlannerName(getName());
            psol.setOptimized(opt_, bestCost_, true);
            pdef_->addSolutionPath(psol);
            return ob::PlannerStatus::EXACT_SOLUTION;
          }
        }
        // Not joined: PRM's solve() with these two as milestones (it takes no start or goal
        // twice: both were drawn from its input states already).
        if (st != nullptr) startM_.push_back(addMilestone(si_->cloneState(st)));
        if (g != nullptr) goalM_.push_back(addMilestone(si_->cloneState(g)));
      }
    }
    return og::PRM::solve(ptc);
  }

 private:
  /// The milestones the connection strategy offers @p s that a valid motion reaches, nearest
  /// first. @p s is a vertex of the graph only for the query (not in the neighbour structure
  /// or the components); it is the last vertex, so removing it renumbers nothing.
  std::vector<Vertex> reachable(const ob::State* s) {
    std::vector<Vertex> offered;
    {
      const std::lock_guard<std::mutex> lock(graphMutex_);
      const Vertex probe = boost::add_vertex(g_);
      stateProperty_[probe] = const_cast<ob::State*>(s);  // read only: the distance function
      try {
        offered = connectionStrategy_(probe);
      } catch (...) {
        boost::remove_vertex(probe, g_);  // never left behind holding a state PRM does not own
        throw;
      }
      boost::remove_vertex(probe, g_);
    }
    std::vector<Vertex> out;
    for (const Vertex n : offered)
      if (si_->checkMotion(s, stateProperty_[n])) out.push_back(n);
    return out;
  }

  /// start -> a milestone -> (the roadmap's A* path) -> a milestone -> goal, or null when no
  /// milestone reachable from the start shares a component with one reaching the goal.
  ob::PathPtr queryPhase(const ob::State* start, const ob::State* goal) {
    const std::vector<Vertex> from = reachable(start);
    if (from.empty()) return nullptr;
    const std::vector<Vertex> to = reachable(goal);
    for (const Vertex a : from) {
      for (const Vertex b : to) {
        if (!sameComponent(a, b)) continue;
        std::vector<const ob::State*> via{stateProperty_[a]};
        ob::PathPtr inner;  // owns the states of the roadmap's path while they are copied
        if (a != b) {
          inner = constructSolution(a, b);
          const auto& states = std::static_pointer_cast<og::PathGeometric>(inner)->getStates();
          via.assign(states.begin(), states.end());
        }
        via.push_back(goal);
        auto path = std::make_shared<og::PathGeometric>(si_, start);
        for (const ob::State* v : via)  // a query point that is a milestone is not repeated
          if (si_->distance(path->getStates().back(), v) > 0.0) path->append(v);
        if (path->getStateCount() < 2) path->append(goal);  // from == to: still a path of two
        return path;
      }
    }
    return nullptr;
  }
};
}  // namespace

Roadmap::Roadmap(const mapping::Environment& env, double mapResolution, const std::string& planner, double bodyRadius,
                 double resolutionFactor, const std::map<std::string, std::string>& params, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()), planner_(planner) {
  quietOmpl();
  if (!keepsRoadmap(planner))
    throw std::invalid_argument("planner: expected PRM, PRMstar or LazyPRMstar for a roadmap, got '" +
                                mapping::quoteValue(planner) + "'");
  Impl& m = *impl_;
  m.env = &env;
  m.radius = bodyRadius;
  m.checker = env.makeBodyChecker(bodyRadius);
  swarm::Rng rng = swarm::makeStream(seed, swarm::streams::kPlanner, 0);
  const std::lock_guard<std::mutex> lock(omplMutex());
  reseedOmpl(static_cast<std::uint32_t>(rng() % 0xFFFFFFFEULL) + 1U);
  m.space = boxSpace(env.bounds());
  m.ss = std::make_unique<og::SimpleSetup>(m.space);
  Impl* self = impl_.get();
  m.ss->setStateValidityChecker([self](const ob::State* s) { return self->valid(toVec(s)); });
  m.ss->getSpaceInformation()->setStateValidityCheckingResolution(resolutionFactor * mapResolution /
                                                                  m.space->getMaximumExtent());
  m.planner = planner == "PRM" ? std::make_shared<QueryPhasePrm>(m.ss->getSpaceInformation())
                               : makePlanner(planner, m.ss->getSpaceInformation());
  setParams(*m.planner, planner, params);
  m.ss->setPlanner(m.planner);
}

Roadmap::~Roadmap() {
  const std::lock_guard<std::mutex> lock(omplMutex());
  impl_.reset();
}

PlanResult Roadmap::plan(const Vec3& requestedFrom, const Vec3& requestedTo, double timeBudget, bool simplify,
                         double snapRadius) {
  PlanResult out;
  if (!(timeBudget > 0.0) || !std::isfinite(timeBudget)) throw std::invalid_argument("time: expected a budget > 0 s");
  Impl& m = *impl_;
  out.snapAsked = snapRadius > 0.0;
  const auto start0 = endFor(*m.env, *m.checker, requestedFrom, m.radius, snapRadius, out.snappedFrom);
  if (!start0) {
    out.outcome = PlanStatus::InvalidStart;
    out.status = "invalid start (outside the map or in collision)";
    return out;
  }
  const auto goal0 = endFor(*m.env, *m.checker, requestedTo, m.radius, snapRadius, out.snappedTo);
  if (!goal0) {
    out.outcome = PlanStatus::InvalidGoal;
    out.status = "invalid goal (outside the map or in collision)";
    return out;
  }
  const Vec3& from = *start0;
  const Vec3& to = *goal0;
  const std::lock_guard<std::mutex> lock(omplMutex());
  // The query goes, the roadmap stays (OMPL's multi-query use of PRM).
  if (queries_ > 0) m.planner->clearQuery();
  m.ss->getProblemDefinition()->clearSolutionPaths();
  ob::ScopedState<> start(m.space), goal(m.space);
  for (int k = 0; k < 3; ++k) {
    start[static_cast<unsigned>(k)] = from[k];
    goal[static_cast<unsigned>(k)] = to[k];
  }
  m.ss->setStartAndGoalStates(start, goal);  // before setup(): OMPL 1.5 crashes on setup without a goal
  m.ss->setup();
  ++queries_;
  solveInto(*m.ss, timeBudget, 0, simplify, out);
  return out;
}

std::size_t Roadmap::vertices() const {
  if (const auto* prm = dynamic_cast<const og::PRM*>(impl_->planner.get())) return prm->milestoneCount();
  if (const auto* lazy = dynamic_cast<const og::LazyPRM*>(impl_->planner.get())) return lazy->milestoneCount();
  return 0;
}

std::size_t Roadmap::edges() const {
  if (const auto* prm = dynamic_cast<const og::PRM*>(impl_->planner.get())) return prm->edgeCount();
  if (const auto* lazy = dynamic_cast<const og::LazyPRM*>(impl_->planner.get())) return lazy->edgeCount();
  return 0;
}

}  // namespace vmcs::baselines
