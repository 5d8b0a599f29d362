#include "vmcs/swarm/fit.hpp"

#include "vmcs/mapping/distance_transform.hpp"
#include "vmcs/swarm/reachable_space.hpp"
#include "vmcs/swarm/start_room.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace vmcs::swarm {

namespace {
std::string num(double v) { return mapping::formatNumber(v); }

/// Distance from @p p to the nearest wall of @p box (negative outside).
double wallDistance(const mapping::Aabb& box, const Vec3& p) {
  return std::min((p - box.min).minCoeff(), (box.max - p).minCoeff());
}

/// "world.map", with the map's file name when it has one: how the fit's refusals of a map start.
std::string mapField(const Scenario& s) {
  std::string field = "world.map";
  if (!s.world.map.empty()) {
    field += ": ";
    field += mapping::quoteValue(s.world.map, 200);
  }
  return field;
}

/// @p v rounded down to a "nice" step (a few significant digits for a file a user reads).
double roundDown(double v, double step) { return std::floor(v / step + 1e-9) * step; }

/// Lattice points of @p env's box with their free radius.
struct Sample {
  Vec3 p;
  double free;
};

constexpr double kMaxSamples = 4e6;

/// A lattice's step (m), points per axis and first point (m, world frame).
struct Shape {
  double h = 0.0;
  int nx = 0, ny = 0, nz = 0;
  Vec3 start = Vec3::Zero();
};

template <class F>
Shape forEachSample(const mapping::Environment& env, F f, double maxSamples = kMaxSamples) {
  const mapping::Aabb box = env.bounds();
  const Vec3 size = box.size();
  double h = env.resolution() > 0.0 ? env.resolution() : std::cbrt(size.prod() / 1e5);
  h = std::max(h, std::cbrt(size.prod() / maxSamples));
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
  return {h, nx, ny, nz, start};
}

/// The free space's lattice (forEachSample's points, index (k ny + j) nx + i): each point's
/// free radius rho and whether its cell is free.
struct Lattice : Shape {
  std::vector<float> rho;
  std::vector<std::uint8_t> free;
  [[nodiscard]] std::size_t size() const { return rho.size(); }
  /// Where point @p c is (m, world frame).
  [[nodiscard]] Vec3 point(std::size_t c) const {
    const auto x = static_cast<std::size_t>(nx), y = static_cast<std::size_t>(ny);
    const std::size_t i = c % x, j = (c / x) % y, k = c / (x * y);  // the lattice index
    return start + h * Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
  }
};

/// At most this many lattice points for the survey of the free space (its flood fills and
/// distance transforms): a 100 m map keeps steps under a metre.
constexpr double kMaxSurveySamples = 1e6;

Lattice sampleLattice(const mapping::Environment& env) {
  Lattice l;
  static_cast<Shape&>(l) = forEachSample(
      env,
      [&](const Sample& s) {
        l.rho.push_back(static_cast<float>(s.free));
        l.free.push_back(env.clearance(s.p) > 0.0 ? 1 : 0);
      },
      kMaxSurveySamples);
  return l;
}

/// Calls @p f with each of the up to six lattice neighbours of point @p c.
template <class F>
void forEachNeighbour(const Lattice& l, std::size_t c, F f) {
  const auto nx = static_cast<std::size_t>(l.nx), ny = static_cast<std::size_t>(l.ny),
             nz = static_cast<std::size_t>(l.nz);
  const std::size_t i = c % nx, j = (c / nx) % ny, k = c / (nx * ny);
  if (i > 0) f(c - 1);
  if (i + 1 < nx) f(c + 1);
  if (j > 0) f(c - nx);
  if (j + 1 < ny) f(c + nx);
  if (k > 0) f(c - nx * ny);
  if (k + 1 < nz) f(c + nx * ny);
}

/// Marks in @p out the points where @p mask holds that are 6-connected to @p seed; returns
/// how many.
std::size_t flood(const Lattice& l, const std::vector<std::uint8_t>& mask, std::size_t seed,
                  std::vector<std::uint8_t>& out) {
  out.assign(l.size(), 0);
  if (mask[seed] == 0) return 0;
  std::vector<std::size_t> queue{seed};
  out[seed] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    forEachNeighbour(l, queue[q], [&](std::size_t nb) {
      if (mask[nb] != 0 && out[nb] == 0) {
        out[nb] = 1;
        queue.push_back(nb);
      }
    });
  }
  return queue.size();
}

