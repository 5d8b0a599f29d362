#include "vmcs/mapping/body_check.hpp"

#include "vmcs/mapping/occupancy_world.hpp"

#include <algorithm>

namespace vmcs::mapping {

const char* toString(BodyProblem p) {
  switch (p) {
    case BodyProblem::None:
      return "none";
    case BodyProblem::NotFinite:
      return "not_finite";
    case BodyProblem::OutsideBox:
      return "outside_box";
    case BodyProblem::CrossesBoxWall:
      return "crosses_box_wall";
    case BodyProblem::CentreInObstacle:
      return "in_obstacle";
    case BodyProblem::CentreInUnknown:
      return "in_unknown";
    case BodyProblem::TooClose:
      return "too_close";
  }
  return "none";
}

BodyCheck checkBody(const Environment& env, const Vec3& p, double radius) {
  BodyCheck c;
  if (!p.allFinite()) {
    c.problem = BodyProblem::NotFinite;
    return c;
  }
  const Aabb b = env.bounds();
  c.wallDistance = std::min((p - b.min).minCoeff(), (b.max - p).minCoeff());
  if (!b.contains(p)) {
    c.problem = BodyProblem::OutsideBox;
    return c;
  }
  c.clearance = env.clearance(p);
  if (const auto* world = dynamic_cast<const OccupancyWorld*>(&env)) {
    const Cell cell = world->cellAt(p);
    if (cell == Cell::Occupied) {
      c.problem = BodyProblem::CentreInObstacle;
      return c;
    }
    if (cell == Cell::Unknown && world->blocks(cell)) {
      c.problem = BodyProblem::CentreInUnknown;
      return c;
    }
  }
  if (c.wallDistance < radius)
    c.problem = BodyProblem::CrossesBoxWall;
  else if (c.clearance < radius)
    c.problem = c.clearance <= 0.0 ? BodyProblem::CentreInObstacle : BodyProblem::TooClose;
  return c;
}

std::string describeBodyProblem(const BodyCheck& c, const Environment& env, const Vec3& p, double radius) {
  std::string out;
  switch (c.problem) {
    case BodyProblem::NotFinite:
      return "a coordinate is not a finite number";
    case BodyProblem::OutsideBox: {
      const Aabb b = env.bounds();
      double worst = 0.0;
      int axis = 0;
      for (int a = 0; a < 3; ++a) {
        const double d = std::max(b.min[a] - p[a], p[a] - b.max[a]);
        if (d > worst) {
          worst = d;
          axis = a;
        }
      }
      out = formatNumber(worst);
      out += " m outside the map's box on ";
      out += static_cast<char>('x' + axis);
      return out;
    }
    case BodyProblem::CrossesBoxWall:
      out = formatNumber(c.wallDistance);
      out += " m from the box's wall, less than the radius ";
      out += formatNumber(radius);
      out += " m";
      return out;
    case BodyProblem::CentreInObstacle:
      return "in an occupied cell";
    case BodyProblem::CentreInUnknown:
      return "in an unknown cell, which the unknown-space policy counts as occupied (unknown: free counts it free)";
    case BodyProblem::TooClose:
      out = formatNumber(c.clearance);
      out += " m from the nearest obstacle, less than the radius ";
      out += formatNumber(radius);
      out += " m";
      return out;
    case BodyProblem::None:
      break;
  }
  out = "within a cell of an obstacle (clearance about ";
  out += formatNumber(c.clearance);
  out += " m, the exact check refuses the radius ";
  out += formatNumber(radius);
  out += " m)";
  return out;
}

}  // namespace vmcs::mapping
