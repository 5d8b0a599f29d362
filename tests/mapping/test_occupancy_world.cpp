// Loading maps (real and corrupt), the query grid, and DDA ray casting against OctoMap.
#include "map_fixtures.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

using namespace vmcs::mapping;
namespace fs = std::filesystem;

namespace {
const std::string kRealMap = std::string(VMCS_SHARED_MAPS) + "/ecmrv4_withfree.ot";

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
fs::path scratch(const std::string& name, const std::string& bytes) {
  const fs::path p = fs::temp_directory_path() / ("vmcs_map_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}
std::string loadError(const fs::path& p) {
  try {
    (void)OccupancyWorld::load(p.string());
  } catch (const MapError& e) {
    return e.what();
  }
  return "";
}

/// Compares the grid's DDA with OctoMap's castRay on random rays: the same first
/// blocking voxel, the same surface point.
void expectRaysAgree(const OccupancyWorld& w, int rays, double range, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Aabb b = w.bounds();
  int hits = 0;
  for (int r = 0; r < rays; ++r) {
    const Vec3 o = b.min + b.size().cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    const Vec3 d = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    const auto a = w.castRay(o, d, range);
    const auto ref = w.castRayOctomap(o, d, range);
    // Exactly at the range limit the two differ by design (entry point vs voxel centre).
    if (ref && std::abs(ref->range - range) < w.resolution()) continue;
    if (a && std::abs(a->range - range) < w.resolution()) continue;
    ASSERT_EQ(a.has_value(), ref.has_value()) << "ray " << r << " from " << o.transpose() << " along " << d.transpose();
    if (a) {
      ++hits;
      EXPECT_LT((a->point - ref->point).norm(), 1e-3) << "ray " << r;
    }
  }
  EXPECT_GT(hits, rays / 20);
}
}  // namespace

TEST(RealMap, LoadsWithItsStatistics) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap << " (../shared/maps absent)";
  const auto w = OccupancyWorld::load(kRealMap);
  const MapInfo& i = w->info();
  EXPECT_EQ(i.treeType, "OcTree");
  EXPECT_DOUBLE_EQ(i.resolution, 0.125);
  EXPECT_EQ(i.nodes, 48329u);
  EXPECT_NEAR(i.bounds.size().x(), 17.125, 1e-9);
  EXPECT_NEAR(i.bounds.size().y(), 18.125, 1e-9);
  EXPECT_NEAR(i.bounds.size().z(), 2.0, 1e-9);
  EXPECT_NEAR(i.occupiedVolume + i.freeVolume + i.unknownVolume, i.bounds.size().prod(), 1e-6);
  EXPECT_GT(i.occupiedVolume, 0.0);
  EXPECT_GT(i.freeVolume, i.occupiedVolume);
}

TEST(RealMap, DdaMatchesOctomapCastRayHitForHit) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap;
  for (auto policy : {UnknownPolicy::Occupied, UnknownPolicy::Free}) {
    const auto w = OccupancyWorld::load(kRealMap, policy);
    expectRaysAgree(*w, 5000, 10.0, 11);
  }
}

TEST(Grid, DdaMatchesOctomapWithUnknownSpaceUnderBothPolicies) {
  for (auto policy : {UnknownPolicy::Occupied, UnknownPolicy::Free}) {
    const OccupancyWorld w(vmcs::testing::blockWorld(true), policy, "block");
    expectRaysAgree(w, 5000, 20.0, 12);
  }
}

TEST(Grid, UnknownPolicyIsHonouredBySensingFreeSpaceAndClearance) {
  const OccupancyWorld occ(vmcs::testing::blockWorld(true), UnknownPolicy::Occupied, "block");
  const OccupancyWorld fre(vmcs::testing::blockWorld(true), UnknownPolicy::Free, "block");
  const Vec3 p(7.0, 2.0, 2.0);
  EXPECT_EQ(occ.cellAt(Vec3(9.0, 2.0, 2.0)), Cell::Unknown);
  EXPECT_FALSE(occ.isFree(Vec3(8.2, 2.0, 2.0), 0.5));
  EXPECT_TRUE(fre.isFree(Vec3(8.2, 2.0, 2.0), 0.5));
  const auto hitOcc = occ.castRay(p, Vec3(1, 0, 0), 5.0);
  ASSERT_TRUE(hitOcc.has_value());
  EXPECT_NEAR(hitOcc->range, 1.0, 1e-9);  // the unknown slab starts at x = 8
  EXPECT_FALSE(fre.castRay(p, Vec3(1, 0, 0), 5.0).has_value());
  EXPECT_NEAR(occ.clearance(p), 1.0, 0.5 + 1e-9);
  EXPECT_NEAR(fre.clearance(p), std::sqrt(5.0), 0.5 + 1e-9);  // only the block's edge (6, 4, z) remains
}

