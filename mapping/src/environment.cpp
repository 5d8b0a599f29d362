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

std::string quoteValue(std::string_view text, std::size_t maxChars) {
  std::string out;
  std::size_t shown = 0;
  for (const char ch : text) {
    if (shown == maxChars) break;
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      static constexpr const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4U];
      out += kHex[c & 15U];
    } else {
      out += ch;
    }
    ++shown;
  }
  if (text.size() > maxChars) out += "... (" + std::to_string(text.size()) + " characters)";
  return out;
}

bool Environment::isFree(const Vec3& p, double radius) const {
  // Touching a wall is free, within a nanometre: a position the simulator clamps to a body's
  // radius from the wall (max - r) does not always give back max when r is added again
  // (3.6 - 0.28 + 0.28 > 3.6 in doubles), and that rounding is no collision.
  constexpr double kTouch = 1e-9;  // m
  const Aabb b = bounds();
  const Vec3 r = Vec3::Constant(radius - kTouch);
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

int Environment::wallsCrossed(const Vec3& /*a*/, const Vec3& /*b*/, bool /*unknownBlocks*/) const { return 0; }

std::string formatPoint(const Vec3& p) {
  // Appended piece by piece: GCC 12 reports a false -Wrestrict on "[" + string (GCC bug 105329).
  std::string out(1, '[');
  out += formatNumber(p.x());
  out += ", ";
  out += formatNumber(p.y());
  out += ", ";
  out += formatNumber(p.z());
  out += ']';
  return out;
}

OpenSpace::OpenSpace(const Vec3& size) {
  if (!(size.array() > 0.0).all() || !size.allFinite()) {
    throw std::invalid_argument("OpenSpace: size must be finite and positive on every axis");
  }
  bounds_.min = Vec3::Zero();
  bounds_.max = size;
}

OpenSpace::OpenSpace(const Aabb& box) : bounds_(box) {
  if (!box.min.allFinite() || !box.max.allFinite() || !(box.min.array() < box.max.array()).all())
    throw std::invalid_argument("OpenSpace: the box must be finite with min < max on every axis");
}

std::string OpenSpace::describe() const {
  std::ostringstream os;
  const Vec3 s = bounds_.size();
  os << "open space " << s.x() << " x " << s.y() << " x " << s.z() << " m";
  if (!bounds_.min.isZero())
    os << " from [" << bounds_.min.x() << ", " << bounds_.min.y() << ", " << bounds_.min.z() << "]";
  return os.str();
}

}  // namespace vmcs::mapping
