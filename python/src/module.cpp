// The `vmcs._vmcs` extension module: the library's scenarios, missions, simulator, maps,
// planners and potentials for Python (the `vmcs` package wraps it: python/vmcs/__init__.py).
#include "bindings.hpp"

#include "vmcs/baselines/registry.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/recording.hpp"
#include "vmcs/swarm/run_output.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/schemes.hpp"
#include "vmcs/swarm/settings.hpp"

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <map>
#include <optional>

namespace vmcs::python {

nlohmann::json toJson(py::handle v) {
  py::object plain = py::reinterpret_borrow<py::object>(v);
  if (py::hasattr(plain, "tolist") && !py::isinstance<py::str>(plain)) plain = plain.attr("tolist")();  // numpy
  std::string text;
  try {
    text = py::module_::import("json").attr("dumps")(plain, py::arg("allow_nan") = false).cast<std::string>();
  } catch (py::error_already_set& e) {
    const bool nan = e.matches(PyExc_ValueError);
    throw py::value_error(std::string(nan ? "expected finite numbers"
                                          : "expected numbers, strings, booleans, lists "
                                            "or dicts") +
                          ", got " + mapping::quoteValue(std::string(py::repr(v)), 80));
  }
  return nlohmann::json::parse(text);
}

long long intArg(py::handle v, const char* fn, const char* name, long long lo, long long hi) {
  const std::string where = std::string(fn) + ": " + name + ": expected an integer";
  const std::string range = " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!PyLong_Check(v.ptr()) || PyBool_Check(v.ptr()))
    throw py::type_error(where + range + ", got " + mapping::quoteValue(std::string(py::repr(v)), 80));
  int overflow = 0;
  const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
  if (overflow != 0 || x < lo || x > hi)
    throw py::value_error(where + range + ", got " + mapping::quoteValue(std::string(py::repr(v)), 80));
  return x;
}

swarm::Vec3 toVec3(py::handle h, const char* what) {
  if (!py::isinstance<py::sequence>(h) || py::isinstance<py::str>(h))
    throw py::value_error(std::string(what) + ": expected a sequence of 3 numbers (x, y, z), got " +
                          std::string(py::str(py::type::handle_of(h).attr("__name__"))));
  const auto seq = py::reinterpret_borrow<py::sequence>(h);
  if (seq.size() != 3)
    throw py::value_error(std::string(what) + ": expected 3 numbers (x, y, z), got " + std::to_string(seq.size()));
  swarm::Vec3 v;
  for (std::size_t k = 0; k < 3; ++k) {
    const py::object e = seq[k];
    try {
      v[static_cast<Eigen::Index>(k)] = e.cast<double>();
    } catch (const py::cast_error&) {
      throw py::value_error(std::string(what) + ": expected 3 numbers (x, y, z), got a " +
                            std::string(py::str(py::type::handle_of(e).attr("__name__"))) + " at index " +
                            std::to_string(k));
    }
  }
  return v;
}

py::array_t<double> vec3Array(const swarm::Vec3& v) {
  py::array_t<double> a(3);
  auto m = a.mutable_unchecked<1>();
  m(0) = v.x();
  m(1) = v.y();
  m(2) = v.z();
  return a;
}

py::object toPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(toPython(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = toPython(it.value());
      return d;
    }
    default:
      return py::none();
  }
}

