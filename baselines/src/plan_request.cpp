#include "vmcs/baselines/plan_request.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace vmcs::baselines {

using nlohmann::json;

std::string FieldError::messageAs(const std::vector<std::pair<std::string, std::string>>& names,
                                  const std::string& paramsPrefix) const {
  std::string message = what();
  for (const auto& [request, own] : names) {
    if (field_ == request && message.rfind(request, 0) == 0) return own + message.substr(request.size());
  }
  if (field_.rfind("params.", 0) == 0 && message.rfind("params.", 0) == 0)
    return paramsPrefix + message.substr(std::string("params.").size());
  return message;
}

namespace json_fields {

std::string describe(const json& v) {
  // Replaced, not thrown on: a string of invalid UTF-8 must not turn a 400 into a 500.
  return mapping::quoteValue(v.dump(-1, ' ', false, json::error_handler_t::replace), 80);
}

void refuseUnknown(const json& j, const std::vector<std::string_view>& allowed, const std::string& prefix) {
  if (!j.is_object()) return;
  for (const auto& [k, v] : j.items()) {
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    std::string known;
    for (const auto& a : allowed) {  // appended piece by piece: GCC 12's false -Wstringop-overflow
      if (!known.empty()) known += ", ";
      known += a;
    }
    const std::string name = prefix + mapping::quoteValue(k);
    throw FieldError(name, name + ": unknown field (expected one of " + known + ")");
  }
}

double number(const json& j, const std::string& field, double def, ValueRange range, const std::string& unit,
              const std::string& prefix) {
  if (!j.contains(field)) return def;
  const json& v = j.at(field);
  std::ostringstream expected;
  expected << "a number in [" << mapping::formatNumber(range.min) << ", " << mapping::formatNumber(range.max) << "]"
           << (unit.empty() ? "" : " ") << unit;
  const std::string name = prefix + field;
  if (!v.is_number()) throw FieldError(name, name + ": expected " + expected.str() + ", got " + describe(v));
  const double x = v.get<double>();
  if (!std::isfinite(x) || !range.contains(x))
    throw FieldError(name, name + ": expected " + expected.str() + ", got " + describe(v));
  return x;
}

std::string text(const json& j, const std::string& field, const std::string& def, bool required,
                 const std::string& prefix) {
  const std::string name = prefix + field;
  if (!j.contains(field)) {
    if (required) throw FieldError(name, name + ": required (a string)");
    return def;
  }
  const json& v = j.at(field);
  if (!v.is_string()) throw FieldError(name, name + ": expected a string, got " + describe(v));
  return v.get<std::string>();
}

bool flag(const json& j, const std::string& field, bool def, const std::string& prefix) {
  if (!j.contains(field)) return def;
  const json& v = j.at(field);
  const std::string name = prefix + field;
  if (!v.is_boolean()) throw FieldError(name, name + ": expected true or false, got " + describe(v));
  return v.get<bool>();
}

std::uint64_t seed(const json& j, const std::string& field, std::uint64_t def, const std::string& prefix) {
  if (!j.contains(field)) return def;
  const json& v = j.at(field);
  const std::string name = prefix + field;
  const bool negative = v.is_number_integer() && !v.is_number_unsigned() && v.get<long long>() < 0;
  const bool tooLarge = v.is_number_unsigned() && v.get<std::uint64_t>() > 0x7FFFFFFFFFFFFFFFULL;
  if (!v.is_number_integer() || negative || tooLarge)
    throw FieldError(name, name + ": expected an integer in [0, 2^63 - 1], got " + describe(v));
  return v.get<std::uint64_t>();
}

Vec3 point(const json& j, const std::string& field, const std::string& prefix) {
  const std::string name = prefix + field;
  if (!j.contains(field)) throw FieldError(name, name + ": required ([x, y, z] in m, map frame)");
  const json& v = j.at(field);
  bool ok = v.is_array() && v.size() == 3;
  Vec3 p = Vec3::Zero();
  for (std::size_t k = 0; ok && k < 3; ++k) {
    ok = v[k].is_number() && std::isfinite(v[k].get<double>());
    if (ok) p[static_cast<int>(k)] = v[k].get<double>();
  }
  if (!ok) throw FieldError(name, name + ": expected [x, y, z], three finite numbers in m, got " + describe(v));
  return p;
}

}  // namespace json_fields

std::vector<std::string_view> planFieldsAnd(std::initializer_list<std::string_view> more) {
  std::vector<std::string_view> out(kPlanFields.begin(), kPlanFields.end());
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

PlanRequest readPlanFields(const json& j, const PlanFieldLimits& limits) {
  namespace f = json_fields;
  PlanRequest q;
  q.planner = f::text(j, "planner", q.planner);
  const auto names = plannerNames();
  if (std::find(names.begin(), names.end(), q.planner) == names.end()) {
    std::string known;
    for (const auto& n : names) {
      if (!known.empty()) known += ", ";
      known += n;
    }
    throw FieldError("planner", "planner: expected one of " + known + ", got '" + mapping::quoteValue(q.planner) + "'");
  }
  q.timeBudget = f::number(j, "time_s", q.timeBudget, {kTimeBudgetRange.min, limits.maxTimeBudget}, "s");
  q.bodyRadius = f::number(j, "radius_m", q.bodyRadius, kBodyRadiusRange, "m");
  q.resolutionFactor =
      f::number(j, "resolution_factor", q.resolutionFactor, kResolutionFactorRange, "(fraction of the map resolution)");
  q.simplify = f::flag(j, "simplify", q.simplify);
  q.snapRadius = f::number(j, "snap_m", q.snapRadius, kSnapRange, "m (0: no snapping)");
  if (j.contains("iteration_budget")) {
    const json& v = j.at("iteration_budget");
    if (!v.is_number_unsigned() || v.get<std::uint64_t>() > kMaxIterationBudget)
      throw FieldError("iteration_budget", "iteration_budget: expected an integer in [0, " +
                                               std::to_string(kMaxIterationBudget) + "] (0: the clock alone), got " +
                                               f::describe(v));
    q.iterationBudget = v.get<std::uint64_t>();
  }
  if (j.contains("params")) {
    const json& v = j.at("params");
    if (!v.is_object())
      throw FieldError("params", "params: expected an object of OMPL parameter names, got " + f::describe(v));
    for (const auto& [k, x] : v.items()) {
      const std::string shown = "params." + mapping::quoteValue(k);
      const std::string& name = shown;
      std::string value;
      if (x.is_string())
        value = x.get<std::string>();
      else if (x.is_number_integer())
        value = x.is_number_unsigned() ? std::to_string(x.get<std::uint64_t>()) : std::to_string(x.get<long long>());
      else if (x.is_number() || x.is_boolean())
        value = x.dump();
      else
        throw FieldError(name, shown + ": expected a number or a string, got " + f::describe(x));
      try {
        checkPlannerParams(q.planner, {{k, value}});
      } catch (const std::invalid_argument& e) {
        throw FieldError(name, shown + ": " + e.what());
      }
      q.params[k] = value;
    }
  }
  return q;
}

}  // namespace vmcs::baselines
