#pragma once
/// @file
/// Shared pieces of the `vmcs._vmcs` extension module (pybind11): the Python-side scenario
/// object, conversions between Eigen, JSON and Python, and the per-part bind functions.
///
/// Thread-safety rule: every function here that touches a Python object needs the GIL; the
/// bindings release it only around work that is pure C++ (a whole mission, a sweep), and the
/// Python controllers take it back for each decision.

#include "vmcs/swarm/scenario.hpp"
#include "vmcs/swarm/types.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <nlohmann/json.hpp>

#include <span>
#include <string>
#include <vector>

namespace vmcs::python {

namespace py = pybind11;

/// A scenario as Python holds it: the values, and the source named in error messages
/// (the file it was loaded from, "default scenario", ...).
struct PyScenario {
  swarm::Scenario scenario;
  std::string origin = "scenario";
};

/// A point from any sequence of three numbers (tuple, list, numpy array); ValueError naming
/// @p what otherwise.
[[nodiscard]] swarm::Vec3 toVec3(py::handle h, const char* what);
/// A (3,) float64 array (a copy).
[[nodiscard]] py::array_t<double> vec3Array(const swarm::Vec3& v);
/// An (n, 3) float64 array (a copy) of the points @p get(i) for i < n.
template <class Get>
[[nodiscard]] py::array_t<double> pointsArray(std::size_t n, Get get) {
  py::array_t<double> a({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(3)});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const swarm::Vec3& p = get(i);
    const auto r = static_cast<py::ssize_t>(i);
    m(r, 0) = p.x();
    m(r, 1) = p.y();
    m(r, 2) = p.z();
  }
  return a;
}
/// A (n,) array (a copy) of @p get(i) for i < n.
template <class T, class Get>
[[nodiscard]] py::array_t<T> valuesArray(std::size_t n, Get get) {
  py::array_t<T> a(static_cast<py::ssize_t>(n));
  auto m = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) m(static_cast<py::ssize_t>(i)) = static_cast<T>(get(i));
  return a;
}
/// nlohmann JSON to Python (dicts, lists, str, int, float, bool, None).
[[nodiscard]] py::object toPython(const nlohmann::json& j);
/// Python to nlohmann JSON (dicts, lists, str, int, float, bool, None; numpy arrays via
/// tolist()). TypeError for anything else, ValueError for NaN or infinity.
[[nodiscard]] nlohmann::json toJson(py::handle v);
/// An integer argument of any Python size, checked: TypeError "FN: NAME: expected an
/// integer, got ..." for anything else (bool included), ValueError naming the range for one
/// outside [@p lo, @p hi] (2**64 is refused by this message, never by pybind's "Invoked with").
[[nodiscard]] long long intArg(py::handle v, const char* fn, const char* name, long long lo, long long hi);

void bindScenario(py::module_& m);
void bindSimulation(py::module_& m);
void bindMaps(py::module_& m);
void bindPotentials(py::module_& m);

}  // namespace vmcs::python
