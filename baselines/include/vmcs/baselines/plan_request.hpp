#pragma once
/// @file
/// Plan requests read from JSON, once: the service's /v1/plan and /v1/plan/batch bodies and
/// the Python package's plan() keywords go through these functions, so a field is checked
/// by one rule with one message wherever it comes from. Unknown fields are refused (as the
/// scenario YAML refuses unknown keys), every number is range-checked, and planner
/// parameters are checked against the planner's own declared parameters and ranges.

#include "vmcs/baselines/path_planner.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace vmcs::baselines {

/// A request field refused: field() names it as the request spells it ("from",
/// "queries[3].to", "params.range"); what() is the one-line message.
class FieldError : public mapping::InputError {
 public:
  FieldError(std::string field, const std::string& message) : mapping::InputError(message), field_(std::move(field)) {}
  [[nodiscard]] const std::string& field() const { return field_; }
  /// The message with the field under the front end's own name (a flag, a keyword):
  /// @p names maps request fields ("time_s") to theirs ("--time"); params.NAME keeps its
  /// name after @p paramsPrefix ("--param ").
  [[nodiscard]] std::string messageAs(const std::vector<std::pair<std::string, std::string>>& names,
                                      const std::string& paramsPrefix) const;

 private:
  std::string field_;
};

/// Readers of one JSON field each: absent gives the default (or FieldError "required"), the
/// wrong type or a value out of range a FieldError naming @p prefix + field, the value (cut
/// to a readable length) and what was expected.
namespace json_fields {
/// Refuses a key of @p j that is not in @p allowed (listing them).
void refuseUnknown(const nlohmann::json& j, const std::vector<std::string_view>& allowed,
                   const std::string& prefix = "");
[[nodiscard]] double number(const nlohmann::json& j, const std::string& field, double def, ValueRange range,
                            const std::string& unit, const std::string& prefix = "");
[[nodiscard]] std::string text(const nlohmann::json& j, const std::string& field, const std::string& def,
                               bool required = false, const std::string& prefix = "");
[[nodiscard]] bool flag(const nlohmann::json& j, const std::string& field, bool def, const std::string& prefix = "");
/// An integer in [0, 2^63 - 1] (seeds); absent: @p def.
[[nodiscard]] std::uint64_t seed(const nlohmann::json& j, const std::string& field, std::uint64_t def = 1,
                                 const std::string& prefix = "");
/// [x, y, z], three finite numbers (m); required.
[[nodiscard]] Vec3 point(const nlohmann::json& j, const std::string& field, const std::string& prefix = "");
/// A JSON value for a message: its text cut to 80 characters, control bytes escaped.
[[nodiscard]] std::string describe(const nlohmann::json& v);
}  // namespace json_fields

/// What a request may ask for beyond the fixed ranges (the server's --max-plan-time).
struct PlanFieldLimits {
  double maxTimeBudget = kTimeBudgetRange.max;  ///< s
};

/// The planning fields every plan request shares, with their defaults (PlanRequest's):
/// planner, time_s, radius_m, resolution_factor, simplify, iteration_budget, snap_m and params (each
/// parameter one of the planner's, its value within the planner's declared range). The
/// caller refuses unknown fields (it knows its route's other fields): kPlanFields lists these.
[[nodiscard]] PlanRequest readPlanFields(const nlohmann::json& j, const PlanFieldLimits& limits = {});
inline constexpr std::array<std::string_view, 8> kPlanFields = {
    "planner", "time_s", "radius_m", "resolution_factor", "simplify", "iteration_budget", "snap_m", "params"};
/// kPlanFields and @p more: a route's whole list of fields.
[[nodiscard]] std::vector<std::string_view> planFieldsAnd(std::initializer_list<std::string_view> more);

}  // namespace vmcs::baselines
