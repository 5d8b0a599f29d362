#include "vmcs/swarm/scenario.hpp"

#include <cmath>
#include <limits>
#include "vmcs/swarm/limits.hpp"
#include "vmcs/swarm/run_summary.hpp"

#include <sstream>
#include <stdexcept>

namespace vmcs::swarm {

namespace {
std::string num(double v) { return mapping::formatNumber(v); }
void requireInside(const char* field, const Vec3& p, const mapping::Aabb& box) {
  if (!p.allFinite() || !box.contains(p)) {
    std::ostringstream os;
    os << field << ": expected a point inside the world box [" << num(box.min.x()) << ", " << num(box.max.x())
       << "] x [" << num(box.min.y()) << ", " << num(box.max.y()) << "] x [" << num(box.min.z()) << ", "
       << num(box.max.z()) << "] m (world frame), got " << mapping::formatPoint(p);
    throw std::invalid_argument(os.str());
  }
}
/// Bool `unknownIsOccupied` as the file's words.
constexpr std::array<std::pair<bool, const char*>, 2> kUnknownNames{{{true, "occupied"}, {false, "free"}}};

template <class E, std::size_t N>
const char* nameOf(const std::array<std::pair<E, const char*>, N>& names, E v) {
  for (const auto& [value, word] : names)
    if (value == v) return word;
  return "?";
}
}  // namespace

void WorldOptions::describe(SettingList& l) {
  l.point("size_m", size, "m", SettingRange::upTo(limits::kMaxLength),
          "box extent x, y, z of open space, [0, size_m] (with bounds_m or a map: their extent)")
      .optionalBox("bounds_m", bounds, "m", "auto",
                   "world box corners, world frame; auto = the map's known bounds ([0, size_m] in open space)")
      .choice("boundary", boundary, kBoundaryModeNames, "a move leaving the box stops at its wall")
      .text("map", map, "OctoMap .bt/.ot, relative to the scenario file; ~ = open space; positions are in its frame",
            true)
      .choice("unknown", unknownIsOccupied, kUnknownNames, "never-observed map cells count as")
      .real("placement_clearance_m", placementClearance, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "gateway, station, starts and targets this far from obstacles (beyond the body radius)")
      .choice("on_collision", onCollision, kCollisionResponseNames,
              "count: collisions are counted, the UV flies on; crash: a UV that hits an obstacle or touches "
              "another UV fails there (stops, its load lost)")
      .boolean("sensing_map", sensingMap,
               "build occupancy from the UVs' ray scans: a map per UV and the station's (needs a map and sensor)")
      .text("sensing_prior", sensingPrior, "map the sensed maps start from (.bt/.ot); ~ = all unknown", true)
      .real("sensing_resolution_m", sensingResolution, "m", SettingRange::closed(0.0, 100.0),
            "voxel edge of the sensed maps; 0 = the world map's")
      .real("sensing_rate_hz", sensingRate, "Hz", SettingRange::closed(1e-3, 1e4),
            "scans per second per UV inserted into the sensed maps (at most sensor.rate_hz)");
}

void UvOptions::describe(SettingList& l) {
  l.integer("count", count, "", SettingRange::closed(1, limits::kMaxUvs), "|N|, number of UVs")
      .real("max_speed_mps", maxSpeed, "m/s", SettingRange::upTo(limits::kMaxSpeed), "V_max: no UV moves faster")
      .real("capacity", capacity, "load units", SettingRange::upTo(limits::kMaxLoad), "C_max")
      .real("start_radius_m", startRadius, "m", SettingRange::upTo(limits::kMaxLength),
            "UVs start in this ball around the gateway")
      .real("start_spacing_m", startSpacing, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "minimum start distance between UVs")
      .real("body_radius_m", bodyRadius, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "UV body radius (collisions, clearance)");
}

void MissionOptions::describe(SettingList& l) {
  l.choice("schedule", schedule, kTargetScheduleNames,
           "batch: |M| targets at spawn_time_s; continuous: one every interval_s")
      .integer("targets", targetCount, "", SettingRange::closed(1, limits::kMaxTargets), "|M| (batch)")
      .real("interval_s", interval, "s", SettingRange::positive(), "between targets (continuous)")
      .real("load_min", loadMin, "load units", SettingRange::upTo(limits::kMaxLoad), "R_k ~ U(load_min, load_max)")
      .real("load_max", loadMax, "load units", SettingRange::upTo(limits::kMaxLoad), "upper end of the target load")
      .real("spawn_time_s", spawnTime, "s", SettingRange::nonNegative(), "targets appear from this time on")
      .real("pickup_distance_m", pickupDistance, "m", SettingRange::upTo(limits::kMaxLength),
            "a UV this close to a target loads from it")
      .real("transfer_rate", transferRate, "load units/s", SettingRange::upTo(limits::kMaxLoad),
            "loading rate at a target (Sec. V)")
      .real("station_distance_m", stationDistance, "m", SettingRange::upTo(limits::kMaxLength),
            "a UV this close to the station unloads at once")
      .real("target_margin_m", targetMargin, "m", SettingRange::closed(0.0, limits::kMaxLength),
            "targets are drawn this far inside the box")
      .real("target_broadcast_range_m", targetBroadcastRange, "m", SettingRange::upTo(limits::kMaxLength),
            "UVs hear a target within this range", "unlimited")
      .choice("completion", completion, kCompletionRuleNames, "when the mission counts as completed")
      .optionalPoint("gateway_m", gateway, "m", "center", "gateway position; center = the box centre")
      .optionalPoint("station_m", station, "m", "gateway", "unloading station; gateway = at the gateway");
}

void NetworkOptions::describe(SettingList& l) {
  l.real("range_m", commRange, "m", SettingRange::upTo(limits::kMaxLength),
         "D_n = W_max: two nodes can be linked only if closer")
      .choice("link_model", linkModel, kLinkModelNames,
              "disk: in range is linked (the paper); line_of_sight: and no wall between; multi_wall: COST 231 "
              "loss per wall against the free-space budget at range_m")
      .boolean("unknown_blocks_radio", unknownBlocksRadio, "never-observed map cells obstruct links too")
      .real("wall_loss_db", wallLossDb, "dB", SettingRange::closed(0.0, 200.0),
            "multi_wall: loss per wall crossed (COST 231 at 1.8 GHz: 3.4 light, 6.9 heavy)")
      .real("link_update_interval_s", linkUpdateInterval, "s", SettingRange::positive(),
            "each pair's link (a segment walk through the map) is recomputed at most this often");
}

void TimeOptions::describe(SettingList& l) {
  l.real("step_s", dt, "s", {0.0, 1.0, true, false}, "tau: control and simulation step")
      .real("timeout_s", timeout, "s", SettingRange::positive(), "a run stops here")
      .real("sample_interval_s", sampleInterval, "s", SettingRange::positive(), "between timeseries.csv rows")
      .real("uv_sample_interval_s", uvSampleInterval, "s", SettingRange::positive(), "between uvs.csv rows")
      .real("max_wall_s", maxWall, "s", SettingRange::nonNegative(),
            "wall-clock budget of a run: it ends there (end_reason wall_budget) and then depends on the machine; "
            "0 = none");
}

void Scenario::describe(SettingList& l) {
  l.integer("seed", seed, "", SettingRange::atLeast(0), "every random draw derives from this (at most 2^63 - 1)")
      .text("scheme", scheme, "control scheme (vmcs run --help lists them)");
  auto under = [&l](const char* section, auto& options) {
    SettingList sub = l.section(section);
    options.describe(sub);
  };
  under("world", world);
  under("uvs", uvs);
  under("mission", mission);
  under("network", network);
  under("time", time);
  under("sensor", sensor);
  under("faults", faults);
  under("stall", stall);
  schemeOptions.describe(l);
}

void Scenario::validate() const {
  SettingList l;
  // describe() binds to members; checkSettings only reads through the bindings.
  const_cast<Scenario&>(*this).describe(l);
  checkSettings(l);
  // The seed range of flags and files (a written scenario always reads back).
  if (seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw std::invalid_argument("seed: expected an integer in [0, 9223372036854775807], got " + std::to_string(seed));
  // Relations between fields.
  if (stall.window < 10.0 * time.dt)
    throw std::invalid_argument(
        "stall.window_s: expected at least 10 steps (10 x time.step_s = " + mapping::formatNumber(10.0 * time.dt) +
        " s), got " + mapping::formatNumber(stall.window));
  const mapping::Aabb b = box();
  if (world.bounds && ((b.size() - world.size).array().abs() > 1e-9 * b.size().array().max(1.0)).any())
    throw std::invalid_argument("world.size_m: expected the extent of world.bounds_m " +
                                mapping::formatPoint(b.size()) + " (or leave one of them out), got " +
                                mapping::formatPoint(world.size));
  if (mission.loadMax < mission.loadMin)
    throw std::invalid_argument("mission.load_max: expected >= mission.load_min (" + num(mission.loadMin) + "), got " +
                                num(mission.loadMax));
  // With a map, the box is known (and defaults fitted to it) only once the map is loaded.
  if (world.map.empty() || worldFitted) {
    const double side = b.size().minCoeff();
    if (2.0 * uvs.bodyRadius >= side)
      throw std::invalid_argument("uvs.body_radius_m: expected less than half the smallest world side (" +
                                  num(0.5 * side) + " m), got " + num(uvs.bodyRadius));
    if (2.0 * mission.targetMargin >= side)
      throw std::invalid_argument("mission.target_margin_m: expected less than half the smallest world side (" +
                                  num(0.5 * side) + " m), got " + num(mission.targetMargin));
    if (mission.gateway) requireInside("mission.gateway_m", *mission.gateway, b);
    if (mission.station) requireInside("mission.station_m", *mission.station, b);
  }
  if (time.timeout / time.dt > limits::kMaxSteps)
    throw std::invalid_argument("time.timeout_s: expected at most " + num(limits::kMaxSteps) +
                                " steps of time.step_s, got " + num(time.timeout / time.dt));
  if (mission.spawnTime >= time.timeout)
    throw std::invalid_argument("mission.spawn_time_s: expected less than time.timeout_s (" + num(time.timeout) +
                                "), got " + num(mission.spawnTime));
  if (time.sampleInterval < time.dt * (1 - 1e-9))
    throw std::invalid_argument("time.sample_interval_s: expected >= time.step_s (" + num(time.dt) + "), got " +
                                num(time.sampleInterval));
  if (time.uvSampleInterval < time.dt * (1 - 1e-9))
    throw std::invalid_argument("time.uv_sample_interval_s: expected >= time.step_s (" + num(time.dt) + "), got " +
                                num(time.uvSampleInterval));
  // Counts and products, in 64-bit arithmetic (limits.hpp): what would exhaust memory or run
  // for ever is refused here, not discovered mid-run.
  const double uvSteps = static_cast<double>(uvs.count) * (time.timeout / time.dt);
  if (uvSteps > limits::kMaxUvSteps)
    throw std::invalid_argument("time.timeout_s: expected uvs.count x steps (time.timeout_s / time.step_s) at most " +
                                num(limits::kMaxUvSteps) + ", got " + std::to_string(uvs.count) + " x " +
                                num(time.timeout / time.dt) + " = " + num(uvSteps) +
                                "; shorten the run or use fewer UVs");
  if (const std::uint64_t bytes = estimatedSeriesBytes(*this); bytes > limits::kMaxSeriesBytes)
    throw std::invalid_argument(
        "time.uv_sample_interval_s: expected time series of at most " +
        num(static_cast<double>(limits::kMaxSeriesBytes) / 1048576.0) + " MB in memory, got about " +
        num(static_cast<double>(bytes) / 1048576.0) + " MB (" + num(time.timeout / time.sampleInterval) +
        " timeseries.csv rows, " + std::to_string(uvs.count) + " x " + num(time.timeout / time.uvSampleInterval) +
        " uvs.csv rows); raise time.sample_interval_s or time.uv_sample_interval_s, or shorten time.timeout_s");
  const std::int64_t rays = std::int64_t{sensor.horizontalRays} * std::int64_t{sensor.verticalRays};
  if (rays > limits::kMaxRaysPerScan)
    throw std::invalid_argument("sensor.horizontal_rays: expected horizontal_rays x vertical_rays at most " +
                                std::to_string(limits::kMaxRaysPerScan) + " rays per scan, got " +
                                std::to_string(rays));
  if (sensor.enabled && std::int64_t{uvs.count} * rays > limits::kMaxUvRays)
    throw std::invalid_argument("sensor.horizontal_rays: expected uvs.count x rays per scan at most " +
                                std::to_string(limits::kMaxUvRays) + ", got " + std::to_string(uvs.count) + " x " +
                                std::to_string(rays));
  const std::int64_t targets = targetsInRun();
  if (targets > limits::kMaxTargets) {
    throw std::invalid_argument(
        "mission.interval_s: expected at most " + std::to_string(limits::kMaxTargets) +
        " targets in a run ((time.timeout_s - mission.spawn_time_s) / mission.interval_s + 1), got " +
        (targets == std::numeric_limits<std::int64_t>::max() ? std::string("more than 2^63")
                                                             : std::to_string(targets)) +
        "; raise mission.interval_s to at least " +
        num((time.timeout - mission.spawnTime) / static_cast<double>(limits::kMaxTargets - 1)));
  }
  if (std::int64_t{uvs.count} * targets > limits::kMaxUvTargetPairs)
    throw std::invalid_argument("uvs.count: expected uvs.count x targets in a run at most " +
                                std::to_string(limits::kMaxUvTargetPairs) + ", got " + std::to_string(uvs.count) +
                                " x " + std::to_string(targets));
  (void)faults.scheduledFailures(uvs.count);  // ids and times named in faults.failures_at_s
  schemeOptions.validate(*this);
}

std::uint64_t estimatedSeriesBytes(const Scenario& s) {
  // Rows as SeriesRecorder keeps them: a row every round(interval / step) steps, and the
  // heap block of a UV row's mapping levels (one small vector each).
  const double steps = std::floor(s.time.timeout / s.time.dt) + 1.0;
  const double every = std::max(1.0, std::round(s.time.sampleInterval / s.time.dt));
  const double uvEvery = std::max(1.0, std::round(s.time.uvSampleInterval / s.time.dt));
  const double rows = std::floor(steps / every) + 1.0;
  const double uvRows = static_cast<double>(s.uvs.count) * (std::floor(steps / uvEvery) + 1.0);
  constexpr double kLevelsHeap = 48.0;
  const double bytes =
      rows * static_cast<double>(sizeof(TimeSample)) + uvRows * (static_cast<double>(sizeof(UvSample)) + kLevelsHeap);
  return bytes >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(bytes);
}

std::int64_t Scenario::targetsInRun() const {
  if (mission.schedule == TargetSchedule::Batch) return mission.targetCount;
  const double n = std::floor((time.timeout - mission.spawnTime) / mission.interval) + 1.0;
  if (!(n < 9.2e18)) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(n);
}

mapping::Aabb Scenario::box() const { return world.bounds.value_or(mapping::Aabb{Vec3::Zero(), world.size}); }
void Scenario::setBox(const mapping::Aabb& b) {
  world.bounds = b;
  world.size = b.size();
}
Vec3 Scenario::gatewayPosition() const { return mission.gateway.value_or(box().center()); }
Vec3 Scenario::stationPosition() const { return mission.station.value_or(gatewayPosition()); }

const char* toString(CompletionRule r) { return nameOf(kCompletionRuleNames, r); }
const char* toString(TargetSchedule s) { return nameOf(kTargetScheduleNames, s); }
const char* toString(BoundaryMode b) { return nameOf(kBoundaryModeNames, b); }

}  // namespace vmcs::swarm
