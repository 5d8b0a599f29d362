#include "vmcs/swarm/vmcs_controller.hpp"

#include <stdexcept>

namespace vmcs::swarm {

std::unique_ptr<OperationMapping> makeMapping(const std::string& name, const VmcsOptions& o) {
  if (name == "move") return std::make_unique<MoveMapping>(o.move);
  if (name == "tx_power") return std::make_unique<TxPowerMapping>(o.txPower);
  throw std::invalid_argument("unknown operation mapping '" + name + "' (expected move or tx_power)");
}

VmcsAgent::VmcsAgent(UvId id, const VmcsOptions* options,
                     const std::vector<std::unique_ptr<OperationMapping>>* mappings, Rng rng)
    : id_(id), options_(options), mappings_(mappings), rng_(rng) {
  hopLastKnown_.fill(Vec3::Zero());
  hopKnown_.fill(false);
}

void VmcsAgent::collectHopPositions(const Observation& obs) {
  const auto hops = topology_.nextHops.view();
  nHopPositions_ = 0;
  for (std::size_t k = 0; k < hops.size(); ++k) {
    if (hops[k] == kGatewayNode) {
      hopLastKnown_[k] = obs.gateway;
      hopKnown_[k] = true;
    } else if (const NeighborBroadcast* n = obs.neighbors.find(hops[k])) {
      hopLastKnown_[k] = n->position;
      hopKnown_[k] = true;
    }
    // A hop out of radio range pulls toward where it was last heard.
    if (hopKnown_[k]) hopPositions_[nHopPositions_++] = hopLastKnown_[k];
  }
}

void VmcsAgent::decide(const Observation& obs, Operation& op) {
  const VmcsOptions& o = *options_;
  const PotentialOptions& po = o.potentials;

  // F_c (eq. 3-4): sensed obstacle points plus UVs within D_c (positions are broadcast,
  // weight 1 each; collisionTerm is zero beyond D_c).
  last_.collision = collisionPotential(obs.position, obs.obstacles, po);
  const double dc2 = po.collisionRange * po.collisionRange;
  const NeighborView& nb = obs.neighbors;
  // Most heard UVs are beyond D_c (D_c < D_n): first pick those within it from the known
  // |P_i - P_k|^2 without branching, then sum eq. 3 over them in the neighbours' order.
  const std::size_t nn = nb.size();
  near_.resize(nn);
  std::size_t nNear = 0;
  for (std::size_t k = 0; k < nn; ++k) {
    near_[nNear] = static_cast<std::uint32_t>(k);
    nNear += static_cast<std::size_t>(nb.squaredDistance(k, obs.position) < dc2);
  }
  Vec3 fc = last_.collision;
  for (std::size_t q = 0; q < nNear; ++q) {
    const std::size_t k = near_[q];
    fc += collisionTermFromOffset(obs.position - nb[k].position, nb.squaredDistance(k, obs.position), po);
  }
  last_.collision = fc;

  // F_m (eq. 5-7) over M_i = targets within D_m with R_k != 0: the sum of eq. 5 terms
  // (zero beyond D_m) plus eq. 6, as missionPotential() computes it, in one pass.
  Vec3 fm = Vec3::Zero();
  bool idle = true;
  const double dm2 = po.missionRange * po.missionRange;
  // A full UV cannot load (Sec. IV-A), so no target attracts it (docs/model.md, "Full UVs").
  const bool full = o.fullIgnoresTargets && obs.load >= obs.capacity * (1.0 - 1e-12);
  for (const TargetBroadcast& t : obs.targets) {
    if (full) break;
    if (t.remaining > 0.0 && (t.position - obs.position).squaredNorm() < dm2) {
      idle = false;
      fm += missionTerm(obs.position, t.position, po);
    }
  }
  const double stationLoad = (o.returnWhenIdle && idle && obs.load > 0.0) ? obs.capacity : obs.load;
  last_.mission = fm + stationPotential(obs.position, obs.station, stationLoad, obs.capacity, po);

  // F_n (eq. 8) with the current H, then Algorithm 1, then F_n again if H changed.
  TopologyInput tin;
  tin.self = id_;
  tin.position = obs.position;
  tin.gateway = obs.gateway;
  tin.commRange = po.commRange;
  tin.neighbors = obs.neighbors;
  refreshHopCount(tin, topology_, o.topology);
  collectHopPositions(obs);
  last_.network = networkPotential(obs.position, hopPositions(), po);

  tin.networkMagnitude = po.gainNetwork * last_.network.norm();
  tin.missionMagnitude = po.gainMission * last_.mission.norm();
  tin.collisionMagnitude = po.gainCollision * last_.collision.norm();
  tin.uniformDraw = unitDraw(rng_);
  lastEvent_ = updateTopology(tin, topology_, o.topology);
  if (lastEvent_ != TopologyEvent::None) {
    hopKnown_.fill(false);
    collectHopPositions(obs);
    last_.network = networkPotential(obs.position, hopPositions(), po);
  }

  const Vec3 a = totalPotential(last_, po);  // eq. 2
  op.levels.clear();
  op.velocity = Vec3::Zero();
  for (const auto& m : *mappings_) m->apply(a, op);
}

VmcsController::VmcsController(VmcsOptions options) : options_(std::move(options)) {
  mappings_.push_back(makeMapping("move", options_));
  for (const std::string& name : options_.extraMappings) {
    auto m = makeMapping(name, options_);
    if (m->movesVehicle()) throw std::invalid_argument("mapping '" + name + "' moves the vehicle; only one move mapping is allowed");
    mappings_.push_back(std::move(m));
  }
}

void VmcsController::reset(const MissionInfo& info) {
  agents_.clear();
  agents_.reserve(static_cast<std::size_t>(info.numUvs));
  for (UvId i = 0; i < info.numUvs; ++i) {
    agents_.emplace_back(i, &options_, &mappings_,
                         makeStream(info.seed, streams::kUvDecision, static_cast<std::uint64_t>(i)));
  }
}

void VmcsController::decide(const StepContext& ctx, std::span<Operation> ops) {
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    agents_[i].decide(ctx.observations[i], ops[i]);
  }
}

TopologyState VmcsController::broadcastState(UvId id) const {
  return agents_.at(static_cast<std::size_t>(id)).topology();
}

std::vector<std::pair<std::string, std::string>> VmcsController::levelChannels() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t k = 1; k < mappings_.size(); ++k) out.emplace_back(mappings_[k]->name(), mappings_[k]->unit());
  return out;
}

}  // namespace vmcs::swarm