namespace {

using swarm::Setting;
using swarm::SettingKind;

py::list pointList(const swarm::Vec3& v) {
  py::list l;
  l.append(v.x());
  l.append(v.y());
  l.append(v.z());
  return l;
}

/// The current value of @p s as a plain Python value (numbers, str, lists, dict, None).
py::object settingValue(const Setting& s) {
  return std::visit(
      [&](const auto& t) -> py::object {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, swarm::ChoiceBinding>) {
          return py::str(t.get());
        } else {
          const auto& v = *t;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, double>) {
            return py::float_(v);
          } else if constexpr (std::is_same_v<V, int> || std::is_same_v<V, std::uint64_t>) {
            return py::int_(v);
          } else if constexpr (std::is_same_v<V, bool>) {
            return py::bool_(v);
          } else if constexpr (std::is_same_v<V, std::string>) {
            if (s.nullable && v.empty()) return py::none();
            return py::str(v);
          } else if constexpr (std::is_same_v<V, swarm::Vec3>) {
            return pointList(v);
          } else if constexpr (std::is_same_v<V, std::optional<swarm::Vec3>>) {
            if (!v) return py::none();
            return pointList(*v);
          } else if constexpr (std::is_same_v<V, std::optional<mapping::Aabb>>) {
            if (!v) return py::none();
            py::list l;
            l.append(pointList(v->min));
            l.append(pointList(v->max));
            return l;
          } else if constexpr (std::is_same_v<V, std::vector<std::string>>) {
            py::list l;
            for (const auto& e : v) l.append(e);
            return l;
          } else {
            py::dict d;
            for (const auto& [k, e] : v) d[py::str(k)] = e;
            return d;
          }
        }
      },
      s.target);
}

/// The YAML text a scenario file would give for the Python value @p v of setting @p s:
/// JSON (a subset of YAML) for numbers, strings, lists and mappings; None for the setting's
/// "unset" word (or `~`), +inf for its infinity word.
std::string yamlFor(const Setting& s, py::handle v) {
  if (v.is_none()) {
    if (s.kind == SettingKind::OptionalPoint || s.kind == SettingKind::OptionalBox) return s.word;
    return "~";
  }
  if (py::isinstance<py::float_>(v) && std::isinf(v.cast<double>()) && v.cast<double>() > 0 && !s.word.empty())
    return s.word;
  py::object plain = py::reinterpret_borrow<py::object>(v);
  if (py::hasattr(plain, "tolist") && !py::isinstance<py::str>(plain)) plain = plain.attr("tolist")();  // numpy
  try {
    return py::module_::import("json").attr("dumps")(plain).cast<std::string>();
  } catch (const py::error_already_set&) {
    throw swarm::ScenarioError("scenario: " + s.key + ": expected a number, string, boolean, list or mapping, got " +
                               std::string(py::repr(v)));
  }
}

const Setting& settingOf(const swarm::SettingList& l, const std::string& key, const std::string& origin) {
  const Setting* s = l.find(key);
  if (s == nullptr)
    throw swarm::ScenarioError(origin + ": " + key + ": unknown key (docs/scenario-reference.md lists the keys)");
  return *s;
}

}  // namespace

