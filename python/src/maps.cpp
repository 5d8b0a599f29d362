// Maps (load, info, generate, queries), OMPL planning, and the potentials as pure functions.
#include "bindings.hpp"

#include "vmcs/baselines/path_planner.hpp"
#include "vmcs/baselines/plan_request.hpp"
#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/map_info.hpp"
#include "vmcs/swarm/operation.hpp"
#include "vmcs/swarm/potentials.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <octomap/OcTree.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <memory>

namespace vmcs::python {

namespace {

using swarm::Vec3;

/// A loaded OctoMap world (shared: plans and queries read it; it never changes).
struct PyMap {
  std::shared_ptr<const mapping::OccupancyWorld> world;
};

PyMap loadMap(const std::string& path, const std::string& unknown) {
  return PyMap{mapping::OccupancyWorld::load(path, mapping::parseUnknownPolicy(unknown))};
}

/// A map given as a Map or as a path.
PyMap mapOf(py::handle h) {
  if (py::isinstance<PyMap>(h)) return h.cast<PyMap>();
  if (py::isinstance<py::str>(h) || py::hasattr(h, "__fspath__"))
    return loadMap(py::str(py::module_::import("os").attr("fspath")(h)).cast<std::string>(), "occupied");
  throw py::type_error("map: expected a vmcs.Map or a path to a .bt/.ot file");
}

/// `vmcs plan --json`'s fields, the waypoints as an (n, 3) array.
py::dict planResult(const baselines::PlanResult& r, const baselines::PlanRequest& q) {
  py::dict d = toPython(baselines::planResultJson(r));
  d["planner"] = q.planner;
  d["time_budget_s"] = q.timeBudget;
  d["waypoints_m"] = pointsArray(r.waypoints.size(), [&](std::size_t i) -> const Vec3& { return r.waypoints[i]; });
  return d;
}

std::vector<swarm::WeightedPoint> weightedPoints(py::handle points, py::handle weights) {
  std::vector<swarm::WeightedPoint> out;
  const auto seq = py::reinterpret_borrow<py::sequence>(points);
  for (std::size_t k = 0; k < seq.size(); ++k) out.push_back({toVec3(seq[k], "points"), 1.0});
  if (!weights.is_none()) {
    const auto w = py::reinterpret_borrow<py::sequence>(weights);
    if (w.size() != out.size())
      throw py::value_error("weights: expected one per point (" + std::to_string(out.size()) + "), got " +
                            std::to_string(w.size()));
    for (std::size_t k = 0; k < out.size(); ++k) out[k].weight = w[k].cast<double>();
  }
  return out;
}

std::vector<Vec3> pointsOf(py::handle points, const char* what) {
  std::vector<Vec3> out;
  const auto seq = py::reinterpret_borrow<py::sequence>(points);
  for (std::size_t k = 0; k < seq.size(); ++k) out.push_back(toVec3(seq[k], what));
  return out;
}

}  // namespace

void bindMaps(py::module_& m) {
  py::class_<PyMap>(m, "Map", "An OctoMap world (.bt/.ot) as the simulator and planners see it; read only.")
      .def_property_readonly(
          "info", [](const PyMap& p) { return toPython(swarm::mapInfoJson(*p.world)); },
          "`vmcs map info --json`: file, resolution, bounds, occupied/free/unknown volume, grid.")
      .def_property_readonly(
          "resolution", [](const PyMap& p) { return p.world->resolution(); }, "Voxel edge, m.")
      .def_property_readonly(
          "bounds",
          [](const PyMap& p) {
            const mapping::Aabb b = p.world->bounds();
            return py::make_tuple(vec3Array(b.min), vec3Array(b.max));
          },
          "(min, max) corners of the flyable box, m (the map's frame).")
      .def(
          "is_free",
          [](const PyMap& p, py::handle point, double radius) {
            return p.world->isFree(toVec3(point, "point"), radius);
          },
          py::arg("point"), py::arg("radius") = 0.5, "Whether a sphere of `radius` (m) at `point` is free and inside.")
      .def(
          "clearance", [](const PyMap& p, py::handle point) { return p.world->clearance(toVec3(point, "point")); },
          py::arg("point"), "Distance to the nearest blocking cell surface, m (within one cell).")
      .def(
          "cast_ray",
          [](const PyMap& p, py::handle origin, py::handle direction, double maxRange) -> py::object {
            const auto hit = p.world->castRay(toVec3(origin, "origin"), toVec3(direction, "direction"), maxRange);
            if (!hit) return py::none();
            return py::make_tuple(vec3Array(hit->point), hit->range);
          },
          py::arg("origin"), py::arg("direction"), py::arg("max_range"),
          "The first blocking surface along the ray: (point, range in m), or None.")
      .def(
          "query",
          [](const PyMap& p, py::handle point, double radius) {
            if (!std::isfinite(radius) || !baselines::kBodyRadiusRange.contains(radius)) {
              std::string msg = "query: radius: expected a number in [";
              msg += mapping::formatNumber(baselines::kBodyRadiusRange.min);
              msg += ", ";
              msg += mapping::formatNumber(baselines::kBodyRadiusRange.max);
              msg += "] m, got ";
              msg += mapping::formatNumber(radius);
              throw py::value_error(msg);
            }
            return toPython(swarm::pointQueryJson(*p.world, toVec3(point, "point"), radius));
          },
          py::arg("point"), py::arg("radius") = 0.5,
          "`vmcs map query --json`: whether a body of radius (m) fits at point, the cell's state, its "
          "clearance and, if not, the problem and reason.")
      .def(
          "save", [](const PyMap& p, const std::string& path) { mapping::writeBinaryTree(p.world->tree(), path); },
          py::arg("path"), "Writes the map as an OctoMap binary .bt file (all or nothing).");

  m.def("load_map", &loadMap, py::arg("path"), py::arg("unknown") = "occupied",
        "Loads a .bt/.ot OctoMap; unknown: 'occupied' or 'free' (never-observed cells). Raises MapError.");
  m.def(
      "map_info", [](py::handle map) { return toPython(swarm::mapInfoJson(*mapOf(map).world)); }, py::arg("map"),
      "`vmcs map info --json` of a Map or a file.");
  m.def(
      "generate_map",
      [](const std::string& kind, py::handle seed, double density, py::handle size, double resolution,
         py::handle origin, double clearRadius, const std::optional<std::string>& output) {
        mapping::GeneratorOptions o;
        o.kind = mapping::parseWorldKind(kind);
        o.seed =
            static_cast<std::uint64_t>(intArg(seed, "generate_map", "seed", 0, std::numeric_limits<long long>::max()));
        o.density = density;
        o.size = toVec3(size, "size");
        o.origin = toVec3(origin, "origin");
        o.resolution = resolution;
        o.clearRadius = clearRadius;
        std::shared_ptr<octomap::OcTree> tree = mapping::generateWorld(o);
        if (output) mapping::writeBinaryTree(*tree, *output);
        return PyMap{std::make_shared<mapping::OccupancyWorld>(tree, mapping::UnknownPolicy::Occupied,
                                                               output ? *output : mapping::toString(o.kind))};
      },
      py::arg("kind"), py::arg("seed") = py::int_(1), py::arg("density") = 0.05,
      py::arg("size") = py::make_tuple(100, 100, 50), py::arg("resolution") = 0.5,
      py::arg("origin") = py::make_tuple(0, 0, 0), py::arg("clear_radius") = 12.0, py::arg("output") = std::nullopt,
      "A seeded cluttered world (`vmcs map generate`): kind forest | urban | boxes; output=: also write it as .bt.");
  m.def(
      "planner_names", [] { return baselines::plannerNames(); }, "The OMPL planners plan() accepts.");
  m.def(
      "plan",
      [](py::handle map, py::handle start, py::handle goal, const std::string& planner, py::handle time,
         py::handle radius, py::handle simplify, py::handle seed, const py::dict& params, py::handle resolutionFactor,
         py::handle iterationBudget, py::handle snap) {
        const PyMap pm = mapOf(map);
        // The keywords as the service's JSON fields, read by the one reader of plan requests
        // (baselines::readPlanFields): the same checks and messages, under Python's names.
        nlohmann::json j{{"planner", planner}};
        auto field = [&](const char* key, py::handle v) {
          if (!v.is_none()) j[key] = toJson(v);
        };
        field("time_s", time);
        field("radius_m", radius);
        field("simplify", simplify);
        field("resolution_factor", resolutionFactor);
        field("iteration_budget", iterationBudget);
        field("snap_m", snap);
        if (!params.empty()) j["params"] = toJson(params);
        baselines::PlanRequest q;
        try {
          q = baselines::readPlanFields(j);
        } catch (const baselines::FieldError& e) {
          throw py::value_error(e.messageAs({{"time_s", "time"}, {"radius_m", "radius"}}, "params."));
        }
        q.from = toVec3(start, "start");
        q.to = toVec3(goal, "goal");
        const auto s =
            static_cast<std::uint64_t>(intArg(seed, "plan", "seed", 0, std::numeric_limits<long long>::max()));
        baselines::PlanResult r;
        {
          py::gil_scoped_release release;
          baselines::PathPlanner p(*pm.world, pm.world->resolution(), s);
          r = p.plan(q);
        }
        if (r.outcome == baselines::PlanStatus::InvalidStart)
          throw py::value_error(
              baselines::endpointMessage(*pm.world, q.from, q.bodyRadius, "start", "radius", q.snapRadius, "snap_m"));
        if (r.outcome == baselines::PlanStatus::InvalidGoal)
          throw py::value_error(
              baselines::endpointMessage(*pm.world, q.to, q.bodyRadius, "goal", "radius", q.snapRadius, "snap_m"));
        return planResult(r, q);
      },
      py::arg("map"), py::arg("start"), py::arg("goal"), py::arg("planner") = "RRTConnect", py::arg("time") = 1.0,
      py::arg("radius") = 0.5, py::arg("simplify") = true, py::arg("seed") = py::int_(1),
      py::arg("params") = py::dict(), py::arg("resolution_factor") = 0.5, py::arg("iteration_budget") = py::none(),
      py::arg("snap_m") = py::none(),
      "One OMPL query: the fields of `vmcs plan --json` as a dict, waypoints_m an (n, 3) array (m). snap_m=R: a "
      "start or goal where the body does not fit moves to the nearest valid point within R m (snapped_from_m, "
      "snapped_to_m say where; None: it was used as given).");
}

void bindPotentials(py::module_& m) {
  py::module_ p = m.def_submodule("potentials",
                                  "The paper's potentials (eq. 1-8) as the C++ agent computes them: pure functions, "
                                  "bit-identical to the library's.");
  py::class_<swarm::PotentialOptions>(p, "Options", "PotentialOptions: ranges in m, gains dimensionless.")
      .def(py::init<>())
      .def_readwrite("collision_range", &swarm::PotentialOptions::collisionRange, "D_c, m")
      .def_readwrite("obstacle_range", &swarm::PotentialOptions::obstacleRange, "D_o, m (0: D_c)")
      .def_readwrite("mission_range", &swarm::PotentialOptions::missionRange, "D_m, m")
      .def_readwrite("comm_range", &swarm::PotentialOptions::commRange, "D_n, m")
      .def_readwrite("gain_collision", &swarm::PotentialOptions::gainCollision, "G_c")
      .def_readwrite("gain_mission", &swarm::PotentialOptions::gainMission, "G_m")
      .def_readwrite("gain_network", &swarm::PotentialOptions::gainNetwork, "G_n")
      .def_readwrite("capacity", &swarm::PotentialOptions::capacity, "C_max")
      .def_readwrite("threshold_fraction", &swarm::PotentialOptions::thresholdFraction, "C_thresh / C_max")
      .def_readwrite("station_exponent_cap", &swarm::PotentialOptions::stationExponentCap)
      .def_readwrite("collision_min_distance", &swarm::PotentialOptions::collisionMinDistance, "m");
  py::class_<swarm::VmcsOptions>(p, "VmcsOptions", "The VMCS scheme's options as a scenario runs them.")
      .def_readonly("potentials", &swarm::VmcsOptions::potentials)
      .def_property_readonly(
          "max_speed", [](const swarm::VmcsOptions& o) { return o.move.maxSpeed; }, "V_max, m/s")
      .def_property_readonly("deadband", [](const swarm::VmcsOptions& o) { return o.move.deadband; })
      .def_readonly("return_when_idle", &swarm::VmcsOptions::returnWhenIdle)
      .def_readonly("full_ignores_targets", &swarm::VmcsOptions::fullIgnoresTargets)
      .def_readonly("escape", &swarm::VmcsOptions::escape)
      .def_property_readonly("max_next_hops", [](const swarm::VmcsOptions& o) { return o.topology.maxNextHops; });
  p.def(
      "vmcs_options", [](const PyScenario& s) { return swarm::vmcsOptionsFor(s.scenario); }, py::arg("scenario"),
      "The VMCS options a scenario runs with (vmcsOptionsFor: D_n, C_max, V_max from the scenario).");
  p.def(
      "collision",
      [](py::handle self, py::handle points, py::handle weights, const swarm::PotentialOptions& o) {
        const auto pts = weightedPoints(points, weights);
        return vec3Array(swarm::collisionPotential(toVec3(self, "self"), pts, o));
      },
      py::arg("self"), py::arg("points"), py::arg("weights") = py::none(), py::arg("options"),
      "Eq. 4 over sensed obstacle points (each eq. 3 with range min(D_o, D_c)).");
  p.def(
      "collision_term",
      [](py::handle self, py::handle obstacle, const swarm::PotentialOptions& o) {
        return vec3Array(swarm::collisionTerm(toVec3(self, "self"), toVec3(obstacle, "obstacle"), o));
      },
      py::arg("self"), py::arg("obstacle"), py::arg("options"),
      "Eq. 3: one obstacle's (or UV's) repulsion, range D_c.");
  p.def(
      "mission_term",
      [](py::handle self, py::handle target, const swarm::PotentialOptions& o) {
        return vec3Array(swarm::missionTerm(toVec3(self, "self"), toVec3(target, "target"), o));
      },
      py::arg("self"), py::arg("target"), py::arg("options"), "Eq. 5: one target's attraction.");
  p.def(
      "station",
      [](py::handle self, py::handle station, double load, double capacity, const swarm::PotentialOptions& o) {
        return vec3Array(swarm::stationPotential(toVec3(self, "self"), toVec3(station, "station"), load, capacity, o));
      },
      py::arg("self"), py::arg("station"), py::arg("load"), py::arg("capacity"), py::arg("options"),
      "Eq. 6: the station's pull on a UV carrying `load` of `capacity`.");
  p.def(
      "network",
      [](py::handle self, py::handle hops, const swarm::PotentialOptions& o) {
        const std::vector<Vec3> h = pointsOf(hops, "hops");
        return vec3Array(swarm::networkPotential(toVec3(self, "self"), h, o));
      },
      py::arg("self"), py::arg("hops"), py::arg("options"), "Eq. 8: the pull of the next hops' positions.");
  p.def(
      "total",
      [](py::handle fc, py::handle fm, py::handle fn, const swarm::PotentialOptions& o) {
        swarm::PotentialSet f;
        f.collision = toVec3(fc, "collision");
        f.mission = toVec3(fm, "mission");
        f.network = toVec3(fn, "network");
        return vec3Array(swarm::totalPotential(f, o));
      },
      py::arg("collision"), py::arg("mission"), py::arg("network"), py::arg("options"),
      "Eq. 2: A = G_c F_c + G_m F_m + G_n F_n.");
  p.def(
      "move_velocity",
      [](py::handle a, double maxSpeed, double deadband) {
        return vec3Array(swarm::moveVelocity(toVec3(a, "a"), swarm::MoveOptions{maxSpeed, deadband}));
      },
      py::arg("a"), py::arg("max_speed"), py::arg("deadband") = 1e-9,
      "Eq. 1: the displacement D (m/s) for the APF sum A: the UV moves to P_i + tau * D.");
}

}  // namespace vmcs::python
