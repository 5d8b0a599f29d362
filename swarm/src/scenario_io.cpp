#include "vmcs/swarm/scenario_io.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <type_traits>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace vmcs::swarm {

namespace {

class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& expected, const YAML::Node& got) const {
    fail(field, expected, describe(got));
  }
  [[noreturn]] void fail(const std::string& field, const std::string& expected, const std::string& got) const {
    throw ScenarioError(origin_ + ": " + field + ": expected " + expected + ", got " + got);
  }

  static std::string describe(const YAML::Node& n) {
    if (!n.IsDefined() || n.IsNull()) return "nothing";
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    return "a mapping";
  }

  /// Checks @p node is a mapping whose keys are all in @p allowed.
  void keys(const YAML::Node& node, const std::string& path, const std::set<std::string>& allowed) const {
    if (node.IsNull()) return;  // "section:" with every key commented out
    if (!node.IsMap()) fail(path.empty() ? "(top level)" : path, "a mapping of keys", node);
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      if (allowed.count(k) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        throw ScenarioError(origin_ + ": " + join(path, k) + ": unknown key (expected one of: " + list + ")");
      }
    }
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  void number(const YAML::Node& parent, const std::string& path, const char* key, double& out) const {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string field = join(path, key);
    out = toNumber(n, field);
  }

  double toNumber(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(field, "a number", n);
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, "a number", n);
    }
    if (!std::isfinite(v)) fail(field, "a finite number", n);
    return v;
  }

  template <class Int>
  void integer(const YAML::Node& parent, const std::string& path, const char* key, Int& out, long long lo,
               long long hi) const {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string field = join(path, key);
    const std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!n.IsScalar()) fail(field, expected, n);
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail(field, expected, n);
    }
    if (v < lo || v > hi) fail(field, expected, n);
    out = static_cast<Int>(v);
  }

  void boolean(const YAML::Node& parent, const std::string& path, const char* key, bool& out) const {
    const YAML::Node n = parent[key];
    if (!n) return;
    if (!n.IsScalar()) fail(join(path, key), "true or false", n);
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(join(path, key), "true or false", n);
    }
  }

  std::string choice(const YAML::Node& n, const std::string& field, const std::set<std::string>& options) const {
    std::string list;
    for (const auto& a : options) list += (list.empty() ? "" : " or ") + a;
    if (!n.IsScalar() || options.count(n.Scalar()) == 0) fail(field, "one of " + list, n);
    return n.Scalar();
  }

  Vec3 vec3(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence() || n.size() != 3) fail(field, "a list of 3 numbers [x, y, z]", n);
    Vec3 v;
    for (std::size_t k = 0; k < 3; ++k) v[static_cast<Eigen::Index>(k)] = toNumber(n[k], field + "[" + std::to_string(k) + "]");
    return v;
  }

  const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

