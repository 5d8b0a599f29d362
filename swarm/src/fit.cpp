#include "vmcs/swarm/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace vmcs::swarm {

namespace {
std::string num(double v) { return mapping::formatNumber(v); }

/// Distance from @p p to the nearest wall of @p box (negative outside).
double wallDistance(const mapping::Aabb& box, const Vec3& p) {
  return std::min((p - box.min).minCoeff(), (box.max - p).minCoeff());
}

/// @p v rounded down to a "nice" step (a few significant digits for a file a user reads).
double roundDown(double v, double step) { return std::floor(v / step + 1e-9) * step; }

/// Lattice points of @p env's box with their free radius.
struct Sample {
  Vec3 p;
  double free;
};

constexpr double kMaxSamples = 4e6;

template <class F>
double forEachSample(const mapping::Environment& env, F f) {
  const mapping::Aabb box = env.bounds();
  const Vec3 size = box.size();
  double h = env.resolution() > 0.0 ? env.resolution() : std::cbrt(size.prod() / 1e5);
  h = std::max(h, std::cbrt(size.prod() / kMaxSamples));
  const int nx = std::max(1, static_cast<int>(std::floor(size.x() / h)));
  const int ny = std::max(1, static_cast<int>(std::floor(size.y() / h)));
  const int nz = std::max(1, static_cast<int>(std::floor(size.z() / h)));
  // Centred in the box: the margin left over is split between both walls.
  const Vec3 start = box.min + 0.5 * (size - h * Vec3(nx - 1, ny - 1, nz - 1));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3 p = start + h * Vec3(i, j, k);
        // The clearance field is exact to within one cell: keep that much in hand.
        f(Sample{p, std::min(env.clearance(p) - env.resolution(), wallDistance(box, p))});
      }
  return h;
}
}  // namespace

FreeSpace surveyFreeSpace(const mapping::Environment& env) {
  FreeSpace fs;
  fs.widest = -std::numeric_limits<double>::infinity();
  fs.step = forEachSample(env, [&](const Sample& s) {
    ++fs.samples;
    if (s.free > fs.widest) {
      fs.widest = s.free;
      fs.widestAt = s.p;
    }
  });
  fs.widest = std::max(0.0, fs.widest);
  return fs;
}

void fitScenarioToWorld(Scenario& s, const mapping::Environment& env) {
  const Scenario defaults;
  const mapping::Aabb box = env.bounds();
  const double res = env.resolution();
  const FreeSpace space = surveyFreeSpace(env);
  const double widest = space.widest;
  auto decide = [&s](const std::string& key, const std::string& from, const std::string& to, const std::string& why) {
    s.fitted.push_back(key + ": " + to + " (default " + from + "; " + why + ")");
  };

  // No free space at all (a points-only cloud converted without a sensor origin marks no cell
  // free, and its unknown space counts as occupied): say so and what would work, not "expected
  // less than 0 m" for the body.
  if (widest <= 0.0) {
    std::string msg = "world.map";
    if (!s.world.map.empty()) {
      msg += ": ";
      msg += mapping::quoteValue(s.world.map, 200);
    }
    msg += ": no free space for a UV: every point of its ";
    msg += mapping::formatPoint(box.min);
    msg += " to ";
    msg += mapping::formatPoint(box.max);
    msg += " m box is within a cell (";
    msg += num(res);
    msg += " m) of a cell that blocks";
    if (s.world.unknownIsOccupied)
      msg +=
          " (occupied, or unknown and counted occupied); if most of the map is unknown, run with --unknown free "
          "(world.unknown: free), or convert the cloud again with --sensor-origin so its rays mark free space";
    else
      msg += " (occupied); expected a map with free space between its obstacles";
    throw std::invalid_argument(msg);
  }

  // The UV body must fit somewhere.
  if (s.uvs.bodyRadius >= widest)
    throw std::invalid_argument("uvs.body_radius_m: expected less than " + num(widest) +
                                " m (the widest free space in the world, from obstacles and walls), got " +
                                num(s.uvs.bodyRadius));

  // Placement clearance: gateway, station, starts and targets need body + clearance of free
  // radius; leave room for several UVs side by side (half the widest free space).
  double keepOut = s.uvs.bodyRadius + s.world.placementClearance;
  if (keepOut > widest) {
    const double fitted = roundDown(std::max(0.0, 0.5 * (widest - s.uvs.bodyRadius)), 0.05);
    if (s.world.placementClearance != defaults.world.placementClearance)
      throw std::invalid_argument("world.placement_clearance_m: expected at most " + num(widest - s.uvs.bodyRadius) +
                                  " m (the widest free space is " + num(widest) +
                                  " m from obstacles and walls, less uvs.body_radius_m " + num(s.uvs.bodyRadius) +
                                  "; " + num(fitted) + " leaves room for several UVs), got " +
                                  num(s.world.placementClearance));
    decide("world.placement_clearance_m", num(s.world.placementClearance), num(fitted),
           "the widest free space is " + num(widest) + " m from obstacles and walls");
    s.world.placementClearance = fitted;
    keepOut = s.uvs.bodyRadius + fitted;
  }

  // Target margin: targets are drawn this far inside the box.
  const double side = box.size().minCoeff();
  if (2.0 * s.mission.targetMargin >= side) {
    const double fitted = roundDown(0.25 * side, res > 0.0 ? res : 0.05);
    if (s.mission.targetMargin != defaults.mission.targetMargin)
      throw std::invalid_argument("mission.target_margin_m: expected less than " + num(0.5 * side) +
                                  " m (half the smallest side of the world box; " + num(fitted) + " would work), got " +
                                  num(s.mission.targetMargin));
    decide("mission.target_margin_m", num(s.mission.targetMargin), num(fitted),
           "a quarter of the world box's smallest side, " + num(side) + " m");
    s.mission.targetMargin = fitted;
  }

  // Gateway: the box centre if it is free with room, else the free point with room nearest
  // to the middle (centroid) of the free space with room.
  if (!s.mission.gateway && !env.isFree(box.center(), keepOut)) {
    std::vector<Vec3> room;
    Vec3 sum = Vec3::Zero();
    forEachSample(env, [&](const Sample& p) {
      if (p.free >= keepOut) {
        room.push_back(p.p);
        sum += p.p;
      }
    });
    if (room.empty() && env.isFree(space.widestAt, keepOut)) room.push_back(space.widestAt), sum = space.widestAt;
    const Vec3 middle = room.empty() ? box.center() : Vec3(sum / static_cast<double>(room.size()));
    std::sort(room.begin(), room.end(), [&](const Vec3& a, const Vec3& b) {
      const double da = (a - middle).squaredNorm(), db = (b - middle).squaredNorm();
      return da != db ? da < db : std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });
    const auto it = std::find_if(room.begin(), room.end(), [&](const Vec3& p) { return env.isFree(p, keepOut); });
    if (it == room.end())
      throw std::invalid_argument("mission.gateway_m: expected a free point at least " + num(keepOut) +
                                  " m from obstacles and walls (uvs.body_radius_m + world.placement_clearance_m), "
                                  "found none in the world box; lower world.placement_clearance_m");
    s.mission.gateway = *it;
    decide("mission.gateway_m", "center " + mapping::formatPoint(box.center()), mapping::formatPoint(*it),
           "the box centre is not free; the free point with room nearest the middle of the free space");
  }
}

}  // namespace vmcs::swarm