void bindScenario(py::module_& m) {
  py::class_<PyScenario>(m, "Scenario", "A mission scenario: every field of a scenario file (see keys()).")
      .def(py::init([] {
             return PyScenario{swarm::parseScenario("", "default scenario"), "default scenario"};
           }),
           "The default scenario (`vmcs scenario` prints it).")
      .def_static(
          "load",
          [](const std::string& path) {
            PyScenario p{swarm::readScenarioFile(path), path};
            swarm::validateScenario(p.scenario, path);
            return p;
          },
          py::arg("path"),
          "Reads a scenario YAML file (a relative world.map is relative to the file) and validates it; "
          "raises ScenarioError with the CLI's message for a bad file.")
      .def_static(
          "from_yaml",
          [](const std::string& text, const std::string& origin) {
            PyScenario p{swarm::Scenario{}, origin};
            swarm::readScenarioOver(p.scenario, text, origin);
            swarm::validateScenario(p.scenario, origin);
            return p;
          },
          py::arg("text"), py::arg("origin") = "<string>",
          "Reads scenario YAML text over the defaults and validates it; @origin names it in errors.")
      .def(
          "get",
          [](PyScenario& p, const std::string& key) {
            const swarm::SettingList l = swarm::scenarioSettings(p.scenario);
            return settingValue(settingOf(l, key, p.origin));
          },
          py::arg("key"), "The value of a dotted key ('uvs.count'): float, int, bool, str, list, dict or None.")
      .def(
          "set",
          [](PyScenario& p, const std::string& key, py::handle value) {
            const swarm::SettingList l = swarm::scenarioSettings(p.scenario);
            const std::string text = yamlFor(settingOf(l, key, p.origin), value);
            swarm::setScenarioKey(p.scenario, key, text, p.origin);
          },
          py::arg("key"), py::arg("value"),
          "Sets a dotted key; the value is checked as a scenario file's would be (ScenarioError names the key). "
          "None stands for the key's 'unset' word, math.inf for its 'unlimited' word.")
      .def(
          "keys",
          [](PyScenario& p) {
            py::list out;
            const swarm::SettingList l = swarm::scenarioSettings(p.scenario);  // owns the rows
            for (const Setting& s : l.rows()) out.append(s.key);
            return out;
          },
          "Every dotted key, in the order of a scenario file.")
      .def(
          "settings",
          [](PyScenario& p) {
            py::list out;
            const swarm::SettingList l = swarm::scenarioSettings(p.scenario);  // owns the rows
            for (const Setting& s : l.rows()) {
              py::dict d;
              d["key"] = s.key;
              d["type"] = swarm::settingTypeName(s);  // the reference's words
              d["unit"] = s.unit;
              d["doc"] = s.doc;
              d["value"] = settingValue(s);
              if (s.kind == SettingKind::Real || s.kind == SettingKind::Integer || s.kind == SettingKind::Point)
                d["allowed"] = s.range.expected(s.kind == SettingKind::Integer);
              if (!s.choices.empty()) d["choices"] = s.choices;
              out.append(std::move(d));
            }
            return out;
          },
          "Every setting with its type, unit, doc line, allowed values and current value.")
      .def(
          "validate", [](const PyScenario& p) { swarm::validateScenario(p.scenario, p.origin); },
          "Checks the rules between fields and the scheme, as `vmcs run` does; raises ScenarioError.")
      .def(
          "to_yaml", [](const PyScenario& p) { return swarm::dumpScenario(p.scenario); },
          "The scenario as YAML, every field with its unit (what `vmcs scenario` prints).")
      .def(
          "copy", [](const PyScenario& p) { return p; }, "An independent copy.")
      .def_readwrite("origin", &PyScenario::origin, "The name error messages give the scenario (its file).")
      .def("__copy__", [](const PyScenario& p) { return p; })
      .def("__deepcopy__", [](const PyScenario& p, py::handle) { return p; });
}

}  // namespace vmcs::python

PYBIND11_MODULE(_vmcs, m) {
  namespace py = pybind11;
  m.doc() = "vmcs core (C++): scenarios, missions, the steppable simulator, maps, OMPL planning, potentials";
  vmcs::baselines::registerSchemes();
  // Bad input is a ValueError subclass carrying the CLI's one-line message; subclasses are
  // registered after their base so they are matched first.
  static py::exception<vmcs::mapping::InputError> inputError(m, "InputError", PyExc_ValueError);
  static py::exception<vmcs::swarm::ScenarioError> scenarioError(m, "ScenarioError", inputError.ptr());
  static py::exception<vmcs::mapping::MapError> mapError(m, "MapError", inputError.ptr());
  static py::exception<vmcs::swarm::OutputError> outputError(m, "OutputError", inputError.ptr());
  static py::exception<vmcs::swarm::RecordingError> recordingError(m, "RecordingError", inputError.ptr());
  // NOLINTNEXTLINE(performance-unnecessary-value-param): the signature pybind11 asks for
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const vmcs::swarm::ScenarioError& e) {
      PyErr_SetString(scenarioError.ptr(), e.what());
    } catch (const vmcs::mapping::MapError& e) {
      PyErr_SetString(mapError.ptr(), e.what());
    } catch (const vmcs::swarm::OutputError& e) {
      PyErr_SetString(outputError.ptr(), e.what());
    } catch (const vmcs::swarm::RecordingError& e) {
      PyErr_SetString(recordingError.ptr(), e.what());
    } catch (const vmcs::mapping::InputError& e) {
      PyErr_SetString(inputError.ptr(), e.what());
    }
  });
  vmcs::python::bindScenario(m);
  vmcs::python::bindSimulation(m);
  vmcs::python::bindMaps(m);
  vmcs::python::bindPotentials(m);
}