/// The free component a swarm would fly in and what bodies can do there.
struct Survey {
  Lattice lattice;
  std::vector<std::uint8_t> component;  // 1: in the component
  std::size_t componentSize = 0;
  std::size_t seed = 0;  // the component's widest point
  /// Where the centre of a body of radius @p r can be: points of the component with rho >= r
  /// connected to the seed (into @p reach); returns how many.
  std::size_t reachable(double r, std::vector<std::uint8_t>& reach) const {
    std::vector<std::uint8_t> mask(lattice.size());
    for (std::size_t c = 0; c < mask.size(); ++c) mask[c] = component[c] != 0 && lattice.rho[c] >= r ? 1 : 0;
    return flood(lattice, mask, seed, reach);
  }
  /// Share of the component a body of radius @p r sweeps from where its centre can be
  /// (kappa(r)).
  [[nodiscard]] double sweptShare(double r) const {
    const Lattice& l = lattice;
    std::vector<std::uint8_t> reach;
    if (reachable(r, reach) == 0) return 0.0;
    std::vector<float> d2(l.size());
    for (std::size_t c = 0; c < d2.size(); ++c) d2[c] = reach[c] != 0 ? 0.0F : std::numeric_limits<float>::infinity();
    mapping::squaredDistanceTransform(d2, l.nx, l.ny, l.nz);
    const double lim = (r / l.h + 1.0) * (r / l.h + 1.0) + 1e-9;  // the body reaches r; rho kept a cell in hand
    std::size_t covered = 0;
    for (std::size_t c = 0; c < l.size(); ++c) covered += component[c] != 0 && d2[c] <= lim ? 1 : 0;
    return static_cast<double>(covered) / static_cast<double>(componentSize);
  }
};

/// The largest 6-connected component of free lattice points (ties: the first found).
Survey surveyComponent(Lattice l) {
  Survey sv;
  std::vector<std::uint32_t> label(l.size(), 0);
  std::vector<std::size_t> queue;
  std::uint32_t next = 0, bestLabel = 0;
  for (std::size_t start = 0; start < l.size(); ++start) {
    if (l.free[start] == 0 || label[start] != 0) continue;
    const std::uint32_t id = ++next;
    queue.assign(1, start);
    label[start] = id;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      forEachNeighbour(l, queue[q], [&](std::size_t nb) {
        if (l.free[nb] != 0 && label[nb] == 0) {
          label[nb] = id;
          queue.push_back(nb);
        }
      });
    }
    if (queue.size() > sv.componentSize) {
      sv.componentSize = queue.size();
      bestLabel = id;
    }
  }
  sv.component.assign(l.size(), 0);
  float best = -std::numeric_limits<float>::infinity();
  for (std::size_t c = 0; c < l.size(); ++c) {
    if (bestLabel == 0 || label[c] != bestLabel) continue;
    sv.component[c] = 1;
    if (l.rho[c] > best) {
      best = l.rho[c];
      sv.seed = c;
    }
  }
  sv.lattice = std::move(l);
  return sv;
}

/// Whether the value of @p key is the fit's to choose: the user did not give it and it is still
/// its default @p fallback.
bool leftToFit(const Scenario& s, const char* key, double value, double fallback) {
  return !s.userGave(key) && value == fallback;
}

/// Floor of @p v to a step a user reads: 0.5 m/s from 1 m/s up, else 0.1.
double niceSpeed(double v) { return roundDown(v, v >= 1.0 ? 0.5 : 0.1); }

using Decide = std::function<void(const std::string&, const std::string&, const std::string&, const std::string&)>;

