// Missions, the steppable simulator, observations, and controllers written in Python.
#include "bindings.hpp"

#include "vmcs/experiments/sweep.hpp"
#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/recording.hpp"
#include "vmcs/swarm/run_output.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/schemes.hpp"
#include "vmcs/swarm/simulator.hpp"

#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace vmcs::python {

namespace {

using swarm::Observation;
using swarm::Vec3;

/// One UV's observation as Python sees it, valid only while the decide() call it was made
/// for runs (it points into the simulator's buffers); afterwards every read raises.
/// Arrays are copies, made when read.
struct ObservationRef {
  const Observation* obs = nullptr;

  [[nodiscard]] const Observation& get() const {
    if (obs == nullptr)
      throw std::runtime_error(
          "observation used after its decide() returned: copy what you keep (obs.to_dict(), np.copy)");
    return *obs;
  }
};

py::dict observationDict(const Observation& o) {
  py::dict d;
  d["time"] = o.time;
  d["uv"] = o.self;
  d["position"] = vec3Array(o.position);
  d["load"] = o.load;
  d["capacity"] = o.capacity;
  d["gateway"] = vec3Array(o.gateway);
  d["gateway_linked"] = o.gatewayLinked;
  d["station"] = vec3Array(o.station);
  const swarm::NeighborView& nb = o.neighbors;
  d["neighbor_ids"] = valuesArray<std::int32_t>(nb.size(), [&](std::size_t k) { return nb[k].id; });
  d["neighbor_positions"] = pointsArray(nb.size(), [&](std::size_t k) -> const Vec3& { return nb[k].position; });
  d["neighbor_hop_counts"] = valuesArray<std::int32_t>(nb.size(), [&](std::size_t k) { return nb[k].hopCount; });
  py::list hops;
  for (std::size_t k = 0; k < nb.size(); ++k) {
    py::list h;
    for (const std::int32_t id : nb[k].nextHops.view()) h.append(id);
    hops.append(std::move(h));
  }
  d["neighbor_next_hops"] = std::move(hops);
  d["target_ids"] = valuesArray<std::int64_t>(o.targets.size(), [&](std::size_t k) { return o.targets[k].id; });
  d["target_positions"] =
      pointsArray(o.targets.size(), [&](std::size_t k) -> const Vec3& { return o.targets[k].position; });
  d["target_remaining"] = valuesArray<double>(o.targets.size(), [&](std::size_t k) { return o.targets[k].remaining; });
  d["obstacle_points"] =
      pointsArray(o.obstacles.size(), [&](std::size_t k) -> const Vec3& { return o.obstacles[k].position; });
  d["obstacle_weights"] = valuesArray<double>(o.obstacles.size(), [&](std::size_t k) { return o.obstacles[k].weight; });
  return d;
}

/// One line for a Python exception raised by @p where: "scheme 'x': UV 3: decide() raised KeyError: 'k'".
std::string oneLine(const py::error_already_set& e, const std::string& where) {
  std::string msg = py::str(e.value());
  for (char& c : msg)
    if (c == '\n') c = ' ';
  return where + " raised " + std::string(py::str(e.type().attr("__name__"))) + (msg.empty() ? "" : ": " + msg);
}

/// Facts of the mission a Python agent is made for (MissionInfo, and the scenario).
struct PyMissionInfo {
  int numUvs = 0;
  std::uint64_t seed = 0;
  double dt = 0.01;
  PyScenario scenario;
};

/// Time spent in Python decisions (wall clock; kept out of the summary, which must not depend on it).
struct DecisionStats {
  long long decisions = 0;  ///< agent decide() calls
  double seconds = 0.0;     ///< wall time of those calls, the observation objects and the conversions included
};

/// A scheme whose agents are Python objects: one per UV, made by calling @p agentClass
/// (uv, mission_info) at every reset; agent i's decide(observation_i) returns the displacement
/// D of eq. 1 (m/s: the UV moves to P_i + tau * D), so each agent sees its own observation only.
class PyAgentController final : public swarm::Controller {
 public:
  PyAgentController(py::object agentClass, std::string name, PyScenario scenario)
      : agentClass_(std::move(agentClass)), name_(std::move(name)), scenario_(std::move(scenario)) {}
  ~PyAgentController() override {
    // Members die after this body, without the GIL: drop every Python reference here.
    py::gil_scoped_acquire gil;
    agents_.clear();
    decide_.clear();
    broadcast_.clear();
    agentClass_ = py::object();
    scenario_ = PyScenario{};
  }