void readScenario(const YAML::Node& root, const Reader& r, Scenario& s) {
  if (!root || root.IsNull()) return;  // an empty file is the default scenario
  r.keys(root, "", {"seed", "scheme", "world", "uvs", "mission", "network", "time", "vmcs", "sensor", "routes"});
  r.integer(root, "", "seed", s.seed, 0, std::numeric_limits<long long>::max());
  if (const auto n = root["scheme"]) {
    if (!n.IsScalar() || n.Scalar().empty()) r.fail("scheme", "a scheme name", n);
    s.scheme = n.Scalar();
  }
  if (const auto w = root["world"]) {
    r.keys(w, "world", {"size_m", "boundary", "map", "unknown", "placement_clearance_m"});
    if (w["size_m"]) s.world.size = r.vec3(w["size_m"], "world.size_m");
    if (w["boundary"]) (void)r.choice(w["boundary"], "world.boundary", {"clamp"});
    if (const auto m = w["map"]) {
      if (m.IsNull()) s.world.map.clear();
      else if (!m.IsScalar()) r.fail("world.map", "a file name (.bt or .ot)", m);
      else s.world.map = m.Scalar();
    }
    if (w["unknown"]) s.world.unknownIsOccupied = r.choice(w["unknown"], "world.unknown", {"occupied", "free"}) == "occupied";
    r.number(w, "world", "placement_clearance_m", s.world.placementClearance);
  }
  if (const auto u = root["uvs"]) {
    r.keys(u, "uvs", {"count", "max_speed_mps", "capacity", "start_radius_m", "start_spacing_m", "body_radius_m"});
    r.integer(u, "uvs", "count", s.uvs.count, 1, 100000);
    r.number(u, "uvs", "max_speed_mps", s.uvs.maxSpeed);
    r.number(u, "uvs", "capacity", s.uvs.capacity);
    r.number(u, "uvs", "start_radius_m", s.uvs.startRadius);
    r.number(u, "uvs", "start_spacing_m", s.uvs.startSpacing);
    r.number(u, "uvs", "body_radius_m", s.uvs.bodyRadius);
  }
  if (const auto m = root["mission"]) {
    r.keys(m, "mission", {"schedule", "targets", "interval_s", "load_min", "load_max", "spawn_time_s",
                          "pickup_distance_m", "transfer_rate", "station_distance_m", "target_margin_m", "target_broadcast_range_m",
                          "completion", "gateway_m", "station_m"});
    if (m["schedule"]) {
      s.mission.schedule = r.choice(m["schedule"], "mission.schedule", {"batch", "continuous"}) == "batch"
                               ? TargetSchedule::Batch
                               : TargetSchedule::Continuous;
    }
    r.integer(m, "mission", "targets", s.mission.targetCount, 1, 100000);
    r.number(m, "mission", "interval_s", s.mission.interval);
    r.number(m, "mission", "load_min", s.mission.loadMin);
    r.number(m, "mission", "load_max", s.mission.loadMax);
    r.number(m, "mission", "spawn_time_s", s.mission.spawnTime);
    r.number(m, "mission", "pickup_distance_m", s.mission.pickupDistance);
    r.number(m, "mission", "transfer_rate", s.mission.transferRate);
    r.number(m, "mission", "station_distance_m", s.mission.stationDistance);
    r.number(m, "mission", "target_margin_m", s.mission.targetMargin);
    if (const auto b = m["target_broadcast_range_m"]) {
      if (b.IsScalar() && b.Scalar() == "unlimited") s.mission.targetBroadcastRange = std::numeric_limits<double>::infinity();
      else s.mission.targetBroadcastRange = r.toNumber(b, "mission.target_broadcast_range_m");
    }
    if (m["completion"]) {
      s.mission.completion = r.choice(m["completion"], "mission.completion", {"delivered", "targets_empty"}) == "delivered"
                                 ? CompletionRule::Delivered
                                 : CompletionRule::TargetsEmpty;
    }
    if (const auto g = m["gateway_m"]) {
      if (g.IsScalar() && g.Scalar() == "center") s.mission.gateway.reset();
      else if (g.IsSequence()) s.mission.gateway = r.vec3(g, "mission.gateway_m");
      else r.fail("mission.gateway_m", "'center' or a list of 3 numbers [x, y, z]", g);
    }
    if (const auto st = m["station_m"]) {
      if (st.IsScalar() && st.Scalar() == "gateway") s.mission.station.reset();
      else if (st.IsSequence()) s.mission.station = r.vec3(st, "mission.station_m");
      else r.fail("mission.station_m", "'gateway' or a list of 3 numbers [x, y, z]", st);
    }
  }
  if (const auto n = root["network"]) {
    r.keys(n, "network", {"range_m", "delay"});
    r.number(n, "network", "range_m", s.network.commRange);
    if (const auto d = n["delay"]) {
      r.keys(d, "network.delay", {"model", "one_hop_s", "contenders", "cw_min", "max_backoff_stage", "slot_s", "sifs_s",
                                  "difs_s", "bit_rate_bps", "payload_bits"});
      if (d["model"]) {
        const std::string m = r.choice(d["model"], "network.delay.model", {"none", "fixed", "bianchi"});
        s.network.delayModel = m == "none" ? DelayModel::None : (m == "fixed" ? DelayModel::Fixed : DelayModel::Bianchi);
      }
      r.number(d, "network.delay", "one_hop_s", s.network.fixedOneHop);
      r.integer(d, "network.delay", "contenders", s.network.contenders, 0, 1000000);
      r.integer(d, "network.delay", "cw_min", s.network.bianchi.cwMin, 1, 1 << 20);
      r.integer(d, "network.delay", "max_backoff_stage", s.network.bianchi.maxBackoffStage, 0, 16);
      r.number(d, "network.delay", "slot_s", s.network.bianchi.slot);
      r.number(d, "network.delay", "sifs_s", s.network.bianchi.sifs);
      r.number(d, "network.delay", "difs_s", s.network.bianchi.difs);
      r.number(d, "network.delay", "bit_rate_bps", s.network.bianchi.bitRate);
      r.number(d, "network.delay", "payload_bits", s.network.bianchi.payloadBits);
    }
  }
  if (const auto t = root["time"]) {
    r.keys(t, "time", {"step_s", "timeout_s", "sample_interval_s", "uv_sample_interval_s"});
    r.number(t, "time", "step_s", s.time.dt);
    r.number(t, "time", "timeout_s", s.time.timeout);
    r.number(t, "time", "sample_interval_s", s.time.sampleInterval);
    r.number(t, "time", "uv_sample_interval_s", s.time.uvSampleInterval);
  }
  if (const auto ro = root["routes"]) {
    r.keys(ro, "routes", {"planner", "time_budget_s", "simplify", "planning_time_as_delay", "params"});
    if (const auto p = ro["planner"]) {
      if (!p.IsScalar() || p.Scalar().empty()) r.fail("routes.planner", "an OMPL planner name", p);
      s.routes.planner = p.Scalar();
    }
    r.number(ro, "routes", "time_budget_s", s.routes.timeBudget);
    r.boolean(ro, "routes", "simplify", s.routes.simplify);
    r.boolean(ro, "routes", "planning_time_as_delay", s.routes.planningTimeAsDelay);
    if (const auto pm = ro["params"]) {
      if (pm.IsNull()) {
        s.routes.params.clear();
      } else {
        if (!pm.IsMap()) r.fail("routes.params", "a mapping of OMPL parameter names to values", pm);
        for (const auto& kv : pm) {
          if (!kv.second.IsScalar()) r.fail("routes.params." + kv.first.as<std::string>(), "a scalar value", kv.second);
          s.routes.params[kv.first.as<std::string>()] = kv.second.Scalar();
        }
      }
    }
  }
  if (const auto se = root["sensor"]) {
    r.keys(se, "sensor", {"enabled", "pattern", "horizontal_rays", "vertical_rays", "fov_horizontal_deg", "fov_vertical_deg",
                          "range_m", "rate_hz", "noise_std_m", "reference_rays"});
    RaySensorOptions& o = s.sensor;
    r.boolean(se, "sensor", "enabled", o.enabled);
    if (se["pattern"]) o.pattern = r.choice(se["pattern"], "sensor.pattern", {"grid", "sphere"});
    r.integer(se, "sensor", "horizontal_rays", o.horizontalRays, 1, 100000);
    r.integer(se, "sensor", "vertical_rays", o.verticalRays, 1, 100000);
    r.number(se, "sensor", "fov_horizontal_deg", o.fovHorizontalDeg);
    r.number(se, "sensor", "fov_vertical_deg", o.fovVerticalDeg);
    r.number(se, "sensor", "range_m", o.range);
    r.number(se, "sensor", "rate_hz", o.rateHz);
    r.number(se, "sensor", "noise_std_m", o.noiseStd);
    r.number(se, "sensor", "reference_rays", o.referenceRays);
  }
  if (const auto v = root["vmcs"]) {
    r.keys(v, "vmcs", {"collision_range_m", "collision_range_per_comm_range", "mission_range_m", "gain_collision", "gain_mission", "gain_network",
                       "load_threshold_fraction", "station_exponent_cap", "collision_min_distance_m", "max_next_hops",
                       "gateway_reconnect_probability", "max_hop_count", "strain_ratio", "return_when_idle", "full_ignores_targets", "mappings", "tx_power"});
    PotentialOptions& p = s.vmcs.potentials;
    r.number(v, "vmcs", "collision_range_m", p.collisionRange);
    r.number(v, "vmcs", "collision_range_per_comm_range", s.vmcs.collisionRangeFraction);
    r.number(v, "vmcs", "mission_range_m", p.missionRange);
    r.number(v, "vmcs", "gain_collision", p.gainCollision);
    r.number(v, "vmcs", "gain_mission", p.gainMission);
    r.number(v, "vmcs", "gain_network", p.gainNetwork);
    r.number(v, "vmcs", "load_threshold_fraction", p.thresholdFraction);
    r.number(v, "vmcs", "station_exponent_cap", p.stationExponentCap);
    r.number(v, "vmcs", "collision_min_distance_m", p.collisionMinDistance);
    r.integer(v, "vmcs", "max_next_hops", s.vmcs.topology.maxNextHops, 1, kMaxNextHopsCapacity);
    r.number(v, "vmcs", "gateway_reconnect_probability", s.vmcs.topology.gatewayReconnectProbability);
    r.integer(v, "vmcs", "max_hop_count", s.vmcs.topology.maxHopCount, 2, 1000000);
    r.number(v, "vmcs", "strain_ratio", s.vmcs.topology.strainRatio);
    r.boolean(v, "vmcs", "return_when_idle", s.vmcs.returnWhenIdle);
    r.boolean(v, "vmcs", "full_ignores_targets", s.vmcs.fullIgnoresTargets);
    if (const auto ms = v["mappings"]) {
      if (!ms.IsSequence()) r.fail("vmcs.mappings", "a list of mapping names (tx_power)", ms);
      s.vmcs.extraMappings.clear();
      for (std::size_t k = 0; k < ms.size(); ++k) {
        s.vmcs.extraMappings.push_back(r.choice(ms[k], "vmcs.mappings[" + std::to_string(k) + "]", {"tx_power"}));
      }
    }
    if (const auto tp = v["tx_power"]) {
      r.keys(tp, "vmcs.tx_power", {"min_dbm", "max_dbm", "saturation"});
      r.number(tp, "vmcs.tx_power", "min_dbm", s.vmcs.txPower.minDbm);
      r.number(tp, "vmcs.tx_power", "max_dbm", s.vmcs.txPower.maxDbm);
      r.number(tp, "vmcs.tx_power", "saturation", s.vmcs.txPower.saturation);
    }
  }
}

}  // namespace

