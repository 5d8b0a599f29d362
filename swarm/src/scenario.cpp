#include "vmcs/swarm/scenario.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vmcs::swarm {

namespace {
std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
void requirePositive(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0.0))
    throw std::invalid_argument(std::string(field) + ": expected a finite number > 0, got " + num(v));
}
void requireNonNegative(const char* field, double v) {
  if (!std::isfinite(v) || v < 0.0)
    throw std::invalid_argument(std::string(field) + ": expected a finite number >= 0, got " + num(v));
}
void requireRange(const char* field, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw std::invalid_argument(std::string(field) + ": expected a number in [" + num(lo) + ", " + num(hi) +
                                "], got " + num(v));
}
void requireInside(const char* field, const Vec3& p, const Vec3& size) {
  if (!p.allFinite() || (p.array() < 0.0).any() || (p.array() > size.array()).any()) {
    std::ostringstream os;
    os << field << ": expected a point inside the world box [0, " << size.x() << "] x [0, " << size.y()
       << "] x [0, " << size.z() << "] m, got [" << p.x() << ", " << p.y() << ", " << p.z() << "]";
    throw std::invalid_argument(os.str());
  }
}
}  // namespace

void Scenario::syncDerived() {
  vmcs.potentials.commRange = network.commRange;
  if (vmcs.collisionRangeFraction > 0.0) vmcs.potentials.collisionRange = vmcs.collisionRangeFraction * network.commRange;
  vmcs.potentials.capacity = uvs.capacity;
  vmcs.move.maxSpeed = uvs.maxSpeed;
}