  void reset(const swarm::MissionInfo& info) override {
    py::gil_scoped_acquire gil;
    agents_.clear();
    decide_.clear();
    broadcast_.clear();
    PyMissionInfo mi{info.numUvs, info.seed, info.dt, scenario_};
    py::object pyInfo = py::cast(mi);
    for (int i = 0; i < info.numUvs; ++i) {
      py::object a;
      try {
        a = agentClass_(i, pyInfo);
      } catch (const py::error_already_set& e) {
        if (keepPythonErrors_) throw;
        throw std::runtime_error(oneLine(e, "scheme '" + name_ + "': making the agent of UV " + std::to_string(i)));
      }
      if (!py::hasattr(a, "decide"))
        throw py::type_error("scheme '" + name_ + "': its agents need a decide(observation) method");
      broadcast_.push_back(py::hasattr(a, "broadcast") ? a.attr("broadcast") : py::object());
      decide_.push_back(a.attr("decide"));
      agents_.push_back(std::move(a));
    }
  }

  void decide(const swarm::StepContext& ctx, std::span<swarm::Operation> ops) override {
    py::gil_scoped_acquire gil;
    const auto t0 = std::chrono::steady_clock::now();
    if (agents_.size() != ctx.observations.size())
      throw std::logic_error("scheme '" + name_ + "': decide() before reset()");
    for (std::size_t i = 0; i < ops.size(); ++i) {
      auto ref = std::make_unique<ObservationRef>(ObservationRef{&ctx.observations[i]});
      ObservationRef* raw = ref.get();
      py::object pyObs = py::cast(std::move(ref));
      py::object d;
      try {
        d = decide_[i](pyObs);
      } catch (const py::error_already_set& e) {
        raw->obs = nullptr;
        // From Python (Simulator, run_mission) the exception goes back as it was; in a sweep
        // it becomes the run's one-line error.
        if (keepPythonErrors_) throw;
        throw std::runtime_error(oneLine(e, "scheme '" + name_ + "': UV " + std::to_string(i) + ": decide()"));
      } catch (...) {
        raw->obs = nullptr;
        throw;
      }
      raw->obs = nullptr;  // an observation kept past its call raises instead of reading freed memory
      try {
        ops[i].velocity = toVec3(d, "");
      } catch (const py::value_error& e) {  // the message is built only when it is needed: not per decision
        throw py::value_error("scheme '" + name_ + "': decide() of UV " + std::to_string(i) + e.what());
      }
      ops[i].levels.clear();
    }
    stats_.decisions += static_cast<long long>(ops.size());
    stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  [[nodiscard]] swarm::TopologyState broadcastState(swarm::UvId id) const override {
    const auto i = static_cast<std::size_t>(id);
    if (i >= broadcast_.size() || !broadcast_[i]) return {};
    py::gil_scoped_acquire gil;
    const std::string where = "scheme '" + name_ + "': UV " + std::to_string(id) + ": broadcast()";
    py::object r;
    try {
      r = broadcast_[i]();
    } catch (const py::error_already_set& e) {
      if (keepPythonErrors_) throw;
      throw std::runtime_error(oneLine(e, where));
    }
    swarm::TopologyState st;
    if (r.is_none()) return st;
    const auto n = static_cast<long long>(agents_.size());
    try {
      const auto pair = r.cast<py::tuple>();
      if (pair.size() != 2) throw py::cast_error();
      st.nextHops.clear();
      for (const py::handle h : pair[0]) {
        const auto hop = h.cast<long long>();
        if (hop < swarm::kGatewayNode || hop >= n || hop == id)
          throw py::value_error(where + ": next hop: expected -1 (the gateway) or another UV's id in [0, " +
                                std::to_string(n - 1) + "], got " + std::to_string(hop));
        if (st.nextHops.size >= swarm::kMaxNextHopsCapacity)
          throw py::value_error(where + ": expected at most " + std::to_string(swarm::kMaxNextHopsCapacity) +
                                " next hops");
        st.nextHops.push(static_cast<std::int32_t>(hop));
      }
      const auto c = pair[1].cast<long long>();
      if (c < 0 || c > 1'000'000)
        throw py::value_error(where + ": hop count: expected an integer in [0, 1000000], got " + std::to_string(c));
      st.hopCount = static_cast<int>(c);
    } catch (const py::cast_error&) {
      throw py::value_error(where + ": expected (next_hops, hop_count) or None, got " + std::string(py::repr(r)));
    }
    return st;
  }

  [[nodiscard]] std::string name() const override { return name_; }
  /// Deterministic: the count of decisions (the time is in stats(), outside the summary).
  [[nodiscard]] std::vector<std::pair<std::string, long long>> counters() const override {
    return {{"python_decisions", stats_.decisions}};
  }
  [[nodiscard]] const DecisionStats& stats() const { return stats_; }
  /// Python exceptions of the agents propagate unchanged (else: one-line C++ errors).
  void keepPythonErrors(bool on) { keepPythonErrors_ = on; }

 private:
  bool keepPythonErrors_ = false;
  py::object agentClass_;
  std::string name_;
  PyScenario scenario_;
  std::vector<py::object> agents_, decide_, broadcast_;
  DecisionStats stats_;
};

/// The scheme of the multi-agent environment: each step's velocities come from outside
/// (Simulator.step(actions)), one row per UV.
class ExternalController final : public swarm::Controller {
 public:
  void reset(const swarm::MissionInfo& info) override {
    actions_.assign(static_cast<std::size_t>(info.numUvs), Vec3::Zero());
  }
  void decide(const swarm::StepContext& /*ctx*/, std::span<swarm::Operation> ops) override {
    for (std::size_t i = 0; i < ops.size(); ++i) {
      ops[i].velocity = actions_[i];
      ops[i].levels.clear();
    }
  }
  [[nodiscard]] std::string name() const override { return "external"; }
  std::vector<Vec3>& actions() { return actions_; }