Scenario parseScenario(const std::string& yamlText, const std::string& origin) {
  Scenario s;
  YAML::Node root;
  try {
    root = YAML::Load(yamlText);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + "): " + e.msg);
  }
  const Reader r(origin);
  readScenario(root, r, s);
  s.syncDerived();
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(origin + ": " + e.what());
  }
  return s;
}

Scenario loadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open scenario file (expected a readable YAML file)");
  std::ostringstream text;
  text << in.rdbuf();
  Scenario s = parseScenario(text.str(), path);
  // A map named in a scenario file is relative to that file's folder.
  if (!s.world.map.empty() && std::filesystem::path(s.world.map).is_relative()) {
    s.world.map = (std::filesystem::path(path).parent_path() / s.world.map).lexically_normal().string();
  }
  return s;
}

/// Shortest text that parses back to exactly @p v (so scenario.yaml reproduces a run).
std::string exact(double v) {
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

std::string dumpScenario(const Scenario& s) {
  YAML::Emitter e;
  auto vec = [&](const Vec3& v) {
    e << YAML::Flow << YAML::BeginSeq << exact(v.x()) << exact(v.y()) << exact(v.z()) << YAML::EndSeq;
  };
  auto kv = [&](const char* k, auto v, const char* comment) {
    if constexpr (std::is_same_v<decltype(v), double>) {
      e << YAML::Key << k << YAML::Value << exact(v);
    } else {
      e << YAML::Key << k << YAML::Value << v;
    }
    if (comment != nullptr && comment[0] != '\0') e << YAML::Comment(comment);
  };
  e << YAML::Comment("vmcs scenario; units in the key names (_m metres, _s seconds, _mps m/s)");
  e << YAML::BeginMap;
  kv("seed", s.seed, "every random draw derives from this");
  kv("scheme", s.scheme, "control scheme");
  e << YAML::Key << "world" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "size_m" << YAML::Value;
  vec(s.world.size);
  e << YAML::Comment("box extent x, y, z");
  kv("boundary", toString(s.world.boundary), "a move leaving the box stops at its wall");
  e << YAML::Key << "map" << YAML::Value;
  if (s.world.map.empty()) e << YAML::Null; else e << s.world.map;
  e << YAML::Comment("OctoMap .bt/.ot; empty = open space");
  kv("unknown", s.world.unknownIsOccupied ? "occupied" : "free", "never-observed cells count as");
  kv("placement_clearance_m", s.world.placementClearance, "starts/targets this far from obstacles");
  e << YAML::EndMap;
  e << YAML::Key << "uvs" << YAML::Value << YAML::BeginMap;
  kv("count", s.uvs.count, "|N|");
  kv("max_speed_mps", s.uvs.maxSpeed, "V_max");
  kv("capacity", s.uvs.capacity, "C_max, load units");
  kv("start_radius_m", s.uvs.startRadius, "UVs start in this ball around the gateway");
  kv("start_spacing_m", s.uvs.startSpacing, "minimum start distance between UVs");
  kv("body_radius_m", s.uvs.bodyRadius, "");
  e << YAML::EndMap;
  e << YAML::Key << "mission" << YAML::Value << YAML::BeginMap;
  kv("schedule", toString(s.mission.schedule), "batch | continuous");
  kv("targets", s.mission.targetCount, "|M| (batch)");
  kv("interval_s", s.mission.interval, "between targets (continuous)");
  kv("load_min", s.mission.loadMin, "R_k ~ U(load_min, load_max)");
  kv("load_max", s.mission.loadMax, "");
  kv("spawn_time_s", s.mission.spawnTime, "targets appear at");
  kv("pickup_distance_m", s.mission.pickupDistance, "");
  kv("transfer_rate", s.mission.transferRate, "load units/s");
  kv("station_distance_m", s.mission.stationDistance, "");
  kv("target_margin_m", s.mission.targetMargin, "targets this far inside the box");
  e << YAML::Key << "target_broadcast_range_m" << YAML::Value;
  if (std::isfinite(s.mission.targetBroadcastRange)) e << exact(s.mission.targetBroadcastRange); else e << "unlimited";
  e << YAML::Comment("UVs hear targets within this range");
  kv("completion", toString(s.mission.completion), "delivered | targets_empty");
  e << YAML::Key << "gateway_m" << YAML::Value;
  if (s.mission.gateway) vec(*s.mission.gateway); else e << "center";
  e << YAML::Key << "station_m" << YAML::Value;
  if (s.mission.station) vec(*s.mission.station); else e << "gateway";
  e << YAML::EndMap;
  e << YAML::Key << "network" << YAML::Value << YAML::BeginMap;
  kv("range_m", s.network.commRange, "D_n = W_max");
  e << YAML::Key << "delay" << YAML::Value << YAML::BeginMap;
  kv("model", toString(s.network.delayModel), "centralized command delay t_onehop: none | fixed | bianchi (802.11 DCF)");
  kv("one_hop_s", s.network.fixedOneHop, "t_onehop for model fixed");
  kv("contenders", s.network.contenders, "stations on the channel; 0 = UVs + station");
  kv("cw_min", s.network.bianchi.cwMin, "Bianchi 2000, Table II");
  kv("max_backoff_stage", s.network.bianchi.maxBackoffStage, "");
  kv("slot_s", s.network.bianchi.slot, "");
  kv("sifs_s", s.network.bianchi.sifs, "");
  kv("difs_s", s.network.bianchi.difs, "");
  kv("bit_rate_bps", s.network.bianchi.bitRate, "");
  kv("payload_bits", s.network.bianchi.payloadBits, "");
  e << YAML::EndMap;
  e << YAML::EndMap;
  e << YAML::Key << "time" << YAML::Value << YAML::BeginMap;
  kv("step_s", s.time.dt, "tau");
  kv("timeout_s", s.time.timeout, "");
  kv("sample_interval_s", s.time.sampleInterval, "timeseries.csv rows");
  kv("uv_sample_interval_s", s.time.uvSampleInterval, "uvs.csv rows");
  e << YAML::EndMap;
  e << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap;
  kv("enabled", s.sensor.enabled, "ray-cast obstacle sensing (maps only)");
  kv("pattern", s.sensor.pattern, "grid | sphere");
  kv("horizontal_rays", s.sensor.horizontalRays, "");
  kv("vertical_rays", s.sensor.verticalRays, "");
  kv("fov_horizontal_deg", s.sensor.fovHorizontalDeg, "");
  kv("fov_vertical_deg", s.sensor.fovVerticalDeg, "");
  kv("range_m", s.sensor.range, "0 = D_c");
  kv("rate_hz", s.sensor.rateHz, "scans per second per UV");
  kv("noise_std_m", s.sensor.noiseStd, "Gaussian range noise");
  kv("reference_rays", s.sensor.referenceRays, "total hit weight of a surface filling the view");
  e << YAML::EndMap;
  e << YAML::Key << "routes" << YAML::Value << YAML::BeginMap;
  kv("planner", s.routes.planner, "scheme centralized-ompl: OMPL planner");
  kv("time_budget_s", s.routes.timeBudget, "planning time per route");
  kv("simplify", s.routes.simplify, "");
  kv("planning_time_as_delay", s.routes.planningTimeAsDelay, "wall-clock: not reproducible when on");
  e << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : s.routes.params) e << YAML::Key << k << YAML::Value << v;
  e << YAML::EndMap;
  e << YAML::EndMap;
  const PotentialOptions& p = s.vmcs.potentials;
  e << YAML::Key << "vmcs" << YAML::Value << YAML::BeginMap;
  kv("collision_range_m", p.collisionRange, "D_c (eq. 3)");
  kv("collision_range_per_comm_range", s.vmcs.collisionRangeFraction, "> 0: D_c = this x network.range_m (collision_range_m is then derived)");
  kv("mission_range_m", p.missionRange, "D_m (eq. 5)");
  kv("gain_collision", p.gainCollision, "G_c (eq. 2)");
  kv("gain_mission", p.gainMission, "G_m");
  kv("gain_network", p.gainNetwork, "G_n");
  kv("load_threshold_fraction", p.thresholdFraction, "C_thresh / C_max (eq. 6)");
  kv("station_exponent_cap", p.stationExponentCap, "cap of C_i - C_thresh in exp()");
  kv("collision_min_distance_m", p.collisionMinDistance, "eq. 3 floor at zero distance");
  kv("max_next_hops", s.vmcs.topology.maxNextHops, "|H| limit");
  kv("gateway_reconnect_probability", s.vmcs.topology.gatewayReconnectProbability, "per loop");
  kv("max_hop_count", s.vmcs.topology.maxHopCount, "cap of c");
  kv("strain_ratio", s.vmcs.topology.strainRatio, "kappa in Alg. 1 line 4");
  kv("return_when_idle", s.vmcs.returnWhenIdle, "idle loaded UVs head home");
  kv("full_ignores_targets", s.vmcs.fullIgnoresTargets, "a full UV is not attracted by targets");
  e << YAML::Key << "mappings" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& m : s.vmcs.extraMappings) e << m;
  e << YAML::EndSeq << YAML::Comment("non-movement mappings besides move: tx_power");
  e << YAML::Key << "tx_power" << YAML::Value << YAML::BeginMap;
  kv("min_dbm", s.vmcs.txPower.minDbm, "");
  kv("max_dbm", s.vmcs.txPower.maxDbm, "");
  kv("saturation", s.vmcs.txPower.saturation, "|A| giving max_dbm");
  e << YAML::EndMap;
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace vmcs::swarm
