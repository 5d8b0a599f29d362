#pragma once
/// @file body_check.hpp
/// Why a body of a given radius cannot stand at a point: the reason a refused plan start or
/// goal (or a UV position) is refused, for messages that say what is wrong and what would work.
/// Pure functions of a const Environment: safe to call from any number of threads.

#include "vmcs/mapping/environment.hpp"

#include <cstdint>
#include <string>

namespace vmcs::mapping {

/// What keeps a body from a point, the first that applies in this order.
enum class BodyProblem : std::uint8_t {
  None,              ///< no reason found by the clearance field (the exact checker may still refuse)
  NotFinite,         ///< a coordinate is NaN or infinite
  OutsideBox,        ///< the centre is outside the world's box
  CrossesBoxWall,    ///< the centre is inside, but the body reaches past the box's wall
  CentreInObstacle,  ///< the centre's cell is occupied
  CentreInUnknown,   ///< the centre's cell is unknown, and unknown space counts as occupied
  TooClose,          ///< the centre is free, but closer to a blocking cell than the radius
};

struct BodyCheck {
  BodyProblem problem = BodyProblem::None;
  double clearance = 0.0;     ///< m from the centre to the nearest blocking cell (the map's field; 0 inside one)
  double wallDistance = 0.0;  ///< m from the centre to the nearest wall of the box (negative outside)
};

/// The problem's name in JSON and messages: none, not_finite, outside_box, crosses_box_wall,
/// in_obstacle, in_unknown, too_close.
[[nodiscard]] const char* toString(BodyProblem p);

/// Classifies a body of @p radius (m) at @p p in @p env.
[[nodiscard]] BodyCheck checkBody(const Environment& env, const Vec3& p, double radius);

/// One clause saying why, e.g. "3 m outside the box on x", "in an occupied cell",
/// "0.21 m from the nearest obstacle, less than the radius 0.5 m".
[[nodiscard]] std::string describeBodyProblem(const BodyCheck& c, const Environment& env, const Vec3& p, double radius);

}  // namespace vmcs::mapping
