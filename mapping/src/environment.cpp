#include "vmcs/mapping/environment.hpp"

#include <limits>
#include <sstream>
#include <stdexcept>

namespace vmcs::mapping {

std::string formatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

bool Environment::isFree(const Vec3& p, double radius) const {
  const Aabb b = bounds();
  const Vec3 r = Vec3::Constant(radius);
  return (p.array() - r.array() >= b.min.array()).all() && (p.array() + r.array() <= b.max.array()).all();
}

std::optional<RayHit> Environment::castRay(const Vec3& /*origin*/, const Vec3& /*direction*/,
                                           double /*maxRange*/) const {
  return std::nullopt;
}

double Environment::clearance(const Vec3& /*p*/) const { return std::numeric_limits<double>::infinity(); }

namespace {
class FreeSpaceChecker final : public BodyChecker {
 public:
  FreeSpaceChecker(const Environment& env, double r) : env_(env), r_(r) {}
  bool collides(const Vec3& p) override { return !env_.isFree(p, r_); }

 private:
  const Environment& env_;
  double r_;
};
}  // namespace

std::unique_ptr<BodyChecker> Environment::makeBodyChecker(double radius) const {
  return std::make_unique<FreeSpaceChecker>(*this, radius);
}

VoxelSet Environment::surfaceVoxels() const { return {}; }

std::string Environment::describe() const {
  const Vec3 s = bounds().size();
  std::ostringstream os;
  os << "environment " << s.x() << " x " << s.y() << " x " << s.z() << " m";
  return os.str();
}

OpenSpace::OpenSpace(const Vec3& size) {
  if (!(size.array() > 0.0).all() || !size.allFinite()) {
    throw std::invalid_argument("OpenSpace: size must be finite and positive on every axis");
  }
  bounds_.min = Vec3::Zero();
  bounds_.max = size;
}

std::string OpenSpace::describe() const {
  std::ostringstream os;
  os << "open space " << bounds_.max.x() << " x " << bounds_.max.y() << " x " << bounds_.max.z() << " m";
  return os.str();
}

}  // namespace vmcs::mapping