TEST(Grid, SurfacePointNotVoxelCentreAndOriginInsideAnObstacle) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  const auto h = w.castRay(Vec3(1.0, 5.1, 2.0), Vec3(1, 0, 0), 10.0);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->point.x(), 4.0, 1e-9);  // the block's face, not the centre 4.25
  EXPECT_NEAR(h->range, 3.0, 1e-9);
  const auto inside = w.castRay(Vec3(5.0, 5.0, 2.0), Vec3(0, 1, 0), 10.0);
  ASSERT_TRUE(inside.has_value());
  EXPECT_EQ(inside->range, 0.0);
  EXPECT_FALSE(w.castRay(Vec3(1.0, 5.1, 2.0), Vec3(1, 0, 0), 2.5).has_value());  // beyond max range
}

TEST(Grid, IsFreeAndClearanceAgreeWithBruteForce) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.6, 9.4);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 p(u(rng), u(rng), 0.6 + 4.8 * (u(rng) - 0.6) / 8.8);
    // Distance from p to the block [4,6]x[4,6]x[0,4] (the only obstacle).
    const Vec3 nearest = p.cwiseMax(Vec3(4, 4, 0)).cwiseMin(Vec3(6, 6, 4));
    const double d = (nearest - p).norm();
    EXPECT_NEAR(w.clearance(p), d, 0.5 * std::sqrt(3.0) + 1e-9) << p.transpose();
    if (d > 0.55) {
      EXPECT_TRUE(w.isFree(p, 0.5)) << p.transpose();
    }
    if (d < 0.45) {
      EXPECT_FALSE(w.isFree(p, 0.5)) << p.transpose();
    }
  }
}

TEST(Loading, MissingFile) {
  const std::string e = loadError("/no/such/map.bt");
  EXPECT_NE(e.find("/no/such/map.bt: cannot open"), std::string::npos) << e;
}

TEST(Loading, NotAnOctomapFile) {
  EXPECT_NE(loadError(scratch("junk.bt", "hello world\n")).find("not an OctoMap file"), std::string::npos);
  EXPECT_NE(loadError(scratch("empty.bt", "")).find("not an OctoMap file"), std::string::npos);
}

TEST(Loading, TruncatedAndCorruptFilesAreReportedNotCrashed) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap;
  const std::string bytes = slurp(kRealMap);
  for (std::size_t cut : {bytes.size() - 1, bytes.size() / 2, std::size_t{150}, std::size_t{60}}) {
    const std::string e = loadError(scratch("cut.ot", bytes.substr(0, cut)));
    EXPECT_FALSE(e.empty()) << "cut at " << cut;
    EXPECT_NE(e.find("cut.ot"), std::string::npos) << e;
  }
  std::string wrongSize = bytes;
  wrongSize.replace(wrongSize.find("size 48329"), 10, "size 48000");
  EXPECT_NE(loadError(scratch("size.ot", wrongSize)).find("header says 48000 nodes"), std::string::npos);
  std::string badRes = bytes;
  badRes.replace(badRes.find("res 0.125"), 9, "res -1.00");
  EXPECT_NE(loadError(scratch("res.ot", badRes)).find("'res'"), std::string::npos);
  std::string zeroRes = bytes;
  zeroRes.replace(zeroRes.find("res 0.125"), 9, "res 0.000");
  EXPECT_NE(loadError(scratch("zero.ot", zeroRes)).find("'res'"), std::string::npos)
      << loadError(scratch("zero.ot", zeroRes));
  // Random bytes in the body.
  std::string noise = bytes;
  std::mt19937 rng(5);
  for (std::size_t k = 200; k < noise.size(); k += 97) noise[k] = static_cast<char>(rng());
  EXPECT_FALSE(loadError(scratch("noise.ot", noise)).empty());
}

TEST(Loading, OtherTreeTypesAreRejected) {
  if (!fs::exists(kRealMap)) GTEST_SKIP() << "real map not found at " << kRealMap;
  std::string bytes = slurp(kRealMap);
  bytes.replace(bytes.find("id OcTree"), 9, "id ColorOcTree");
  const std::string e = loadError(scratch("color.ot", bytes));
  EXPECT_NE(e.find("tree type 'ColorOcTree': expected an OcTree"), std::string::npos) << e;
}