/// Scales the swarm to the free space of a map (issue 34): where the map's passages are
/// narrow or the map is small, the values left at their defaults (body, clearance, spacing,
/// V_max, the ranges, pickup and station distances, the start radius) are fitted to the free
/// component the swarm flies in, so a map that loads runs without collisions from its start.
/// A map whose passages take a default body at V_max and whose free space spans 100 m keeps
/// every default (the shipped maps).
void scaleToFreeSpace(Scenario& s, const mapping::Environment& env, const Survey& sv, const Decide& decide) {
  const Scenario defaults;
  if (sv.componentSize == 0) return;  // no free point: refused by the caller
  const Lattice& l = sv.lattice;
  const double tau = s.time.dt;
  const VmcsOptions vd;
  const VmcsOptions* vo = &std::as_const(s).options<VmcsOptions>();  // written only where fitted
  // A value is the fit's to choose when the user did not give it and it is still its default.
  auto free = [&s](const char* key, double value, double fallback) { return leftToFit(s, key, value, fallback); };
  const bool bodyDefault = free("uvs.body_radius_m", s.uvs.bodyRadius, defaults.uvs.bodyRadius);
  const bool speedDefault = free("uvs.max_speed_mps", s.uvs.maxSpeed, defaults.uvs.maxSpeed);

  // r10: the passage radius above which a body sweeps less than 90 % of what the smallest
  // body (kMinBody) sweeps of the component. First the radius at which the body and V_max keep
  // their values: if a body that wide still sweeps that much, the passages need no fitting.
  constexpr double kMinBody = 0.05;
  const double body0 = s.uvs.bodyRadius;
  const double needed = std::max(2.0 * body0, body0 + 4.0 * tau * s.uvs.maxSpeed);
  double r10 = needed;
  const double neededShare = sv.sweptShare(needed);
  if (neededShare < 0.9) {  // else at least 90 % of what any body sweeps
    const double reference = sv.sweptShare(kMinBody);
    if (reference < 0.5) {
      std::string msg = mapField(s);
      msg += ": no usable free space: a body of ";
      msg += num(kMinBody);
      msg += " m sweeps only ";
      msg += num(std::round(100.0 * reference));
      msg += "% of its largest free component (";
      msg += num(static_cast<double>(sv.componentSize) * l.h * l.h * l.h);
      msg += " m^3; free only along single rays?); merge more scans into the map, or run with --unknown free";
      throw std::invalid_argument(msg);
    }
    if (neededShare < 0.9 * reference) {
      double lo = kMinBody, hi = needed;
      for (int it = 0; it < 10; ++it) {
        const double mid = 0.5 * (lo + hi);
        (sv.sweptShare(mid) >= 0.9 * reference ? lo : hi) = mid;
      }
      r10 = lo;
    }
  }
  // Body: half the narrow passages is body, half the gap the potentials work in.
  double body = s.uvs.bodyRadius;
  if (bodyDefault && 2.0 * body > r10) {
    body = roundDown(0.5 * r10, 0.01);
    const double least = std::max(0.02, 0.25 * env.resolution());
    if (body < least)
      throw std::invalid_argument(
          "uvs.body_radius_m: expected a body that fits the map's passages: 90% of its free "
          "space is swept only by bodies up to " +
          num(2.0 * r10) + " m wide, too narrow for a body of " + num(least) + " m at its resolution " +
          num(env.resolution()) + " m");
    decide("uvs.body_radius_m", num(s.uvs.bodyRadius), num(body),
           "90% of the free space is swept only by bodies up to " + num(2.0 * body) +
               " m wide; half a passage is body, half the gap the potentials steer in");
    s.uvs.bodyRadius = body;
  }
  // The extent of the free space decides the scale of every distance (100 m: the paper's).
  int lo[3] = {l.nx, l.ny, l.nz}, hi[3] = {0, 0, 0};
  const auto nx = static_cast<std::size_t>(l.nx), ny = static_cast<std::size_t>(l.ny);
  for (std::size_t c = 0; c < l.size(); ++c) {
    if (sv.component[c] == 0) continue;
    const int ijk[3] = {static_cast<int>(c % nx), static_cast<int>((c / nx) % ny), static_cast<int>(c / (nx * ny))};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], ijk[a]);
      hi[a] = std::max(hi[a], ijk[a] + 1);
    }
  }
  // A side the component spans from lattice end to lattice end is the box's whole side.
  const Vec3 boxSize = env.bounds().size();
  const int dims[3] = {l.nx, l.ny, l.nz};
  double extent = 0.0;
  for (int a = 0; a < 3; ++a)
    extent = std::max(extent, lo[a] == 0 && hi[a] == dims[a] ? boxSize[a] : l.h * (hi[a] - lo[a]));
  const double k = std::min(1.0, extent / 100.0);
  const std::string scaleWhy = "the free space spans " + num(extent) + " m, the paper's world 100 m";

  // Where the body's centre can go, and how free it is there.
  std::vector<std::uint8_t> reach;
  (void)sv.reachable(body, reach);
  std::vector<float> rhos;
  for (std::size_t c = 0; c < l.size(); ++c)
    if (reach[c] != 0) rhos.push_back(l.rho[c]);
  if (rhos.empty()) return;  // the body check that follows says what would work
  std::nth_element(rhos.begin(), rhos.begin() + static_cast<std::ptrdiff_t>(rhos.size() / 2), rhos.end());
  const double median = rhos[rhos.size() / 2];
  if (free("world.placement_clearance_m", s.world.placementClearance, defaults.world.placementClearance)) {
    const double pc = roundDown(std::clamp(median - body, 0.0, defaults.world.placementClearance), 0.05);
    if (pc < s.world.placementClearance) {
      decide("world.placement_clearance_m", num(s.world.placementClearance), num(pc),
             "half the points the body reaches are at most " + num(median) + " m from obstacles and walls");
      s.world.placementClearance = pc;
    }
  }
  auto fit = [&](double& value, double fallback, const std::string& key, double fitted, const std::string& why) {
    if (!free(key.c_str(), value, fallback) || !(fitted < value)) return;
    decide(key, num(value), num(fitted), why);
    value = fitted;
  };
  fit(s.uvs.startSpacing, defaults.uvs.startSpacing, "uvs.start_spacing_m", roundDown(2.5 * body, 0.01),
      "two and a half body radii: a quarter body of gap between neighbours at the start");
  const double spacing = s.uvs.startSpacing;
  if (k < 1.0) {
    VmcsOptions& w = s.options<VmcsOptions>();
    vo = &w;
    if (w.collisionRangeFraction == 0.0)
      fit(w.potentials.collisionRange, vd.potentials.collisionRange, "vmcs.collision_range_m",
          std::max(roundDown(k * vd.potentials.collisionRange, 0.05), 2.0 * spacing), scaleWhy);
    fit(s.network.commRange, defaults.network.commRange, "network.range_m",
        std::max(roundDown(k * defaults.network.commRange, 0.05), 2.0 * w.potentials.collisionRange), scaleWhy);
    fit(w.potentials.missionRange, vd.potentials.missionRange, "vmcs.mission_range_m",
        std::max(roundDown(k * vd.potentials.missionRange, 0.05), extent), scaleWhy);
    fit(s.mission.pickupDistance, defaults.mission.pickupDistance, "mission.pickup_distance_m",
        std::max(roundDown(k * defaults.mission.pickupDistance, 0.05), spacing), scaleWhy);
    fit(s.mission.stationDistance, defaults.mission.stationDistance, "mission.station_distance_m",
        std::max(roundDown(k * defaults.mission.stationDistance, 0.05), spacing), scaleWhy);
    fit(s.uvs.startRadius, defaults.uvs.startRadius, "uvs.start_radius_m",
        std::max(roundDown(k * defaults.uvs.startRadius, 0.05), 4.0 * spacing), scaleWhy);
  }
  // V_max: a step covers at most a quarter of the gap in the narrow passages, and the obstacle
  // horizon (D_o = r + t_o V_max, at least vmcs.obstacle_range_min_radii r, capped at D_c) must
  // cover t_o of flight.
  if (speedDefault) {
    double v = 0.25 * (r10 - body) / tau;
    std::string why = "a " + num(tau) + " s step covers at most a quarter of the " + num(r10 - body) +
                      " m gap in the narrow passages";
    const double range =
        std::min(vo->potentials.collisionRange, s.sensor.range > 0.0 ? s.sensor.range : vo->potentials.collisionRange);
    if (vo->obstacleHorizon > 0.0 && (range - body) / vo->obstacleHorizon < v) {
      v = (range - body) / vo->obstacleHorizon;
      why = "the obstacle horizon of " + num(vo->obstacleHorizon) + " s must stay within the sensing range " +
            num(range) + " m";
    }
    // A UV knows no obstacle before its first scan, up to one sensor period after the start
    // (first scans are staggered over a period): by then it must not have covered the
    // placement clearance it started with (else it can reach a wall it has not seen).
    if (s.sensor.enabled && s.sensor.rateHz > 0.0) {
      const double blind = 1.0 / s.sensor.rateHz;
      const double unseen = s.world.placementClearance / blind;
      if (unseen < v - 1e-9) {
        v = unseen;
        why = "a UV moves blind until its first scan, up to one sensor period (" + num(blind) +
              " s) after the start: it must not cover its " + num(s.world.placementClearance) +
              " m of placement clearance by then";
      }
    }
    fit(s.uvs.maxSpeed, defaults.uvs.maxSpeed, "uvs.max_speed_mps", std::max(0.1, niceSpeed(v)), why);
  }
}

