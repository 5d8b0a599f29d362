#pragma once
/// @file
/// The settings of the radio links a map obstructs (network.link_model and its parameters);
/// the engine's LinkTable (links.hpp) decides the links from them.

#include <array>
#include <cstdint>
#include <utility>

namespace vmcs::swarm {

/// How two nodes in range (distance < D_n) are linked.
enum class LinkModel : std::uint8_t {
  Disk,         ///< always (the paper's unit disk)
  LineOfSight,  ///< iff the straight line between them crosses no wall
  MultiWall,    ///< iff the COST 231 multi-wall path loss fits the link budget (multiWallReach())
};
inline constexpr std::array<std::pair<LinkModel, const char*>, 3> kLinkModelNames{
    {{LinkModel::Disk, "disk"}, {LinkModel::LineOfSight, "line_of_sight"}, {LinkModel::MultiWall, "multi_wall"}}};

struct LinkOptions {
  LinkModel model = LinkModel::Disk;
  double commRange = 30.0;      ///< D_n, m
  bool unknownBlocks = false;   ///< never-observed cells obstruct radio too
  double wallLossDb = 6.9;      ///< L_w, dB per wall (COST 231 at 1.8 GHz: 3.4 light, 6.9 heavy)
  double updateInterval = 0.1;  ///< s: a pair's link is recomputed (a segment walk) at most this often
};

}  // namespace vmcs::swarm
