#pragma once
/// @file
/// The VMCS scheme: one decentralized agent per UV, each deciding from its Observation
/// alone (potentials eq. 2-8, Algorithm 1, the mapping eq. 1).

#include "vmcs/swarm/controller.hpp"
#include "vmcs/swarm/geodesic.hpp"
#include "vmcs/swarm/operation_mapping.hpp"
#include "vmcs/swarm/potentials.hpp"
#include "vmcs/swarm/settings.hpp"
#include "vmcs/swarm/stall.hpp"
#include "vmcs/swarm/topology.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vmcs::swarm {

struct Scenario;

/// Parameters of the VMCS scheme. Units as in the member structs. As a scenario block
/// (section `vmcs:`) the shared values D_n, C_max and V_max are not its own: they come
/// from network.range_m, uvs.capacity and uvs.max_speed_mps (vmcsOptionsFor()).
struct VmcsOptions {
  static constexpr const char* kSection = "vmcs";
  PotentialOptions potentials;
  TopologyOptions topology;
  MoveOptions move;
  /// D_c as a fraction of D_n (dimensionless, in [0, 1]); 0 = off, D_c is
  /// potentials.collisionRange. When > 0, vmcsOptionsFor() sets
  /// D_c = fraction * D_n, so the swarm's spacing scales with the radio range
  /// (docs/calibration.md: the paper's explanation of Fig. 10a needs it).
  double collisionRangeFraction = 0.0;
  /// t_o, s: sensed obstacle points repel within D_o = min(max(r + t_o x V_max, obstacleRangeMinRadii x r), D_c)
  /// (r: body radius; vmcsOptionsFor() sets potentials.obstacleRange); 0: within D_c, the paper's reading. Beyond the
  /// paper; 0.3 s calibrated on the cluttered worlds (docs/calibration/notes.md, "Obstacle horizon").
  double obstacleHorizon = 0.3;
  /// Floor of D_o in body radii (dimensionless; 0 = none): with t_o > 0, D_o = min(max(r + t_o x V_max,
  /// this x r), D_c). A wall touching the body pushes with G_c x (hits) x log(D_o / r), which the
  /// speed must not shrink below the strongest pull, the home pull G_m (e^cap - 1) of eq. 6
  /// (docs/model.md, "Obstacle horizon"). 4: the ratio of maps/real-indoor.yaml (0.8 m for 0.2 m).
  double obstacleRangeMinRadii = 4.0;
  /// A UV that knows of no target with remaining load (M_i empty) and carries load
  /// treats itself as full in eq. 6 and heads home, so carried load is delivered
  /// (docs/model.md, "Idle return"). Off = the paper's eq. 6 alone.
  bool returnWhenIdle = true;
  /// A full UV (C_i = C_max) cannot load, so targets do not attract it (M_i = empty).
  bool fullIgnoresTargets = true;
  /// Escape from stalls (beyond the paper; docs/model.md, "Escape from stalls"): the methods
  /// in use, each at most once; empty = the paper. "commit": a UV whose own stall detector
  /// fires attends to the nearest target in M_i alone until that target is empty or out of D_m
  /// (eq. 7 with one target); "geodesic": eq. 5-6 along shortest paths through the map;
  /// "yield": a stalled UV leaves its nearest target to a UV it hears nearer to it.
  std::vector<std::string> escape;
  /// Whether @p method is among escape.
  [[nodiscard]] bool escapes(std::string_view method) const {
    return std::find(escape.begin(), escape.end(), method) != escape.end();
  }
  /// The escape methods in their canonical order (commit, geodesic, yield) joined by '-'
  /// ("" for none): the scheme is "vmcs-" followed by it.
  [[nodiscard]] std::string escapeName() const;
  /// The detector an escape runs (the scenario's stall: block, set by vmcsOptionsFor()).
  StallOptions stall;
  /// escape geodesic: eq. 5 and eq. 6 along shortest paths on a grid of this cell edge (m);
  /// 0 = geodesicCellRadii x bodyRadius (vmcsOptionsFor() resolves it).
  double geodesicCell = 0.0;
  /// escape geodesic on a sensed map: a UV remakes its grid and fields from its map at most
  /// this often (s), when the map has changed.
  double geodesicRefresh = 1.0;
  /// escape geodesic: on each UV's own sensed map (world.sensing_map, set by vmcsOptionsFor()),
  /// else on the scenario's world.
  bool geodesicOnSensedMap = false;
  /// escape geodesic with geodesicCell 0: the cell edge in body radii (calibrated: docs/calibration.md,
  /// "Geodesic cell").
  double geodesicCellRadii = 3.0;
  /// The UV's body radius (m; uvs.body_radius_m, set by vmcsOptionsFor()): geodesic grid cells
  /// are free where such a body fits.
  double bodyRadius = 0.5;
  /// Non-movement mappings, in order ("tx_power"). The move mapping is always first.
  std::vector<std::string> extraMappings;
  TxPowerOptions txPower;

  /// The `vmcs:` settings (D_n, C_max and V_max excluded: see above).
  void describe(SettingList& l);
  /// D_c <= D_n (a UV only hears UVs in radio range), tx_power.max_dbm >= min_dbm.
  void validate(const Scenario& s) const;
};