TEST(Loading, BinaryRoundTripAndTruncation) {
  auto tree = vmcs::testing::blockWorld(true);
  std::ostringstream os;
  ASSERT_TRUE(tree->writeBinaryConst(os));
  const std::string bytes = os.str();
  const auto w = OccupancyWorld::load(scratch("ok.bt", bytes).string());
  EXPECT_EQ(w->info().nodes, tree->size());
  EXPECT_NEAR(w->info().bounds.size().x(), 10.0, 1e-9);
  EXPECT_GT(w->info().unknownVolume, 0.0);
  EXPECT_NE(loadError(scratch("cut.bt", bytes.substr(0, bytes.size() - 10))).find("truncated"), std::string::npos);
  // A well-formed map that knows nothing.
  const octomap::OcTree empty(0.5);
  std::ostringstream es;
  ASSERT_TRUE(empty.writeBinaryConst(es));
  const std::string e = loadError(scratch("empty-tree.bt", es.str()));
  EXPECT_NE(e.find("empty-tree.bt"), std::string::npos) << e;
  EXPECT_FALSE(e.empty());
}

// The world frame is the map's own: a map centred on its origin keeps its negative
// coordinates, and a world box crops or extends it (cells beyond the map are unknown).
TEST(MapFrame, ACentredMapKeepsItsNegativeCoordinates) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false, -5, -5, -3), UnknownPolicy::Occupied, "centred");
  EXPECT_TRUE(w.bounds().min.isApprox(Vec3(-5, -5, -3)));
  EXPECT_TRUE(w.bounds().max.isApprox(Vec3(5, 5, 3)));
  EXPECT_EQ(w.cellAt(Vec3(0.1, 0.1, -1.0)), Cell::Occupied);  // the block, moved
  EXPECT_EQ(w.cellAt(Vec3(3.0, 3.0, 0.0)), Cell::Free);
  EXPECT_FALSE(w.isFree(Vec3(1.2, 0.0, -1.0), 0.5));
  EXPECT_TRUE(w.isFree(Vec3(-3.0, -3.0, 0.0), 0.5));
  const auto hit = w.castRay(Vec3(-4.0, 0.0, -1.0), Vec3(1, 0, 0), 10.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->point.x(), -1.0, 1e-9);
  EXPECT_NEAR(w.clearance(Vec3(-3.0, 0.0, -1.0)), 2.0, w.resolution());
}

TEST(MapFrame, DdaMatchesOctomapInACentredMap) {
  for (auto policy : {UnknownPolicy::Occupied, UnknownPolicy::Free}) {
    const OccupancyWorld w(vmcs::testing::blockWorld(true, -5, -5, -3), policy, "centred");
    expectRaysAgree(w, 5000, 20.0, 21);
  }
}

TEST(MapFrame, AWorldBoxCropsTheMap) {
  const Aabb crop{Vec3(-3, -3, -3), Vec3(3, 3, 2)};
  const OccupancyWorld w(vmcs::testing::blockWorld(false, -5, -5, -3), UnknownPolicy::Occupied, "cropped",
                         kMaxGridBytes, crop);
  EXPECT_TRUE(w.bounds().min.isApprox(crop.min));
  EXPECT_TRUE(w.bounds().max.isApprox(crop.max));
  EXPECT_TRUE(w.info().bounds.min.isApprox(Vec3(-5, -5, -3)));  // map info keeps the map's own box
  EXPECT_EQ(w.gridDims()[0], 12);
  EXPECT_FALSE(w.isFree(Vec3(-3.5, 0.0, 0.0), 0.1));  // outside the world box
  EXPECT_EQ(w.cellAt(Vec3(0.1, 0.1, -1.0)), Cell::Occupied);
  expectRaysAgree(w, 2000, 20.0, 22);
}

TEST(MapFrame, AWorldBoxBeyondTheMapIsUnknownThere) {
  const Aabb big{Vec3(-7, -5, -3), Vec3(5, 5, 3)};
  const OccupancyWorld occ(vmcs::testing::blockWorld(false, -5, -5, -3), UnknownPolicy::Occupied, "extended",
                           kMaxGridBytes, big);
  const OccupancyWorld fre(vmcs::testing::blockWorld(false, -5, -5, -3), UnknownPolicy::Free, "extended", kMaxGridBytes,
                           big);
  EXPECT_EQ(occ.cellAt(Vec3(-6.0, 0.0, 0.0)), Cell::Unknown);
  EXPECT_FALSE(occ.isFree(Vec3(-6.0, 0.0, 0.0), 0.2));
  EXPECT_TRUE(fre.isFree(Vec3(-6.0, 0.0, 0.0), 0.2));
  const auto hit = occ.castRay(Vec3(-4.0, 0.0, 0.0), Vec3(-1, 0, 0), 10.0);
  ASSERT_TRUE(hit.has_value());  // the unknown strip beyond the map blocks under "occupied"
  EXPECT_NEAR(hit->point.x(), -5.0, 1e-9);
  EXPECT_FALSE(fre.castRay(Vec3(-4.0, 0.0, 0.0), Vec3(-1, 0, 0), 10.0).has_value());
  for (auto* w : {&occ, &fre}) expectRaysAgree(*w, 2000, 20.0, 23);
}

