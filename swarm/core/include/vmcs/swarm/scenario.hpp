#pragma once
/// @file
/// A mission scenario: every parameter of a run, with units and defaults.
/// The defaults are the embedded default scenario (`vmcs run` with no arguments).
/// Every field is declared once, in the describe() of its options struct (key, unit,
/// range, doc); reading, writing, checking and docs/scenario-reference.md follow from it.
/// A scheme's own options are blocks the scheme declares (scheme_options.hpp).

#include "vmcs/swarm/faults.hpp"
#include "vmcs/swarm/link_options.hpp"
#include "vmcs/swarm/ray_sensor_options.hpp"
#include "vmcs/swarm/scheme_options.hpp"
#include "vmcs/swarm/settings.hpp"
#include "vmcs/swarm/stall.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace vmcs::swarm {

/// How positions are kept inside the world box.
enum class BoundaryMode : std::uint8_t {
  Clamp,  ///< a move that would leave the box stops at its wall (the UV slides along it)
};
inline constexpr std::array<std::pair<BoundaryMode, const char*>, 1> kBoundaryModeNames{
    {{BoundaryMode::Clamp, "clamp"}}};

/// What a collision does to the UVs in it (UV-obstacle collision or UV-UV contact).
enum class CollisionResponse : std::uint8_t {
  Count,  ///< counted in summary.json, the UV flies on (bodies may overlap)
  Crash,  ///< the UV fails where it hit, as a fault fails it (faults.hpp): it stops, its load is lost
};
inline constexpr std::array<std::pair<CollisionResponse, const char*>, 2> kCollisionResponseNames{
    {{CollisionResponse::Count, "count"}, {CollisionResponse::Crash, "crash"}}};

/// When a mission counts as completed.
enum class CompletionRule : std::uint8_t {
  Delivered,     ///< every target empty and every carried unit unloaded at the station
  TargetsEmpty,  ///< every target empty (the paper's mission completion time)
};
inline constexpr std::array<std::pair<CompletionRule, const char*>, 2> kCompletionRuleNames{
    {{CompletionRule::Delivered, "delivered"}, {CompletionRule::TargetsEmpty, "targets_empty"}}};

/// How targets appear.
enum class TargetSchedule : std::uint8_t {
  Batch,       ///< `count` targets at `spawnTime` (Sec. V)
  Continuous,  ///< one target every `interval` from `spawnTime` until the timeout (Sec. V-E)
};
inline constexpr std::array<std::pair<TargetSchedule, const char*>, 2> kTargetScheduleNames{
    {{TargetSchedule::Batch, "batch"}, {TargetSchedule::Continuous, "continuous"}}};

/// The world frame is the map's own frame (open space: the box [0, size]). Every position
/// in a scenario, its outputs, recordings, renders and replays is in that frame, m.
struct WorldOptions {
  /// Box extent x, y, z, m: open space without `bounds` spans [0, size]; with `bounds` (or a
  /// map) it is bounds' extent, kept in step by Scenario::setBox().
  Vec3 size = Vec3(100.0, 100.0, 50.0);
  /// The world box, world frame, m; unset = the map's known bounds, or [0, size] in open
  /// space. With a map it crops the map or extends it (cells beyond the map are unknown).
  std::optional<mapping::Aabb> bounds;
  BoundaryMode boundary = BoundaryMode::Clamp;
  /// OctoMap file (.bt/.ot); empty = open space. A relative path is read relative to the
  /// scenario file's folder. Positions are in the map's frame.
  std::string map;
  bool unknownIsOccupied = true;  ///< how never-observed cells count: occupied (default) or free
  /// Gateway, station, UV starts and targets are placed at least this far (m) from any
  /// obstacle, beyond the UV body radius.
  double placementClearance = 1.0;
  /// What a collision does: count it (default), or crash the UVs in it.
  CollisionResponse onCollision = CollisionResponse::Count;
  /// Build occupancy from sensing (sensing_map.hpp): each UV's map and the station's.
  bool sensingMap = false;
  /// The map every sensed map starts from (.bt/.ot, relative to the scenario file); empty =
  /// all unknown.
  std::string sensingPrior;
  double sensingResolution = 0.0;  ///< m; 0 = the world map's resolution
  /// Scans per second per UV that go into the sensed maps (the sensor may scan faster for
  /// F_c; OctoMap's insertion costs about 2 ms per 64-ray scan of 16 m at 0.5 m).
  double sensingRate = 2.0;
  void describe(SettingList& l);
};

struct UvOptions {
  int count = 10;             ///< |N|, number of UVs
  double maxSpeed = 20.0;     ///< V_max, m/s: the simulator never moves a UV faster
  double capacity = 1720.0;   ///< C_max, load units
  double startRadius = 13.1;  ///< UVs start uniformly in a ball of this radius around the gateway, m
  double startSpacing = 1.0;  ///< minimum distance between start positions, m
  double bodyRadius = 0.5;    ///< UV body radius, m (kept inside the world box)
  void describe(SettingList& l);
};