/// The UV count, when the fit chooses it: at most as many UVs as the start ball holds, counted
/// on the placement's own lattice in the order its last resort fills it (start_room.hpp), so
/// the count chosen always places. Where the survey's lattice shows the ball's room to be far
/// more than the UVs need (the shipped maps), nothing is counted.
void capUvCount(Scenario& s, const mapping::Environment& env, const Survey& sv, const Decide& decide) {
  const Scenario defaults;
  if (!leftToFit(s, "uvs.count", s.uvs.count, defaults.uvs.count)) return;
  const double keepOut = s.uvs.bodyRadius + s.world.placementClearance;
  const double r = s.uvs.startRadius, spacing = s.uvs.startSpacing;
  const Vec3 gateway = s.gatewayPosition();
  const Lattice& l = sv.lattice;
  std::size_t room = 0;
  for (std::size_t c = 0; c < l.size(); ++c)
    if (sv.component[c] != 0 && l.rho[c] >= keepOut && (l.point(c) - gateway).squaredNorm() <= r * r) ++room;
  // A start takes about a spacing cube of the ball (random packing holds ~0.7 per cube).
  const double need = static_cast<double>(s.uvs.count) * spacing * spacing * spacing;
  if (static_cast<double>(room) * l.h * l.h * l.h >= 20.0 * need) return;
  const ReachableSpace reach(env, gateway, s.uvs.bodyRadius);
  const std::vector<Vec3> lattice = startLattice(env, env.bounds(), gateway, r, keepOut, reach);
  const auto count = static_cast<std::size_t>(s.uvs.count);
  const std::size_t holds = firstFit(lattice, spacing, count).size();
  if (holds == 0 || holds >= count) return;  // none: the placement's refusal says what would work
  decide("uvs.count", std::to_string(s.uvs.count), std::to_string(holds),
         "the free space within uvs.start_radius_m " + num(r) + " m of the gateway holds " + std::to_string(holds) +
             " UVs " + num(spacing) + " m apart and " + num(s.world.placementClearance) +
             " m from obstacles; a larger uvs.start_radius_m makes room for more");
  s.uvs.count = static_cast<int>(holds);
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
            }).h;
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
    std::string msg = mapField(s);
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
    throw NoFreeSpace(msg);
  }

  const Survey survey = surveyComponent(sampleLattice(env));
  scaleToFreeSpace(s, env, survey, decide);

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
    if (!leftToFit(s, "world.placement_clearance_m", s.world.placementClearance, defaults.world.placementClearance))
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
    if (!leftToFit(s, "mission.target_margin_m", s.mission.targetMargin, defaults.mission.targetMargin))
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

  capUvCount(s, env, survey, decide);
}

}  // namespace vmcs::swarm
