#pragma once
/// @file
/// The real radio graph of a step: which UVs are in range of each other (D_n = W_max),
/// which of those links the map obstructs (network.link_model, links.hpp), each UV's
/// distance to its nearest neighbour, the UVs linked to the gateway and every UV's true
/// hop count. One stage of the simulator (simulator.hpp); faults, when configured, sit
/// between connect() and route() (fault_injector.hpp).
///
/// Thread-safety rule: used from the simulator's thread only.

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/fault_injector.hpp"
#include "vmcs/swarm/links.hpp"
#include "vmcs/swarm/spatial_index.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace vmcs::swarm {

class RadioGraph {
 public:
  /// Links of @p numUvs UVs and the gateway in range @p commRange (m) under @p links in
  /// @p env (it must outlive the graph).
  RadioGraph(double commRange, const LinkOptions& links, const mapping::Environment& env, int numUvs);
  ~RadioGraph();
  RadioGraph(const RadioGraph&) = delete;
  RadioGraph& operator=(const RadioGraph&) = delete;

  /// The pairs in range at @p positions (m) at time @p t (s), without the links the map
  /// obstructs: offsets(), ids(), squaredDistances().
  void connect(double t, std::span<const Vec3> positions);
  /// Nearest-neighbour distances, the gateway's neighbours and the true hop counts at
  /// @p positions, over the graph of connect() (or, with faults, over @p faults' graph
  /// without failed UVs).
  void route(std::span<const Vec3> positions, const Vec3& gateway, const FaultInjector& faults);

  /// The linked pairs of the last connect(), CSR form from both ends: the neighbours of UV
  /// i are ids()[offsets()[i] .. offsets()[i+1]), squared distances (m^2) alongside.
  [[nodiscard]] std::span<const std::size_t> offsets() const { return offs_; }
  [[nodiscard]] std::span<const int> ids() const { return ids_; }
  [[nodiscard]] std::span<const double> squaredDistances() const { return dist2_; }
  /// Per UV: hops to the gateway over the real graph (-1: no route).
  [[nodiscard]] const std::vector<int>& trueHops() const { return trueHops_; }
  /// Per UV: distance to the nearest other UV, m (+inf with one UV).
  [[nodiscard]] const std::vector<double>& nearest() const { return nearest_; }
  /// Whether UV @p i's link to the gateway is up (when it is in range).
  [[nodiscard]] bool gatewayLinked(std::size_t i) const { return gatewayLinked_[i] != 0; }
  /// Pairs in radio range (counted from both ends), before links are checked.
  [[nodiscard]] long long inRangeEntries() const { return static_cast<long long>(neighbors_.ids().size()); }
  /// Segment walks the link model has made (0 under the disk model).
  [[nodiscard]] long long linkChecks() const { return links_->checks(); }

 private:
  double range_;
  NeighborList neighbors_;
  SpatialIndex index_;  // built only in steps where some UV has no neighbour in range
  std::unique_ptr<LinkTable> links_;
  std::vector<std::size_t> linkOffsets_;
  std::vector<int> linkIds_;
  std::vector<double> linkDist2_;
  std::span<const std::size_t> offs_;
  std::span<const int> ids_;
  std::span<const double> dist2_;
  std::vector<std::uint8_t> gatewayLinked_;  // per UV: the link to the gateway is up (if in range)
  std::vector<int> gatewayNeighbors_;
  std::vector<int> trueHops_;
  std::vector<double> nearest_;
};

}  // namespace vmcs::swarm
