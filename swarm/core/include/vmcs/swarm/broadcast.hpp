#pragma once
/// @file
/// What UVs tell each other each step (Sec. IV-C): a UV's next-hop set H and believed hop
/// count c, and the view of its neighbours' broadcasts a UV decides on. Algorithm 1 itself
/// (topology.hpp) is the scheme's; these types are the engine's and the scheme's common ground.

#include "vmcs/swarm/types.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vmcs::swarm {

/// Largest |H| the type can hold (the paper limits |H| to 2).
inline constexpr int kMaxNextHopsCapacity = 4;

/// A next-hop set H: node ids (kGatewayNode for the gateway, else a UvId).
struct HopSet {
  std::array<std::int32_t, kMaxNextHopsCapacity> ids{};
  int size = 0;

  [[nodiscard]] bool contains(std::int32_t id) const {
    for (int k = 0; k < size; ++k) {
      if (ids[static_cast<std::size_t>(k)] == id) return true;
    }
    return false;
  }
  [[nodiscard]] std::span<const std::int32_t> view() const { return {ids.data(), static_cast<std::size_t>(size)}; }
  void clear() { size = 0; }
  void push(std::int32_t id) { ids[static_cast<std::size_t>(size++)] = id; }
  friend bool operator==(const HopSet& a, const HopSet& b) {
    if (a.size != b.size) return false;
    for (int k = 0; k < a.size; ++k) {
      if (a.ids[static_cast<std::size_t>(k)] != b.ids[static_cast<std::size_t>(k)]) return false;
    }
    return true;
  }
};

/// One UV's topology state: H and c (the gateway counts as c = 0).
struct TopologyState {
  HopSet nextHops = [] {
    HopSet h;
    h.push(kGatewayNode);
    return h;
  }();               ///< H, initially {g}
  int hopCount = 1;  ///< c, initially 1
};

/// What a neighbour broadcasts (position and its own H and c).
struct NeighborBroadcast {
  UvId id = 0;
  Vec3 position = Vec3::Zero();  ///< m, world frame
  int hopCount = 1;              ///< c_e
  HopSet nextHops;               ///< H_e
};

/// A read-only sequence of neighbour broadcasts: either contiguous, or picked by index
/// from one shared array (the simulator's layout: no copy per UV pair).
class NeighborView {
 public:
  NeighborView() = default;
  NeighborView(std::span<const NeighborBroadcast> contiguous) : all_(contiguous) {}  // NOLINT: implicit by design
  NeighborView(const std::vector<NeighborBroadcast>& v) : all_(v) {}                 // NOLINT
  /// The simulator's layout: @p all holds every UV's broadcast at index = UvId, @p ids the
  /// neighbours (UVs strictly closer than @p range to @p owner, never @p ownerId) and
  /// @p squaredDistances (optional, m^2) their |P_k - owner|^2 as squaredNorm() computes it.
  /// @p heardOnly: @p ids is a subset of the UVs in range (faults: lost broadcasts, failed
  /// UVs), so find() searches it instead of testing the range.
  NeighborView(std::span<const NeighborBroadcast> all, std::span<const int> ids, UvId ownerId, const Vec3& owner,
               double range, std::span<const double> squaredDistances = {}, bool heardOnly = false)
      : all_(all),
        ids_(ids),
        dist2_(squaredDistances),
        indexed_(true),
        heardOnly_(heardOnly),
        ownerId_(ownerId),
        owner_(owner),
        range2_(range * range) {}

  [[nodiscard]] std::size_t size() const { return indexed_ ? ids_.size() : all_.size(); }
  [[nodiscard]] bool empty() const { return size() == 0; }
  [[nodiscard]] const NeighborBroadcast& operator[](std::size_t k) const {
    return indexed_ ? all_[static_cast<std::size_t>(ids_[k])] : all_[k];
  }
  /// |P_k - self|^2 (m^2) of neighbour k: the neighbour list's value when the view has one
  /// (same positions, same arithmetic, so the same bits), else computed.
  [[nodiscard]] double squaredDistance(std::size_t k, const Vec3& self) const {
    return dist2_.empty() ? ((*this)[k].position - self).squaredNorm() : dist2_[k];
  }
  /// The broadcast of neighbour @p id, or nullptr if @p id is not a neighbour. O(1) in the
  /// simulator's layout (the same strict range test that built the list), a scan otherwise.
  [[nodiscard]] const NeighborBroadcast* find(std::int32_t id) const {
    if (indexed_ && heardOnly_) {
      for (const int k : ids_) {
        if (k == id) return &all_[static_cast<std::size_t>(k)];
      }
      return nullptr;
    }
    if (indexed_) {
      if (id < 0 || static_cast<std::size_t>(id) >= all_.size() || id == ownerId_) return nullptr;
      const NeighborBroadcast& b = all_[static_cast<std::size_t>(id)];
      return (b.position - owner_).squaredNorm() < range2_ ? &b : nullptr;
    }
    for (const NeighborBroadcast& b : all_) {
      if (b.id == id) return &b;
    }
    return nullptr;
  }

  class Iterator {
   public:
    Iterator(const NeighborView* v, std::size_t k) : v_(v), k_(k) {}
    const NeighborBroadcast& operator*() const { return (*v_)[k_]; }
    const NeighborBroadcast* operator->() const { return &(*v_)[k_]; }
    Iterator& operator++() {
      ++k_;
      return *this;
    }
    bool operator!=(const Iterator& o) const { return k_ != o.k_; }
    bool operator==(const Iterator& o) const { return k_ == o.k_; }

   private:
    const NeighborView* v_;
    std::size_t k_;
  };
  [[nodiscard]] Iterator begin() const { return {this, 0}; }
  [[nodiscard]] Iterator end() const { return {this, size()}; }

 private:
  std::span<const NeighborBroadcast> all_;
  std::span<const int> ids_;
  std::span<const double> dist2_;
  bool indexed_ = false;
  bool heardOnly_ = false;
  UvId ownerId_ = -1;
  Vec3 owner_ = Vec3::Zero();
  double range2_ = 0.0;
};

}  // namespace vmcs::swarm
