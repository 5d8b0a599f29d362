#include "vmcs/mapping/collision_checker.hpp"

#include <algorithm>

#include <fcl/fcl.h>
#include <octomap/OcTree.h>

#include <stdexcept>

namespace vmcs::mapping {

struct CollisionChecker::Impl {
  std::shared_ptr<fcl::OcTree<double>> tree;
  std::unique_ptr<fcl::CollisionObject<double>> treeObject;
  std::shared_ptr<fcl::Sphere<double>> sphere;
  std::unique_ptr<fcl::CollisionObject<double>> sphereObject;
};

CollisionChecker::CollisionChecker(const OccupancyWorld& world, double radius)
    : world_(world),
      radius_(radius),
      gridInner_{world.gridBox().min + Vec3::Constant(radius), world.gridBox().max - Vec3::Constant(radius)},
      impl_(std::make_unique<Impl>()) {
  if (!(radius > 0.0)) throw std::invalid_argument("CollisionChecker: radius must be > 0");
  impl_->tree = std::make_shared<fcl::OcTree<double>>(world.sharedTree());
  impl_->treeObject = std::make_unique<fcl::CollisionObject<double>>(impl_->tree);
  impl_->sphere = std::make_shared<fcl::Sphere<double>>(radius);
  impl_->sphereObject = std::make_unique<fcl::CollisionObject<double>>(impl_->sphere);
}

CollisionChecker::~CollisionChecker() = default;

std::unique_ptr<BodyChecker> OccupancyWorld::makeBodyChecker(double radius) const {
  return std::make_unique<CollisionChecker>(*this, radius);
}

bool CollisionChecker::collides(const Vec3& p) {
  // Broad phase: farther than the radius from every blocking cell of the grid nothing can
  // touch. The bound never exceeds the true distance, so FCL's answer would be the same;
  // a sphere reaching out of the grid goes to FCL (the octree may have leaves there).
  // Unknown cells block under the Occupied policy, so the field also clears them: the scan
  // below is not needed.
  const bool insideGrid = (p.array() >= gridInner_.min.array()).all() && (p.array() <= gridInner_.max.array()).all();
  if (insideGrid && world_.clearanceLowerBound(p) > radius_) return false;
  if (world_.unknownPolicy() == UnknownPolicy::Occupied && world_.touchesUnknown(p, radius_)) return true;
  ++fclQueries_;
  impl_->sphereObject->setTranslation(p);
  impl_->sphereObject->computeAABB();
  fcl::CollisionRequest<double> request;
  fcl::CollisionResult<double> result;
  fcl::collide(impl_->sphereObject.get(), impl_->treeObject.get(), request, result);
  return result.isCollision();
}

bool CollisionChecker::collidesAlong(const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double length = d.norm();
  const double fine = 0.25 * std::min(radius_, world_.resolution());
  if (length <= fine) return collides(b);
  double s = 0.0;
  while (s < length) {
    const Vec3 p = a + (s / length) * d;
    const bool insideGrid = (p.array() >= gridInner_.min.array()).all() && (p.array() <= gridInner_.max.array()).all();
    const double free = insideGrid ? world_.clearanceLowerBound(p) - radius_ : 0.0;
    if (free > fine) {
      s += free;  // nothing lies within free of the body here
      continue;
    }
    if (collides(p)) return true;
    s += fine;
  }
  return collides(b);
}

}  // namespace vmcs::mapping
