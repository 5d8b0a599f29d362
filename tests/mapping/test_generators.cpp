// World generators: reproducible, honouring density and the free start area.
#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <sstream>

using namespace vmcs::mapping;

namespace {
GeneratorOptions small(WorldKind k, std::uint64_t seed, double density) {
  GeneratorOptions o;
  o.kind = k;
  o.seed = seed;
  o.density = density;
  o.size = Vec3(40, 40, 20);
  o.resolution = 0.5;
  o.clearRadius = 5.0;
  return o;
}
std::string bytesOf(const octomap::OcTree& t) {
  std::ostringstream os;
  t.writeBinaryConst(os);
  return os.str();
}
}  // namespace

TEST(Generators, SameSeedSameWorldOtherSeedOtherWorld) {
  for (WorldKind k : {WorldKind::Forest, WorldKind::Urban, WorldKind::Boxes}) {
    const auto a = generateWorld(small(k, 3, 0.1));
    const auto b = generateWorld(small(k, 3, 0.1));
    const auto c = generateWorld(small(k, 4, 0.1));
    EXPECT_EQ(bytesOf(*a), bytesOf(*b)) << toString(k);
    EXPECT_NE(bytesOf(*a), bytesOf(*c)) << toString(k);
  }
}

TEST(Generators, EveryVoxelKnownDensityRoughlyMetCentreFree) {
  for (WorldKind k : {WorldKind::Forest, WorldKind::Urban, WorldKind::Boxes}) {
    const OccupancyWorld w(std::shared_ptr<octomap::OcTree>(generateWorld(small(k, 1, 0.1))), UnknownPolicy::Occupied,
                           toString(k));
    const MapInfo& i = w.info();
    EXPECT_NEAR(i.bounds.size().x(), 40.0, 1e-9);
    EXPECT_NEAR(i.bounds.size().z(), 20.0, 1e-9);
    EXPECT_NEAR(i.unknownVolume, 0.0, 1e-6) << toString(k);
    const double frac = i.occupiedVolume / i.bounds.size().prod();
    EXPECT_GT(frac, 0.005) << toString(k);
    EXPECT_LT(frac, 0.3) << toString(k);
    EXPECT_TRUE(w.isFree(Vec3(20, 20, 10), 4.0)) << toString(k);  // the clear ball around the centre
  }
}

TEST(Generators, DensityScalesClutter) {
  const OccupancyWorld sparse(std::shared_ptr<octomap::OcTree>(generateWorld(small(WorldKind::Forest, 1, 0.02))),
                              UnknownPolicy::Occupied);
  const OccupancyWorld dense(std::shared_ptr<octomap::OcTree>(generateWorld(small(WorldKind::Forest, 1, 0.2))),
                             UnknownPolicy::Occupied);
  EXPECT_GT(dense.info().occupiedVolume, 3.0 * sparse.info().occupiedVolume);
}

TEST(Generators, RejectsBadOptions) {
  GeneratorOptions o = small(WorldKind::Boxes, 1, 0.0);
  EXPECT_THROW((void)generateWorld(o), std::invalid_argument);
  o.density = 0.9;
  EXPECT_THROW((void)generateWorld(o), std::invalid_argument);
  o.density = 0.1;
  o.resolution = 0.0;
  EXPECT_THROW((void)generateWorld(o), std::invalid_argument);
  EXPECT_THROW((void)parseWorldKind("jungle"), std::invalid_argument);
}

TEST(Generators, AnOriginMovesTheSameWorld) {
  GeneratorOptions o = small(WorldKind::Forest, 5, 0.1);
  auto a = generateWorld(o);
  o.origin = Vec3(-20, -20, -10);
  auto b = generateWorld(o);
  const OccupancyWorld wa(std::shared_ptr<octomap::OcTree>(a.release()), UnknownPolicy::Occupied, "a");
  const OccupancyWorld wb(std::shared_ptr<octomap::OcTree>(b.release()), UnknownPolicy::Occupied, "b");
  EXPECT_TRUE(wb.bounds().min.isApprox(Vec3(-20, -20, -10)));
  EXPECT_TRUE(wb.bounds().max.isApprox(Vec3(20, 20, 10)));
  int occupied = 0;
  for (double x = 0.25; x < 40; x += 0.5)
    for (double y = 0.25; y < 40; y += 0.5)
      for (double z = 0.25; z < 20; z += 2.0) {
        const Cell c = wa.cellAt(Vec3(x, y, z));
        ASSERT_EQ(c, wb.cellAt(Vec3(x - 20, y - 20, z - 10))) << x << " " << y << " " << z;
        occupied += c == Cell::Occupied ? 1 : 0;
      }
  EXPECT_GT(occupied, 0);
  o.origin = Vec3(0.3, 0, 0);  // off the voxel lattice
  EXPECT_THROW((void)generateWorld(o), std::invalid_argument);
}
