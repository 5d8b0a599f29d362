#pragma once
/// @file
/// Real collisions: a UV body (sphere) against the octree through FCL.

#include "vmcs/mapping/occupancy_world.hpp"

#include <memory>

namespace vmcs::mapping {

/// Sphere-vs-OcTree collision checks through FCL (fcl::OcTree over the world's tree).
///
/// FCL counts unknown cells as free; under UnknownPolicy::Occupied a sphere that
/// overlaps an unknown cell collides too (checked on the world's grid), so the policy
/// holds here as everywhere. The world's clearance field is used as a broad phase:
/// FCL runs only where its guaranteed lower bound (clearanceLowerBound) is within the radius.
///
/// Thread-safety rule: one CollisionChecker per thread (FCL collision objects are not
/// shared across threads).
class CollisionChecker final : public BodyChecker {
 public:
  /// @param radius sphere radius, m (> 0)
  CollisionChecker(const OccupancyWorld& world, double radius);
  ~CollisionChecker() override;
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// Whether the sphere centred at @p p (m) collides with an obstacle.
  [[nodiscard]] bool collides(const Vec3& p) override;
  /// The move from @p a to @p b by conservative advancement: the body moves as far as the
  /// clearance field guarantees free; where that is less than a quarter of min(radius,
  /// resolution), the sphere is checked there (collides()) and the walk goes on by that much.
  /// A body that crosses a wall thinner than its step between two step ends collides.
  [[nodiscard]] bool collidesAlong(const Vec3& a, const Vec3& b) override;
  /// Number of narrow-phase FCL queries run so far.
  [[nodiscard]] long long fclQueries() const { return fclQueries_; }

 private:
  struct Impl;
  const OccupancyWorld& world_;
  double radius_;
  Aabb gridInner_;  // centres whose sphere stays inside the world's grid (the broad phase's domain)
  std::unique_ptr<Impl> impl_;
  long long fclQueries_ = 0;
};

}  // namespace vmcs::mapping