void Scenario::validate() const {
  for (int k = 0; k < 3; ++k) requirePositive("world.size_m", world.size[k]);
  requireNonNegative("world.placement_clearance_m", world.placementClearance);
  if (sensor.horizontalRays < 1 || sensor.horizontalRays > 100000)
    throw std::invalid_argument("sensor.horizontal_rays: expected an integer in [1, 100000], got " + std::to_string(sensor.horizontalRays));
  if (sensor.verticalRays < 1 || sensor.verticalRays > 100000)
    throw std::invalid_argument("sensor.vertical_rays: expected an integer in [1, 100000], got " + std::to_string(sensor.verticalRays));
  if (sensor.pattern != "grid" && sensor.pattern != "sphere")
    throw std::invalid_argument("sensor.pattern: expected grid or sphere, got '" + sensor.pattern + "'");
  requireRange("sensor.fov_horizontal_deg", sensor.fovHorizontalDeg, 1e-6, 360.0);
  requireRange("sensor.fov_vertical_deg", sensor.fovVerticalDeg, 0.0, 180.0);
  requireNonNegative("sensor.range_m", sensor.range);
  requireRange("sensor.rate_hz", sensor.rateHz, 1e-3, 1e4);
  requireNonNegative("sensor.noise_std_m", sensor.noiseStd);
  requirePositive("sensor.reference_rays", sensor.referenceRays);
  if (uvs.count < 1) throw std::invalid_argument("uvs.count: expected an integer >= 1, got " + std::to_string(uvs.count));
  if (uvs.count > 100000) throw std::invalid_argument("uvs.count: expected at most 100000, got " + std::to_string(uvs.count));
  requirePositive("uvs.max_speed_mps", uvs.maxSpeed);
  requirePositive("uvs.capacity", uvs.capacity);
  requirePositive("uvs.start_radius_m", uvs.startRadius);
  requireNonNegative("uvs.start_spacing_m", uvs.startSpacing);
  requireNonNegative("uvs.body_radius_m", uvs.bodyRadius);
  if (2.0 * uvs.bodyRadius >= world.size.minCoeff())
    throw std::invalid_argument("uvs.body_radius_m: expected less than half the smallest world side, got " + num(uvs.bodyRadius));
  if (mission.schedule == TargetSchedule::Batch && mission.targetCount < 1)
    throw std::invalid_argument("mission.targets: expected an integer >= 1, got " + std::to_string(mission.targetCount));
  if (mission.targetCount > 100000)
    throw std::invalid_argument("mission.targets: expected at most 100000, got " + std::to_string(mission.targetCount));
  requirePositive("mission.interval_s", mission.interval);
  requirePositive("mission.load_min", mission.loadMin);
  requirePositive("mission.load_max", mission.loadMax);
  if (mission.loadMax < mission.loadMin)
    throw std::invalid_argument("mission.load_max: expected >= mission.load_min (" + num(mission.loadMin) + "), got " + num(mission.loadMax));
  requireNonNegative("mission.spawn_time_s", mission.spawnTime);
  requirePositive("mission.pickup_distance_m", mission.pickupDistance);
  requirePositive("mission.transfer_rate", mission.transferRate);
  requirePositive("mission.station_distance_m", mission.stationDistance);
  requireNonNegative("mission.target_margin_m", mission.targetMargin);
  if (std::isnan(mission.targetBroadcastRange) || !(mission.targetBroadcastRange > 0.0))
    throw std::invalid_argument("mission.target_broadcast_range_m: expected a number > 0 or 'unlimited', got " + num(mission.targetBroadcastRange));
  if (2.0 * mission.targetMargin >= world.size.minCoeff())
    throw std::invalid_argument("mission.target_margin_m: expected less than half the smallest world side, got " + num(mission.targetMargin));
  if (mission.gateway) requireInside("mission.gateway_m", *mission.gateway, world.size);
  if (mission.station) requireInside("mission.station_m", *mission.station, world.size);
  requirePositive("network.range_m", network.commRange);
  requireRange("routes.time_budget_s", routes.timeBudget, 1e-3, 60.0);
  if (routes.planner.empty()) throw std::invalid_argument("routes.planner: expected an OMPL planner name");
  requireNonNegative("network.delay.one_hop_s", network.fixedOneHop);
  if (network.contenders < 0) throw std::invalid_argument("network.delay.contenders: expected an integer >= 0, got " + std::to_string(network.contenders));
  if (network.bianchi.cwMin < 1) throw std::invalid_argument("network.delay.cw_min: expected an integer >= 1");
  if (network.bianchi.maxBackoffStage < 0 || network.bianchi.maxBackoffStage > 16) throw std::invalid_argument("network.delay.max_backoff_stage: expected an integer in [0, 16]");
  requirePositive("network.delay.slot_s", network.bianchi.slot);
  requirePositive("network.delay.bit_rate_bps", network.bianchi.bitRate);
  requirePositive("network.delay.payload_bits", network.bianchi.payloadBits);
  requirePositive("time.step_s", time.dt);
  if (time.dt > 1.0) throw std::invalid_argument("time.step_s: expected at most 1 s, got " + num(time.dt));
  requirePositive("time.timeout_s", time.timeout);
  if (time.timeout / time.dt > 1e9) throw std::invalid_argument("time.timeout_s: expected at most 1e9 steps, got " + num(time.timeout / time.dt));
  if (mission.spawnTime >= time.timeout)
    throw std::invalid_argument("mission.spawn_time_s: expected less than time.timeout_s (" + num(time.timeout) + "), got " + num(mission.spawnTime));
  requirePositive("time.sample_interval_s", time.sampleInterval);
  requirePositive("time.uv_sample_interval_s", time.uvSampleInterval);
  if (time.sampleInterval < time.dt * (1 - 1e-9))
    throw std::invalid_argument("time.sample_interval_s: expected >= time.step_s (" + num(time.dt) + "), got " + num(time.sampleInterval));
  if (time.uvSampleInterval < time.dt * (1 - 1e-9))
    throw std::invalid_argument("time.uv_sample_interval_s: expected >= time.step_s (" + num(time.dt) + "), got " + num(time.uvSampleInterval));

  const PotentialOptions& p = vmcs.potentials;
  requireRange("vmcs.collision_range_per_comm_range", vmcs.collisionRangeFraction, 0.0, 1.0);
  requirePositive("vmcs.collision_range_m", p.collisionRange);
  if (p.collisionRange > network.commRange)
    throw std::invalid_argument("vmcs.collision_range_m: expected at most network.range_m (" + num(network.commRange) +
                                ": UVs only hear UVs in radio range), got " + num(p.collisionRange));
  requirePositive("vmcs.mission_range_m", p.missionRange);
  requireNonNegative("vmcs.gain_collision", p.gainCollision);
  requireNonNegative("vmcs.gain_mission", p.gainMission);
  requireNonNegative("vmcs.gain_network", p.gainNetwork);
  requireRange("vmcs.load_threshold_fraction", p.thresholdFraction, 0.0, 1.0);
  requireRange("vmcs.station_exponent_cap", p.stationExponentCap, 0.0, 700.0);
  if (vmcs.topology.maxNextHops < 1 || vmcs.topology.maxNextHops > kMaxNextHopsCapacity)
    throw std::invalid_argument("vmcs.max_next_hops: expected an integer in [1, " + std::to_string(kMaxNextHopsCapacity) +
                                "], got " + std::to_string(vmcs.topology.maxNextHops));
  requireRange("vmcs.gateway_reconnect_probability", vmcs.topology.gatewayReconnectProbability, 0.0, 1.0);
  requireRange("vmcs.strain_ratio", vmcs.topology.strainRatio, 0.0, 10.0);
  if (vmcs.topology.maxHopCount < 2)
    throw std::invalid_argument("vmcs.max_hop_count: expected an integer >= 2, got " + std::to_string(vmcs.topology.maxHopCount));
  for (const std::string& m : vmcs.extraMappings) {
    if (m != "tx_power")
      throw std::invalid_argument("vmcs.mappings: expected entries from [tx_power] (move is always on), got '" + m + "'");
  }
  if (!std::isfinite(vmcs.txPower.minDbm) || !std::isfinite(vmcs.txPower.maxDbm) || vmcs.txPower.maxDbm < vmcs.txPower.minDbm)
    throw std::invalid_argument("vmcs.tx_power.max_dbm: expected a finite value >= vmcs.tx_power.min_dbm, got " + num(vmcs.txPower.maxDbm));
  requirePositive("vmcs.tx_power.saturation", vmcs.txPower.saturation);
}

Vec3 Scenario::gatewayPosition() const { return mission.gateway.value_or(0.5 * world.size); }
Vec3 Scenario::stationPosition() const { return mission.station.value_or(gatewayPosition()); }

const char* toString(DelayModel d) {
  return d == DelayModel::None ? "none" : (d == DelayModel::Fixed ? "fixed" : "bianchi");
}

double oneHopDelay(const Scenario& s) {
  switch (s.network.delayModel) {
    case DelayModel::None: return 0.0;
    case DelayModel::Fixed: return s.network.fixedOneHop;
    case DelayModel::Bianchi: break;
  }
  const int n = s.network.contenders > 0 ? s.network.contenders : s.uvs.count + 1;
  return solveBianchi(n, s.network.bianchi).oneHopDelay;
}

const char* toString(CompletionRule r) { return r == CompletionRule::Delivered ? "delivered" : "targets_empty"; }
const char* toString(TargetSchedule s) { return s == TargetSchedule::Batch ? "batch" : "continuous"; }
const char* toString(BoundaryMode /*b*/) { return "clamp"; }

}  // namespace vmcs::swarm