struct MissionOptions {
  TargetSchedule schedule = TargetSchedule::Batch;
  int targetCount = 5;     ///< |M| for Batch
  double interval = 0.5;   ///< s between targets for Continuous
  double loadMin = 100.0;  ///< R_k ~ U(loadMin, loadMax), load units
  double loadMax = 500.0;
  double spawnTime = 2.0;         ///< s after start when targets appear
  double pickupDistance = 11.7;   ///< m: a UV this close to a target loads from it
  double transferRate = 100.0;    ///< load units/s (Sec. V)
  double stationDistance = 6.75;  ///< m: a UV this close to the station unloads at once
  double targetMargin = 2.0;      ///< m: targets are sampled this far inside the world box
  /// m: a UV hears a target's broadcast within this distance (+inf: everywhere).
  double targetBroadcastRange = std::numeric_limits<double>::infinity();
  CompletionRule completion = CompletionRule::Delivered;
  std::optional<Vec3> gateway;  ///< world frame, m; default: the centre of the world box (a map: fitted)
  std::optional<Vec3> station;  ///< world frame, m; default: at the gateway
  void describe(SettingList& l);
};

struct NetworkOptions {
  double commRange = 30.0;                ///< D_n = W_max, m: two nodes can be linked only if closer than this
  LinkModel linkModel = LinkModel::Disk;  ///< what else a link needs in a map (links.hpp)
  bool unknownBlocksRadio = false;        ///< never-observed cells obstruct links too
  double wallLossDb = 6.9;                ///< multi_wall: loss per wall, dB (COST 231 heavy wall)
  double linkUpdateInterval = 0.1;        ///< s: each pair's link is recomputed at most this often
  /// The link table's options.
  [[nodiscard]] LinkOptions linkOptions() const {
    return {linkModel, commRange, unknownBlocksRadio, wallLossDb, linkUpdateInterval};
  }
  void describe(SettingList& l);
};

struct TimeOptions {
  double dt = 0.01;               ///< tau, s: control and simulation step (Sec. V: 10 ms)
  double timeout = 60.0;          ///< s: a run stops here (Sec. V: 60 s)
  double sampleInterval = 0.1;    ///< s between rows of timeseries.csv
  double uvSampleInterval = 0.1;  ///< s between rows (per UV) of uvs.csv
  /// s of wall-clock time a run may take (0: no limit). A run that reaches it ends there
  /// (end_reason wall_budget, not completed); its result then depends on the machine.
  double maxWall = 0.0;
  void describe(SettingList& l);
};

struct Scenario;
/// Bytes the run's time series would hold at the end of its time limit: timeseries.csv rows
/// (one per time.sample_interval_s) and uvs.csv rows (one per UV per time.uv_sample_interval_s)
/// as the simulator keeps them in memory. validate() bounds it (limits::kMaxSeriesBytes).
[[nodiscard]] std::uint64_t estimatedSeriesBytes(const Scenario& s);

/// A whole run.
struct Scenario {
  std::uint64_t seed = 1;       ///< every random draw derives from this
  std::string scheme = "vmcs";  ///< control scheme name (SchemeRegistry; `vmcs run --help` lists them)
  WorldOptions world;
  UvOptions uvs;
  MissionOptions mission;
  NetworkOptions network;
  TimeOptions time;
  RaySensorOptions sensor;  ///< obstacle sensing (worlds with obstacles only)
  FaultOptions faults;      ///< injected faults (none by default)
  StallOptions stall;       ///< what counts as a stalled UV (reported for every scheme)
  /// Decisions taken when the scenario was fitted to its map (fit.hpp), one line each; not a
  /// setting: written as comments at the top of scenario.yaml.
  std::vector<std::string> fitted;
  /// Keys the user set one by one (a flag, Python, a sweep's parameters: setScenarioKey),
  /// whatever their value: the fit never changes them, even when one equals its default. A
  /// scenario file's keys are not recorded here: a file vmcs wrote lists every key, so in a
  /// file a value equal to its default is left to the fit. Not a setting.
  std::set<std::string> userSet;
  /// Whether the user gave @p key (userSet).
  [[nodiscard]] bool userGave(const std::string& key) const { return userSet.count(key) != 0; }
  /// True once the world box is known and the scenario fitted to it (makeEnvironment). With
  /// a map and before that, validate() leaves out what depends on the box.
  bool worldFitted = false;
  /// The schemes' own options (VMCS gains, the centralized delay model, OMPL routes),
  /// one block per section; see options().
  OptionBlocks schemeOptions;

  /// The options block of type T (T::kSection), made with its defaults if absent.
  template <class T>
  [[nodiscard]] T& options() {
    return schemeOptions.get<T>();
  }
  /// The options block of type T, or T's defaults if the scenario has none.
  template <class T>
  [[nodiscard]] const T& options() const {
    return schemeOptions.get<T>();
  }

  /// Declares every setting of the scenario (core fields, then each options block) bound
  /// to this object.
  void describe(SettingList& l);
  /// Throws std::invalid_argument("field: expected ..., got ...") on the first invalid value.
  void validate() const;
  /// Targets a run can spawn: |M| for a batch; for a continuous schedule one every
  /// interval_s from spawn_time_s to the timeout (INT64_MAX when that does not fit).
  [[nodiscard]] std::int64_t targetsInRun() const;
  /// The world box, world frame, m: world.bounds, or [0, world.size].
  [[nodiscard]] mapping::Aabb box() const;
  /// Sets world.bounds to @p b and world.size to its extent.
  void setBox(const mapping::Aabb& b);
  /// Gateway, world frame, m: mission.gateway_m, or the box centre.
  [[nodiscard]] Vec3 gatewayPosition() const;
  [[nodiscard]] Vec3 stationPosition() const;
};

[[nodiscard]] const char* toString(CompletionRule r);
[[nodiscard]] const char* toString(TargetSchedule s);
[[nodiscard]] const char* toString(BoundaryMode b);

}  // namespace vmcs::swarm
