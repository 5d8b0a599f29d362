#pragma once
/// @file
/// The world as the controllers see it: an abstract environment (bounds, free space,
/// ray queries). The APF core depends only on this interface, never on a map format.

#include <Eigen/Core>

#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vmcs::mapping {

/// Bad input from the user (a file, a field, a value): the tools report what() on one
/// line and exit with status 2. Every module's input error derives from it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A number for a message: shortest form at 6 significant digits ("13.1", "1e+300"), never
/// printf's fixed "13.100000" nor hundreds of digits.
[[nodiscard]] std::string formatNumber(double v);

/// A value echoed in a message, made safe to print on one line: control characters (NUL,
/// newlines, escapes) written as \xNN, and text longer than @p maxChars cut there with
/// "... (N characters)", so a 500 000-character name makes a one-line message, never a
/// 500 KB one, and a NUL cannot end it early.
[[nodiscard]] std::string quoteValue(std::string_view text, std::size_t maxChars = 40);

/// A point or displacement in the world frame (x east, y north, z up), metres.
using Vec3 = Eigen::Vector3d;

/// A point for a message: "[x, y, z]" with formatNumber components.
[[nodiscard]] std::string formatPoint(const Vec3& p);

/// Axis-aligned box in the world frame, metres.
struct Aabb {
  Vec3 min = Vec3::Zero();  ///< lower corner, m
  Vec3 max = Vec3::Zero();  ///< upper corner, m

  [[nodiscard]] Vec3 size() const { return max - min; }
  [[nodiscard]] Vec3 center() const { return 0.5 * (min + max); }
  [[nodiscard]] bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  /// The point of the box nearest to @p p (component-wise clamp).
  [[nodiscard]] Vec3 clamp(const Vec3& p) const { return p.cwiseMax(min).cwiseMin(max); }
};

/// One ray hit on an obstacle surface.
struct RayHit {
  Vec3 point = Vec3::Zero();  ///< surface point hit, world frame, m
  double range = 0.0;         ///< distance from the ray origin to @ref point, m
};

/// Obstacle cells on a regular grid, for renderers: cell (i, j, k) spans
/// origin + resolution * [i, i+1) x [j, j+1) x [k, k+1), world frame, m.
struct VoxelSet {
  double resolution = 0.0;     ///< cell edge, m
  Vec3 origin = Vec3::Zero();  ///< corner of cell (0, 0, 0), m
  std::vector<std::array<int, 3>> cells;
};

/// Checks one body (a sphere of fixed radius) for collisions, step after step.
/// Thread-safety rule: one checker per thread.
class BodyChecker {
 public:
  virtual ~BodyChecker() = default;
  /// Whether the body centred at @p p (m) collides with an obstacle.
  [[nodiscard]] virtual bool collides(const Vec3& p) = 0;
  /// Whether the body touches an obstacle anywhere on its straight move from @p a to @p b
  /// (m), both ends included. Default: collides(@p b), exact where the free space is convex
  /// (open space: the box, which holds every start).
  [[nodiscard]] virtual bool collidesAlong(const Vec3& /*a*/, const Vec3& b) { return collides(b); }
};

/// The world a mission runs in.
///
/// Required: bounds(). Everything else defaults to open space (no obstacles).
///
/// Thread-safety rule: every const method must be safe to call concurrently from
/// several threads on one instance (the simulator may sense for many UVs at once);
/// an implementation that caches must synchronise internally.
class Environment {
 public:
  virtual ~Environment() = default;

  /// The flyable volume, world frame, m. Positions are kept inside it.
  [[nodiscard]] virtual Aabb bounds() const = 0;

  /// Whether a sphere of @p radius (m) centred at @p p (m) is free of obstacles.
  /// Default: free everywhere inside bounds().
  [[nodiscard]] virtual bool isFree(const Vec3& p, double radius) const;

  /// First obstacle surface along the ray @p origin + s * @p direction, 0 < s <= @p maxRange.
  /// @p direction must be a unit vector. Default: nothing is ever hit.
  [[nodiscard]] virtual std::optional<RayHit> castRay(const Vec3& origin, const Vec3& direction, double maxRange) const;

  /// Walls the straight segment from @p a to @p b (m) crosses: maximal runs of consecutive
  /// obstacle cells along it (a radio link's obstructions). @p unknownBlocks: never-observed
  /// cells count as obstacle cells too (independent of the flight policy). Default: 0.
  [[nodiscard]] virtual int wallsCrossed(const Vec3& a, const Vec3& b, bool unknownBlocks) const;

  /// Distance (m) from @p p to the nearest obstacle surface (0 inside one).
  /// Default: +inf (no obstacles).
  [[nodiscard]] virtual double clearance(const Vec3& p) const;

  /// A collision checker for a sphere of @p radius (m). Default: collides where the
  /// sphere is not isFree().
  [[nodiscard]] virtual std::unique_ptr<BodyChecker> makeBodyChecker(double radius) const;

  /// The visible obstacle surface: occupied cells with at least one face on a cell that
  /// is not occupied (interior cells are left out). Default: none (open space).
  [[nodiscard]] virtual VoxelSet surfaceVoxels() const;

  /// Edge of the world's grid cells, m (route planners check edges at this step);
  /// 0 = a continuous world without a grid (default).
  [[nodiscard]] virtual double resolution() const { return 0.0; }

  /// Short human description ("open space 100 x 100 x 50 m").
  [[nodiscard]] virtual std::string describe() const;
};

/// An empty box world: the paper's 100 x 100 x 50 m open space by default.
class OpenSpace final : public Environment {
 public:
  /// @param size extent along x, y, z in m; the box spans [0, size].
  explicit OpenSpace(const Vec3& size = Vec3(100.0, 100.0, 50.0));
  /// An empty world spanning @p box (world frame, m).
  explicit OpenSpace(const Aabb& box);
  [[nodiscard]] Aabb bounds() const override { return bounds_; }
  [[nodiscard]] std::string describe() const override;

 private:
  Aabb bounds_;
};

}  // namespace vmcs::mapping