 private:
  std::vector<Vec3> actions_;
};

/// The Python type name of @p cls (for scheme names).
std::string classNameOf(const py::handle& cls) {
  if (py::hasattr(cls, "name") && py::isinstance<py::str>(cls.attr("name")))
    return cls.attr("name").cast<std::string>();
  if (py::hasattr(cls, "__name__")) return cls.attr("__name__").cast<std::string>();
  return "python";
}

/// A Python callable kept by the C++ registry, which outlives the interpreter: it is released
/// with the GIL while Python runs, and left alone after Python has finalised.
std::shared_ptr<py::object> keepPython(py::object o) {
  return {new py::object(std::move(o)), [](py::object* p) {
            if (Py_IsInitialized() != 0) {
              py::gil_scoped_acquire gil;
              delete p;
            } else {
              (void)p->release();  // the interpreter is gone: nothing to decrement
              delete p;
            }
          }};
}

/// Adds a scheme whose agents are made by @p agentClass to the process-wide registry, so
/// runs, sweeps and recordings started from this process use it like any scheme.
void registerScheme(const std::string& name, const py::object& agentClass, const std::string& description) {
  // A scheme name is written into recordings, sweep rows, database columns and file names:
  // letters, digits, '_', '-' and '.', not starting with '.' or '-', at most 64 characters.
  const bool ok =
      !name.empty() && name.size() <= 64 && name.front() != '.' && name.front() != '-' &&
      name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") == std::string::npos;
  if (!ok)
    throw py::value_error(
        "register_scheme: name: expected letters, digits, '_', '-' and '.' (at most 64, not starting with '.' or "
        "'-'), got '" +
        mapping::quoteValue(name) + "'");
  if (!PyCallable_Check(agentClass.ptr()))
    throw py::type_error("register_scheme: agent: expected a class or callable (uv, mission_info) -> agent");
  swarm::SchemeRegistry& reg = swarm::SchemeRegistry::global();
  if (reg.contains(name))
    throw py::value_error("register_scheme: scheme '" + name + "' is registered already (" + reg.names() + ")");
  std::shared_ptr<py::object> cls = keepPython(agentClass);
  swarm::SchemeSpec spec;
  spec.name = name;
  spec.description = description.empty() ? "Python agents (" + classNameOf(agentClass) + ")" : description;
  spec.make = [cls, name](const swarm::Scenario& s, const mapping::Environment& /*env*/) {
    py::gil_scoped_acquire gil;
    return std::make_unique<PyAgentController>(*cls, name, PyScenario{s, "scenario"});
  };
  reg.add(std::move(spec));
}

py::object summaryOf(const swarm::Simulator& sim) { return toPython(swarm::summaryJson(sim.summary())); }

/// Refuses a call into the simulator while another is running on it (an agent, or another
/// thread while the GIL is released, calling reset() in the middle of a step).
class BusyGuard {
 public:
  explicit BusyGuard(bool& busy, const char* what) : busy_(busy) {
    if (busy_)
      throw std::runtime_error(std::string("Simulator.") + what +
                               "(): the simulator is running a step (called from an agent or another thread)");
    busy_ = true;
  }
  ~BusyGuard() { busy_ = false; }
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  bool& busy_;
};

/// Checks for Ctrl-C about every half second of a long run (the GIL is taken for the check).
void checkSignals(const swarm::Simulator& /*sim*/) {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

/// The steppable simulator: a Mission, remade by reset(). With a Python agent class or
/// external actions the controller is ours; else the scenario's scheme.
class PySim {
 public:
  PySim(const PyScenario& scenario, py::object agent, bool external)
      : base_(scenario), agent_(std::move(agent)), external_(external) {
    if (external_ && !agent_.is_none()) throw py::value_error("Simulator: give agent= or actions=True, not both");
    if (!agent_.is_none() && PyCallable_Check(agent_.ptr()) == 0)
      throw py::type_error(
          "Simulator: agent: expected a vmcs.Agent subclass (called as agent(uv, mission_info)), got " +
          std::string(py::repr(agent_)));
    reset(std::nullopt);
  }
  PySim(const PySim&) = delete;
  PySim& operator=(const PySim&) = delete;
  ~PySim() { mission_.reset(); }  // it may hold Python agents: dropped here, with the GIL held

  /// Builds the new mission first: if that throws, the previous one stays as it was.
  void reset(std::optional<std::uint64_t> seed) {
    const BusyGuard busy(busy_, "reset");
    swarm::Scenario s = env_ ? fittedScenario_ : base_.scenario;
    if (seed) s.seed = *seed;
    swarm::SchemeRegistry local;
    const swarm::SchemeRegistry* schemes = &swarm::SchemeRegistry::global();
    if (!agent_.is_none() || external_) {
      const std::string name = external_ ? "external" : classNameOf(agent_);
      s.scheme = name;
      try {
        s.validate();
      } catch (const std::invalid_argument& e) {
        throw swarm::ScenarioError(base_.origin + ": " + e.what());
      }
      swarm::SchemeSpec spec;
      spec.name = name;
      py::object cls = agent_;
      const std::string origin = base_.origin;
      const bool ext = external_;
      // The scenario the factory is given is the one being run (fitted to its map).
      spec.make = [cls, name, origin, ext](const swarm::Scenario& run,
                                           const mapping::Environment&) -> std::unique_ptr<swarm::Controller> {
        if (ext) return std::make_unique<ExternalController>();
        auto c = std::make_unique<PyAgentController>(cls, name, PyScenario{run, origin});
        c->keepPythonErrors(true);
        return c;
      };
      local.add(std::move(spec));
      schemes = &local;
    } else {
      swarm::validateScenario(s, base_.origin);
    }
    std::shared_ptr<const mapping::Environment> env = env_;
    swarm::Scenario fitted;
    if (!env) {
      env = swarm::loadEnvironment(s);  // with a map: fits the scenario to it (once)
      fitted = s;
    }
    auto mission = std::make_unique<swarm::Mission>(s, env, *schemes);
    auto* agents = dynamic_cast<PyAgentController*>(&mission->controller());
    if (agents != nullptr) agents->keepPythonErrors(true);
    mission_ = std::move(mission);  // the old mission (and its agents) go now
    pyController_ = agents;
    externalCtl_ = dynamic_cast<ExternalController*>(&mission_->controller());
    if (!env_) {
      env_ = std::move(env);
      fittedScenario_ = std::move(fitted);
    }
  }

  /// Steps @p steps steps (stops at the end); with external actions, @p actions first.
  bool step(const std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>>& actions,
            py::handle stepsArg) {
    const BusyGuard busy(busy_, "step");
    const long long steps = intArg(stepsArg, "step", "steps", 1, std::numeric_limits<int>::max());
    setActions(actions);
    swarm::Simulator& s = sim();
    for (long long k = 0; k < steps && !s.done(); ++k) s.step();
    return s.done();
  }
  void beginStep() {
    const BusyGuard busy(busy_, "begin_step");
    sim().beginStep();
  }
  bool finishStep(const std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>>& actions) {
    const BusyGuard busy(busy_, "finish_step");
    setActions(actions);
    sim().finishStep();
    return sim().done();
  }
  py::object run() {
    const BusyGuard busy(busy_, "run");
    if (external()) throw py::value_error("run: this simulator takes actions: call step(actions) instead");
    {
      py::gil_scoped_release release;
      sim().run(checkSignals, 0.5);
    }
    return summaryOf(sim());
  }

  swarm::Simulator& sim() { return mission_->simulator(); }
  [[nodiscard]] const swarm::Simulator& sim() const { return mission_->simulator(); }
  [[nodiscard]] bool external() const { return externalCtl_ != nullptr; }
  [[nodiscard]] const PyAgentController* agentController() const { return pyController_; }
  [[nodiscard]] const PyScenario& base() const { return base_; }

 private:
  void setActions(const std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>>& actions) {
    if (!external()) {
      if (actions) throw py::value_error("step: actions are for Simulator(..., actions=True)");
      return;
    }
    const auto n = static_cast<py::ssize_t>(sim().uvs().size());
    if (!actions)
      throw py::value_error("step: actions: expected an (" + std::to_string(n) + ", 3) array of velocities in m/s");
    const auto& a = *actions;
    if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != 3) {
      std::ostringstream m;  // (a chain of string + here trips a false -Wstringop-overflow in GCC 12's LTO)
      m << "step: actions: expected shape (" << n << ", 3), got (";
      for (py::ssize_t d = 0; d < a.ndim(); ++d) m << (d > 0 ? ", " : "") << a.shape(d);
      m << ")";
      throw py::value_error(m.str());
    }
    auto v = a.unchecked<2>();
    auto& out = externalCtl_->actions();
    for (py::ssize_t i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = Vec3(v(i, 0), v(i, 1), v(i, 2));
  }

  PyScenario base_;
  py::object agent_;
  bool external_ = false;
  bool busy_ = false;
  std::shared_ptr<const mapping::Environment> env_;
  swarm::Scenario fittedScenario_;
  std::unique_ptr<swarm::Mission> mission_;
  PyAgentController* pyController_ = nullptr;
  ExternalController* externalCtl_ = nullptr;
};

py::dict statsDict(const DecisionStats& s) {
  py::dict d;
  d["decisions"] = s.decisions;
  d["seconds"] = s.seconds;
  d["us_per_decision"] = s.decisions > 0 ? 1e6 * s.seconds / static_cast<double>(s.decisions) : 0.0;
  return d;
}

}  // namespace

void bindSimulation(py::module_& m) {
  py::class_<ObservationRef, std::unique_ptr<ObservationRef>>(
      m, "Observation",
      "What one UV knows when it decides (swarm::Observation). Valid only during the decide() call "
      "it is given to; arrays are copies made when read.")
      .def_property_readonly(
          "time", [](const ObservationRef& r) { return r.get().time; }, "Simulated time, s.")
      .def_property_readonly(
          "uv", [](const ObservationRef& r) { return r.get().self; }, "This UV's id.")
      .def_property_readonly(
          "position", [](const ObservationRef& r) { return vec3Array(r.get().position); },
          "Own position P_i, m (world frame), shape (3,).")
      .def_property_readonly(
          "load", [](const ObservationRef& r) { return r.get().load; }, "Own load C_i.")
      .def_property_readonly(
          "capacity", [](const ObservationRef& r) { return r.get().capacity; }, "C_max.")
      .def_property_readonly(
          "gateway", [](const ObservationRef& r) { return vec3Array(r.get().gateway); }, "Gateway position, m.")
      .def_property_readonly(
          "gateway_linked", [](const ObservationRef& r) { return r.get().gatewayLinked; },
          "Whether the gateway link is up apart from range (walls may block it).")
      .def_property_readonly(
          "station", [](const ObservationRef& r) { return vec3Array(r.get().station); }, "Station position, m.")
      .def_property_readonly(
          "neighbor_positions",
          [](const ObservationRef& r) {
            const swarm::NeighborView& nb = r.get().neighbors;
            return pointsArray(nb.size(), [&](std::size_t k) -> const Vec3& { return nb[k].position; });
          },
          "Positions of the UVs heard (within D_n), m, shape (k, 3).")
      .def_property_readonly(
          "neighbor_ids",
          [](const ObservationRef& r) {
            const swarm::NeighborView& nb = r.get().neighbors;
            return valuesArray<std::int32_t>(nb.size(), [&](std::size_t k) { return nb[k].id; });
          },
          "Ids of the UVs heard, shape (k,).")
      .def_property_readonly(
          "target_positions",
          [](const ObservationRef& r) {
            const auto& t = r.get().targets;
            return pointsArray(t.size(), [&](std::size_t k) -> const Vec3& { return t[k].position; });
          },
          "Positions of targets with remaining load, m, shape (m, 3).")
      .def_property_readonly(
          "target_remaining",
          [](const ObservationRef& r) {
            const auto& t = r.get().targets;
            return valuesArray<double>(t.size(), [&](std::size_t k) { return t[k].remaining; });
          },
          "Remaining load R_k of those targets, shape (m,).")
      .def_property_readonly(
          "obstacle_points",
          [](const ObservationRef& r) {
            const auto& o = r.get().obstacles;
            return pointsArray(o.size(), [&](std::size_t k) -> const Vec3& { return o[k].position; });
          },
          "Obstacle surface points sensed this step, m, shape (o, 3).")
      .def_property_readonly(
          "obstacle_weights",
          [](const ObservationRef& r) {
            const auto& o = r.get().obstacles;
            return valuesArray<double>(o.size(), [&](std::size_t k) { return o[k].weight; });
          },
          "Weights of those points in eq. 4, shape (o,).")
      .def(
          "to_dict", [](const ObservationRef& r) { return observationDict(r.get()); },
          "Everything as a dict of copies (neighbour hop counts and next-hop sets included), safe to keep.");

  py::class_<PyMissionInfo>(m, "MissionInfo", "Facts of a mission given to each Python agent when it is made.")
      .def_readonly("num_uvs", &PyMissionInfo::numUvs)
      .def_readonly("seed", &PyMissionInfo::seed, "The scenario seed: derive your random streams from (seed, uv).")
      .def_readonly("dt", &PyMissionInfo::dt, "Control step tau, s.")
      .def_readonly("scenario", &PyMissionInfo::scenario, "The scenario being run (a copy).");

  m.def("register_scheme", &registerScheme, py::arg("name"), py::arg("agent"), py::arg("description") = "",
        "Registers a scheme whose agents are made by agent(uv, mission_info); runs, sweeps and recordings "
        "started from this process then accept it as scenario 'scheme:' like any scheme.");
  m.def(
      "scheme_names", [] { return swarm::SchemeRegistry::global().names(); },
      "The registered schemes, comma-separated.");

  m.def(
      "run_mission",
      [](const PyScenario& p, const std::optional<std::string>& output, bool record, double recordRate) {
        swarm::validateScenario(p.scenario, p.origin);
        const swarm::Scenario scenario = p.scenario;  // before the GIL goes: p may change meanwhile
        py::gil_scoped_release release;               // Python schemes take it back for each decision
        swarm::Mission mission(scenario);
        if (auto* agents = dynamic_cast<PyAgentController*>(&mission.controller())) agents->keepPythonErrors(true);
        std::unique_ptr<swarm::RunFolder> folder;
        if (output) {
          folder = std::make_unique<swarm::RunFolder>(*output, mission.simulator(), mission.environment(),
                                                      record ? std::optional<double>(recordRate) : std::nullopt,
                                                      "record_rate");
        } else if (record) {
          throw py::value_error("run_mission: record=True needs output= (the folder the recording goes to)");
        }
        mission.simulator().run(checkSignals, 0.5);
        if (folder) folder->commit();
        const nlohmann::json j = swarm::summaryJson(mission.simulator().summary());
        py::gil_scoped_acquire gil;
        return toPython(j);
      },
      py::arg("scenario"), py::arg("output") = std::nullopt, py::arg("record") = false, py::arg("record_rate") = 10.0,
      "Runs one mission to its end and returns summary.json as a dict. output=: also write the run folder "
      "(`vmcs run -o`); record=True: with a recording for `vmcs render` / `vmcs replay`.");

  m.def(
      "sweep",
      [](const std::string& experiment, const std::string& output, py::handle threadsArg, bool resume) {
        const int threads = static_cast<int>(intArg(threadsArg, "sweep", "threads", 1, 4096));
        const experiments::Experiment e = experiments::loadExperiment(experiment);
        experiments::SweepOptions o;
        o.threads = threads;
        o.resume = resume;
        experiments::SweepReport r;
        {
          py::gil_scoped_release release;
          r = experiments::runSweep(e, output, o);
        }
        py::dict d;
        d["ran"] = r.ran;
        d["failed"] = r.failed;
        d["failed_runs"] = r.failedRuns;
        d["first_error"] = r.firstError;
        return d;
      },
      py::arg("experiment"), py::arg("output"), py::arg("threads") = py::int_(1), py::arg("resume") = false,
      "Runs an experiment file (`vmcs sweep`) into a JSON-lines file; schemes registered from Python run too. "
      "Returns {ran, failed, failed_runs, first_error}.");

  py::class_<PySim>(m, "Simulator",
                    "A mission stepped from Python. State arrays are copies, taken when read (index = UV id).")
      .def(py::init([](const PyScenario& s, py::object agent, bool actions) {
             return std::make_unique<PySim>(s, std::move(agent), actions);
           }),
           py::arg("scenario"), py::arg("agent") = py::none(), py::arg("actions") = false,
           "agent=: a Python agent class (one instance per UV) instead of the scenario's scheme; "
           "actions=True: velocities come from step(actions).")
      .def(
          "reset",
          [](PySim& s, py::handle seed) {
            if (seed.is_none()) return s.reset(std::nullopt);
            s.reset(
                static_cast<std::uint64_t>(intArg(seed, "reset", "seed", 0, std::numeric_limits<long long>::max())));
          },
          py::arg("seed") = py::none(), "Starts the mission again (with this seed, else the scenario's).")
      .def("step", &PySim::step, py::arg("actions") = std::nullopt, py::arg("steps") = py::int_(1),
           "Advances `steps` steps of tau (stops early at the end); returns done. With actions=True, "
           "`actions` is an (N, 3) array of displacements D (m/s) for every step of this call.")
      .def("begin_step", &PySim::beginStep,
           "The first half of a step: targets due spawn and every UV observes, so observation(i), hop_counts, "
           "links and gateway_links are the state the next decision is made on (the environment uses it).")
      .def("finish_step", &PySim::finishStep, py::arg("actions") = std::nullopt,
           "The rest of the step begun by begin_step() (decide, move, load transfer, metrics); returns done.")
      .def("run", &PySim::run, "Steps to the end (Ctrl-C stops it); returns the summary.")
      .def_property_readonly("done", [](const PySim& s) { return s.sim().done(); })
      .def_property_readonly(
          "time", [](const PySim& s) { return s.sim().time(); }, "Simulated time, s.")
      .def_property_readonly("steps", [](const PySim& s) { return s.sim().stepIndex(); })
      .def_property_readonly(
          "dt", [](const PySim& s) { return s.sim().scenario().time.dt; }, "tau, s.")
      .def_property_readonly("num_uvs", [](const PySim& s) { return s.sim().uvs().size(); })
      .def_property_readonly(
          "scenario",
          [](const PySim& s) {
            return PyScenario{s.sim().scenario(), s.base().origin};
          },
          "The scenario as run (with a map: fitted to it).")
      .def_property_readonly(
          "positions",
          [](const PySim& s) {
            const auto& u = s.sim().uvs();
            return pointsArray(u.size(), [&](std::size_t i) -> const Vec3& { return u[i].position; });
          },
          "UV positions, m, shape (N, 3).")
      .def_property_readonly(
          "velocities",
          [](const PySim& s) {
            const auto& u = s.sim().uvs();
            return pointsArray(u.size(), [&](std::size_t i) -> const Vec3& { return u[i].velocity; });
          },
          "Velocities applied in the last step, m/s, shape (N, 3).")
      .def_property_readonly(
          "loads",
          [](const PySim& s) {
            const auto& u = s.sim().uvs();
            return valuesArray<double>(u.size(), [&](std::size_t i) { return u[i].load; });
          },
          "Loads C_i, shape (N,).")
      .def_property_readonly(
          "delivered",
          [](const PySim& s) {
            const auto& u = s.sim().uvs();
            return valuesArray<double>(u.size(), [&](std::size_t i) { return u[i].delivered; });
          },
          "Load each UV has unloaded at the station so far, shape (N,).")
      .def_property_readonly(
          "hop_counts",
          [](const PySim& s) {
            const auto& h = s.sim().trueHops();
            return valuesArray<std::int32_t>(h.size(), [&](std::size_t i) { return h[i]; });
          },
          "Real hop count to the gateway over the current links (-1: no route), shape (N,).")
      .def_property_readonly(
          "believed_hops",
          [](const PySim& s) {
            const auto& b = s.sim().broadcasts();
            return valuesArray<std::int32_t>(b.size(), [&](std::size_t i) { return b[i].hopCount; });
          },
          "The hop count c each UV broadcast (Algorithm 1), shape (N,).")
      .def_property_readonly(
          "links",
          [](const PySim& s) {
            const auto& obs = s.sim().observations();
            std::vector<std::pair<int, int>> pairs;
            for (std::size_t i = 0; i < obs.size(); ++i) {
              const swarm::NeighborView& nb = obs[i].neighbors;
              for (std::size_t k = 0; k < nb.size(); ++k) {
                const auto j = static_cast<std::size_t>(nb[k].id);
                // Both ends heard (with faults a broadcast may be lost one way).
                if (j > i && obs[j].neighbors.find(static_cast<std::int32_t>(i)) != nullptr)
                  pairs.emplace_back(static_cast<int>(i), nb[k].id);
              }
            }
            py::array_t<std::int32_t> a({static_cast<py::ssize_t>(pairs.size()), static_cast<py::ssize_t>(2)});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t k = 0; k < pairs.size(); ++k) {
              w(static_cast<py::ssize_t>(k), 0) = pairs[k].first;
              w(static_cast<py::ssize_t>(k), 1) = pairs[k].second;
            }
            return a;
          },
          "UV pairs (i < j) that heard each other when they last observed, shape (E, 2) (empty before the first step).")
      .def_property_readonly(
          "gateway_links",
          [](const PySim& s) {
            const swarm::Simulator& sim = s.sim();
            const auto& obs = sim.observations();
            const auto& uvs = sim.uvs();
            const auto& failed = sim.failed();
            const double r2 = sim.scenario().network.commRange * sim.scenario().network.commRange;
            // The simulator's rule for a direct gateway link: true position in range, the link
            // not blocked (network.link_model), the UV not failed.
            return valuesArray<bool>(obs.size(), [&](std::size_t i) {
              return obs[i].gatewayLinked && (uvs[i].position - sim.gateway()).squaredNorm() < r2 &&
                     (failed.empty() || failed[i] == 0);
            });
          },
          "Per UV: linked to the gateway directly (in range, not blocked, not failed), shape (N,); empty before the "
          "first step.")
      .def_property_readonly(
          "colliding",
          [](const PySim& s) {
            const auto& c = s.sim().colliding();
            return valuesArray<bool>(c.size(), [&](std::size_t i) { return c[i]; });
          },
          "Per UV: its body collides with an obstacle now, shape (N,).")
      .def_property_readonly(
          "in_contact",
          [](const PySim& s) {
            const auto& c = s.sim().inContact();
            return valuesArray<bool>(c.size(), [&](std::size_t i) { return c[i]; });
          },
          "Per UV: its body overlaps another UV's now, shape (N,).")
      .def_property_readonly(
          "failed",
          [](const PySim& s) {
            const auto& f = s.sim().failed();
            const std::size_t n = s.sim().uvs().size();
            return valuesArray<bool>(n, [&](std::size_t i) { return !f.empty() && f[i] != 0; });
          },
          "Per UV: it has failed (faults), shape (N,).")
      .def_property_readonly(
          "targets",
          [](const PySim& s) {
            const auto& t = s.sim().targets();
            py::dict d;
            d["ids"] = valuesArray<std::int64_t>(t.size(), [&](std::size_t k) { return t[k].id; });
            d["positions"] = pointsArray(t.size(), [&](std::size_t k) -> const Vec3& { return t[k].position; });
            d["remaining"] = valuesArray<double>(t.size(), [&](std::size_t k) { return t[k].remaining; });
            d["initial"] = valuesArray<double>(t.size(), [&](std::size_t k) { return t[k].initialLoad; });
            return d;
          },
          "Every target spawned so far: ids, positions (m), remaining and initial load.")
      .def_property_readonly("gateway", [](const PySim& s) { return vec3Array(s.sim().gateway()); })
      .def_property_readonly("station", [](const PySim& s) { return vec3Array(s.sim().station()); })
      .def(
          "observation",
          [](const PySim& s, py::handle uvArg) {
            const auto& obs = s.sim().observations();
            if (s.sim().stepIndex() == 0 && !s.sim().stepBegun())
              throw std::runtime_error("observation: no UV has observed yet: call step() or begin_step() first");
            long long uv = -1;
            try {
              uv = intArg(uvArg, "observation", "uv", 0, static_cast<long long>(obs.size()) - 1);
            } catch (const py::value_error& e) {
              throw py::index_error(e.what());
            }
            return observationDict(obs[static_cast<std::size_t>(uv)]);
          },
          py::arg("uv"), "What UV `uv` observed in the last step, as a dict of copies (Observation.to_dict()).")
      .def(
          "ledger",
          [](const PySim& s) {
            const swarm::LoadLedger l = s.sim().ledger();
            py::dict d;
            d["spawned"] = l.spawned;
            d["remaining"] = l.remaining;
            d["carried"] = l.carried;
            d["delivered"] = l.delivered;
            d["lost"] = l.lost;
            return d;
          },
          "Where all load is now.")
      .def(
          "summary", [](const PySim& s) { return summaryOf(s.sim()); }, "summary.json so far, as a dict.")
      .def_property_readonly(
          "decision_stats",
          [](const PySim& s) -> py::object {
            if (s.agentController() == nullptr) return py::none();
            return statsDict(s.agentController()->stats());
          },
          "With Python agents: {decisions, seconds, us_per_decision} since the last reset (wall time of the "
          "Python calls, observation objects and conversions included); else None.");
}

}  // namespace vmcs::python
