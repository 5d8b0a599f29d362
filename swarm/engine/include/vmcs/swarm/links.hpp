#pragma once
/// @file
/// Radio links that the map obstructs. The paper's network is a unit disk (two nodes are
/// linked iff closer than D_n); in a map the walls between them matter. One LinkTable decides,
/// for the whole simulation, which pairs in range are linked, so the true-hop metrics, what
/// UVs hear (broadcasts, Algorithm 1's neighbours and gateway) and the centralized station's
/// routes all use the same links.
///
/// Thread-safety rule: one table per simulation, used from its thread; it only reads the
/// environment (const queries).

#include "vmcs/mapping/environment.hpp"
#include "vmcs/swarm/link_options.hpp"
#include "vmcs/swarm/types.hpp"

#include <cstdint>
#include <unordered_map>
#include <utility>

namespace vmcs::swarm {

/// COST 231 multi-wall model (COST Action 231 final report, "Digital mobile radio towards
/// future generation systems", EUR 18957, 1999, sec. 4.7.2): L = L_FS(d) + L_c + sum_i k_i L_i,
/// free-space loss plus a loss per wall crossed. With the link budget set to the free-space
/// loss at D_n (so D_n stays the free-space reach, as in the paper) and L_c folded into it, a
/// link over distance d crossing k walls of loss L_w (dB) holds iff
///   20 log10(d) + k L_w < 20 log10(D_n),  i.e.  d < D_n 10^(-k L_w / 20).
/// The reach (m) through @p walls walls.
[[nodiscard]] double multiWallReach(double commRange, int walls, double wallLossDb);

/// Which pairs in range are linked, with each pair's state cached for `updateInterval`.
class LinkTable {
 public:
  /// @p nodes: UVs (ids 0 .. nodes - 1) plus the gateway (id `nodes`).
  LinkTable(const LinkOptions& o, const mapping::Environment& env, int nodes);

  /// Whether links need checking beyond range (false for the disk model).
  [[nodiscard]] bool filters() const { return o_.model != LinkModel::Disk; }
  /// Starts the step at time @p t (s): forgets every cached pair when an update is due.
  void beginStep(double t);
  /// Whether nodes @p a and @p b at @p pa, @p pb (m), already known to be in range, are linked.
  [[nodiscard]] bool linked(int a, int b, const Vec3& pa, const Vec3& pb);
  /// The gateway's node id.
  [[nodiscard]] int gatewayNode() const { return nodes_; }
  /// Segment walks through the map so far (the cost of the link model).
  [[nodiscard]] long long checks() const { return checks_; }

 private:
  LinkOptions o_;
  const mapping::Environment& env_;
  int nodes_;
  double nextUpdate_ = -1.0;
  long long checks_ = 0;
  std::unordered_map<std::uint64_t, bool> cache_;
};

}  // namespace vmcs::swarm
