#include "vmcs/swarm/radio_graph.hpp"

#include "vmcs/swarm/network.hpp"

#include <algorithm>
#include <limits>

namespace vmcs::swarm {

RadioGraph::RadioGraph(double commRange, const LinkOptions& links, const mapping::Environment& env, int numUvs)
    : range_(commRange),
      neighbors_(std::max(commRange, 1e-9), std::max(0.05 * commRange, 1e-6)),
      links_(std::make_unique<LinkTable>(links, env, numUvs)),
      gatewayLinked_(static_cast<std::size_t>(numUvs), 1),
      nearest_(static_cast<std::size_t>(numUvs), std::numeric_limits<double>::infinity()) {}

RadioGraph::~RadioGraph() = default;

void RadioGraph::connect(double t, std::span<const Vec3> positions) {
  neighbors_.update(positions);
  offs_ = neighbors_.offsets();
  ids_ = neighbors_.ids();
  dist2_ = neighbors_.squaredDistances();
  if (!links_->filters()) return;
  // Pairs in range whose link the map obstructs are dropped from everything below: the
  // real graph, the broadcasts heard, the station's view.
  const std::size_t n = positions.size();
  links_->beginStep(t);
  linkOffsets_.assign(n + 1, 0);
  linkIds_.clear();
  linkDist2_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = offs_[i]; k < offs_[i + 1]; ++k) {
      const int j = ids_[k];
      if (!links_->linked(static_cast<int>(i), j, positions[i], positions[static_cast<std::size_t>(j)])) continue;
      linkIds_.push_back(j);
      linkDist2_.push_back(dist2_[k]);
    }
    linkOffsets_[i + 1] = linkIds_.size();
  }
  offs_ = linkOffsets_;
  ids_ = linkIds_;
  dist2_ = linkDist2_;
}

void RadioGraph::route(std::span<const Vec3> positions, const Vec3& gateway, const FaultInjector& faults) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::size_t n = positions.size();
  const auto nearest = neighbors_.nearestDistances();
  bool isolated = false;
  for (std::size_t i = 0; i < n; ++i) {
    nearest_[i] = nearest[i];
    isolated = isolated || (nearest_[i] == kInf && n > 1);
  }
  if (isolated) {
    index_.build(positions);
    for (std::size_t i = 0; i < n; ++i) {
      if (nearest_[i] == kInf) nearest_[i] = index_.nearest(positions[i], static_cast<int>(i)).second;
    }
  }
  gatewayNeighbors_.clear();
  const double range2 = range_ * range_;
  for (std::size_t i = 0; i < n; ++i) {
    if ((positions[i] - gateway).squaredNorm() >= range2) continue;
    if (links_->filters())
      gatewayLinked_[i] = links_->linked(static_cast<int>(i), links_->gatewayNode(), positions[i], gateway) ? 1 : 0;
    if (gatewayLinked_[i] != 0 && !faults.failed(i)) gatewayNeighbors_.push_back(static_cast<int>(i));
  }
  if (faults.on())
    computeTrueHops(gatewayNeighbors_, faults.graphOffsets(), faults.graphIds(), trueHops_);
  else
    computeTrueHops(gatewayNeighbors_, offs_, ids_, trueHops_);
}

}  // namespace vmcs::swarm