TEST(MapFrame, AWorldBoxTooLargeForTheGridIsRefusedBeforeAllocation) {
  const Aabb huge{Vec3(-1e5, -1e5, -1e5), Vec3(1e5, 1e5, 1e5)};
  try {
    (void)OccupancyWorld(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "huge", kMaxGridBytes, huge);
    FAIL() << "expected MapError";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a smaller world box (world.bounds_m)"), std::string::npos)
        << e.what();
  }
}

// Walls along a segment (radio links): the cell walk against dense sampling of the segment.
TEST(Walls, TheCellWalkCountsWhatDenseSamplingCounts) {
  for (const bool unknownBlocks : {false, true}) {
    const OccupancyWorld w(vmcs::testing::blockWorld(true, -5, -5, -3), UnknownPolicy::Occupied, "block");
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> u(-6.0, 6.0);
    int withWalls = 0;
    for (int r = 0; r < 2000; ++r) {
      const double ax = u(rng), ay = u(rng), az = u(rng) * 0.5, bx = u(rng), by = u(rng), bz = u(rng) * 0.5;
      const Vec3 a(ax, ay, az), b(bx, by, bz);
      // Brute force: 20000 samples along the segment, a wall = a run of blocking samples.
      int brute = 0;
      bool in = false;
      for (int k = 0; k <= 20000; ++k) {
        const Vec3 p = a + (b - a) * (k / 20000.0);
        const Cell c = w.bounds().contains(p) ? w.cellAt(p) : Cell::Free;
        const bool blocking = c == Cell::Occupied || (unknownBlocks && c == Cell::Unknown);
        if (blocking && !in) ++brute;
        in = blocking;
      }
      const int walls = w.wallsCrossed(a, b, unknownBlocks);
      // Sampling can miss a corner the segment only grazes: allow that, nothing else.
      if (walls != brute) {
        EXPECT_EQ(std::abs(walls - brute), 1) << "segment " << r;
        continue;
      }
      withWalls += walls > 0 ? 1 : 0;
    }
    EXPECT_GT(withWalls, 200);
  }
  const OccupancyWorld w(vmcs::testing::blockWorld(false, -5, -5, -3), UnknownPolicy::Occupied, "block");
  EXPECT_EQ(w.wallsCrossed(Vec3(-4, 0, -1), Vec3(4, 0, -1), false), 1);  // through the block
  EXPECT_EQ(w.wallsCrossed(Vec3(-4, 0, 2), Vec3(4, 0, 2), false), 0);    // above it
  EXPECT_EQ(w.wallsCrossed(Vec3(0, 0, -1), Vec3(0, 0, -1), false), 1);   // a point inside it
  EXPECT_EQ(OpenSpace().wallsCrossed(Vec3(1, 1, 1), Vec3(50, 50, 20), true), 0);
}

TEST(Grid, ClearanceStaysExactOnAxesLongerThanAFloatSquares) {
  // 6000 cells along x (3 km at 0.5 m): q * q passes 2^24, past which float parabola
  // intersections lose whole cells (the transform now intersects in double). Obstacles 1
  // to 10 cells apart near cell 5000. (Float passed this 1D case too: a guard, not a repro.)
  auto t = std::make_shared<octomap::OcTree>(0.5);
  const std::vector<int> occupied{4990, 5000, 5002, 5003, 5005, 5008, 5011, 5015};
  for (int i = 0; i < 6000; ++i) {
    const bool occ = std::find(occupied.begin(), occupied.end(), i) != occupied.end();
    t->updateNode(octomap::point3d(0.25f + 0.5f * static_cast<float>(i), 0.25f, 0.25f), occ, true);
  }
  t->updateInnerOccupancy();
  const OccupancyWorld w(t, UnknownPolicy::Free, "line");
  ASSERT_GE(w.gridBox().size().x(), 2999.0);
  for (int i = 4970; i < 5030; ++i) {
    int nearest = 1 << 30;
    for (const int o : occupied) nearest = std::min(nearest, std::abs(i - o));
    const Vec3 c = w.gridBox().min + Vec3(0.5 * i + 0.25, 0.25, 0.25);
    const double expected = nearest == 0 ? 0.0 : (nearest - 0.5) * 0.5;  // to the nearest cell's surface
    EXPECT_NEAR(w.clearance(c), expected, 1e-3) << "cell " << i;
    EXPECT_LE(w.clearanceLowerBound(c), std::max(0.0, (nearest - 0.5) * 0.5)) << "cell " << i;
  }
}