/// The VMCS options a scenario runs with: its `vmcs:` block with D_n, C_max and V_max
/// taken from the scenario, and D_c = collisionRangeFraction x D_n when that is > 0.
[[nodiscard]] VmcsOptions vmcsOptionsFor(const Scenario& s);

/// One UV's decision maker. It holds only its own state (H, c, the last known positions
/// of its next hops) and sees the world only through Observation.
class VmcsAgent {
 public:
  VmcsAgent(UvId id, const VmcsOptions* options, const std::vector<std::unique_ptr<OperationMapping>>* mappings,
            Rng rng);

  /// One control loop: potentials, Algorithm 1, then every mapping into @p op.
  void decide(const Observation& obs, Operation& op);

  [[nodiscard]] const TopologyState& topology() const { return topology_; }
  [[nodiscard]] const PotentialSet& lastPotentials() const { return last_; }
  [[nodiscard]] TopologyEvent lastEvent() const { return lastEvent_; }
  /// With vmcs.escape commit: the target it attends to alone (-1: none, the plain eq. 7 sum).
  [[nodiscard]] int committedTarget() const { return committed_; }
  /// With vmcs.escape yield: the target it leaves to a nearer UV for now (-1: none).
  [[nodiscard]] int yieldedTarget() const { return yielded_; }
  /// With vmcs.escape geodesic: the shortest-path attraction it uses (owned by the controller).
  void setGeodesic(GeodesicAttraction* g) { geodesic_ = g; }
  /// With vmcs.escape geodesic on sensed maps: its own attraction, made on its own map
  /// (Observation::ownMap) the first time it decides, over the world box @p box.
  void useOwnGeodesic(const mapping::Aabb& box) {
    ownGeodesicBox_ = box;
    ownGeodesicWanted_ = true;
  }
  /// Its own attraction (sensed maps), or null.
  [[nodiscard]] const GeodesicAttraction* ownGeodesic() const { return ownGeodesic_.get(); }

 private:
  void collectHopPositions(const Observation& obs);
  void updateYield(const Observation& obs, bool stuck, bool full, double dm2);
  [[nodiscard]] std::span<const Vec3> hopPositions() const { return {hopPositions_.data(), nHopPositions_}; }

  UvId id_;
  const VmcsOptions* options_;
  const std::vector<std::unique_ptr<OperationMapping>>* mappings_;
  Rng rng_;
  TopologyState topology_;
  PotentialSet last_;
  TopologyEvent lastEvent_ = TopologyEvent::None;
  std::array<Vec3, kMaxNextHopsCapacity> hopLastKnown_{};  // last heard position of each hop
  std::array<bool, kMaxNextHopsCapacity> hopKnown_{};
  std::array<Vec3, kMaxNextHopsCapacity> hopPositions_{};  // where eq. 8 pulls this step
  std::size_t nHopPositions_ = 0;
  std::vector<std::uint32_t> near_;                  // neighbours within D_c this step (indices into the view)
  StallDetector stall_;                              // vmcs.escape commit or yield
  int committed_ = -1;                               // vmcs.escape commit: the target attended to alone
  GeodesicAttraction* geodesic_ = nullptr;           // vmcs.escape geodesic
  std::unique_ptr<GeodesicAttraction> ownGeodesic_;  // on its own sensed map
  mapping::Aabb ownGeodesicBox_;
  bool ownGeodesicWanted_ = false;
  int yielded_ = -1;         // vmcs.escape yield: the target left to a nearer UV
  double yieldUntil_ = 0.0;  // s, until then
};

/// The VMCS scheme over a whole swarm: calls each agent with its own observation.
class VmcsController final : public Controller {
 public:
  /// @p env: the world, needed (and kept) for vmcs.escape geodesic only.
  explicit VmcsController(VmcsOptions options, const mapping::Environment* env = nullptr);
  ~VmcsController() override;
  void reset(const MissionInfo& info) override;
  void decide(const StepContext& ctx, std::span<Operation> ops) override;
  [[nodiscard]] TopologyState broadcastState(UvId id) const override;
  /// "vmcs", or "vmcs-<escapes>" with escape methods (VmcsOptions::escapeName()).
  [[nodiscard]] std::string name() const override {
    const std::string e = options_.escapeName();
    return e.empty() ? "vmcs" : "vmcs-" + e;
  }
  [[nodiscard]] std::vector<std::pair<std::string, std::string>> levelChannels() const override;
  /// With vmcs.escape geodesic: geodesic_grids and geodesic_fields made (all UVs).
  [[nodiscard]] std::vector<std::pair<std::string, long long>> counters() const override;
  [[nodiscard]] const VmcsAgent& agent(UvId id) const { return agents_.at(static_cast<std::size_t>(id)); }
  [[nodiscard]] const VmcsOptions& options() const { return options_; }

 private:
  VmcsOptions options_;
  std::vector<std::unique_ptr<OperationMapping>> mappings_;
  std::vector<VmcsAgent> agents_;
  const mapping::Environment* env_ = nullptr;
  std::unique_ptr<GeodesicAttraction> geodesic_;
};

/// Makes a mapping by name ("move", "tx_power"); throws std::invalid_argument otherwise.
[[nodiscard]] std::unique_ptr<OperationMapping> makeMapping(const std::string& name, const VmcsOptions& o);

}  // namespace vmcs::swarm
