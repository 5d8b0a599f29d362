// Occupancy built from sensing: the sensed map converges to the truth over what was seen, and
// the station only learns what connected UVs reported.
#include "../mapping/map_fixtures.hpp"
#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/mapping/sensed_map.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/ray_sensor.hpp"
#include "vmcs/swarm/sensing_map.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cstdio>

using namespace vmcs::swarm;
using vmcs::mapping::OccupancyWorld;
using vmcs::mapping::SensedMap;
using vmcs::mapping::UnknownPolicy;

namespace {
/// A dense scan pattern: 64 x 32 rays of 12 m.
RaySensor denseSensor(const OccupancyWorld& w) {
  RaySensorOptions o;
  o.pattern = "sphere";
  o.horizontalRays = 64;
  o.verticalRays = 32;
  RaySensor s(w, o, 12.0, 1, 1);
  s.keepScans(true);
  return s;
}
}  // namespace

TEST(SensingMap, ConvergesToTheTruthOverTheObservedVolume) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  RaySensor sensor = denseSensor(w);
  SensedMap m(w.resolution());
  std::vector<WeightedPoint> pts;
  double t = 0.0;
  long long previous = 0;
  // A scan pattern around the block: more scans, more of the truth known, and it agrees.
  for (const Vec3& p : {Vec3(2, 2, 2), Vec3(8, 2, 2), Vec3(8, 8, 2), Vec3(2, 8, 2), Vec3(5, 2, 5), Vec3(5, 8, 5)}) {
    pts.clear();
    sensor.sense(0, p, t, pts);
    t += 1.0;
    const SensorScan* scan = sensor.lastScan(0);
    ASSERT_NE(scan, nullptr);
    m.insertScan(scan->origin, scan->hits, scan->missEnds, scan->range);
    const auto a = m.agreementWith(w, w.bounds());
    EXPECT_GE(a.cells, previous);
    previous = a.cells;
  }
  const auto a = m.agreementWith(w, w.bounds());
  const long long total = static_cast<long long>(w.gridDims()[0]) * w.gridDims()[1] * w.gridDims()[2];
  EXPECT_GT(a.cells, total / 2) << "seen " << a.cells << " of " << total;
  EXPECT_GT(a.fraction, 0.97) << a.cells << " cells";
  // The block's faces were seen as occupied.
  const octomap::OcTreeNode* face = m.tree().search(4.25, 5.0, 2.0);
  ASSERT_NE(face, nullptr);
  EXPECT_TRUE(m.tree().isNodeOccupied(face));
  // A scan reused from an earlier step is not handed out again.
  pts.clear();
  sensor.sense(0, Vec3(2, 2, 2), t - 0.999, pts);
  EXPECT_EQ(sensor.lastScan(0), nullptr);
}

TEST(SensingMap, TheStationLearnsWhatADisconnectedUvSawWhenItReconnects) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  RaySensor sensor = denseSensor(w);
  SensingMaps maps(2, w.resolution(), "");
  std::vector<WeightedPoint> pts;
  sensor.sense(0, Vec3(2, 2, 2), 0.0, pts);
  maps.record(0, *sensor.lastScan(0), 0.0, 2.0);
  const std::vector<int> away{-1, -1}, back{2, -1};
  maps.deliver(away, 1.0);
  EXPECT_EQ(maps.station().knownVolume(), 0.0);
  EXPECT_GT(maps.uv(0).knownVolume(), 0.0);
  EXPECT_EQ(maps.pending(), 1);
  maps.deliver(back, 2.0);
  EXPECT_EQ(maps.pending(), 0);
  EXPECT_DOUBLE_EQ(maps.station().knownVolume(), maps.uv(0).knownVolume());
  EXPECT_EQ(maps.uv(1).knownVolume(), 0.0);
  // At most sensing_rate_hz scans per UV go in: one 0.1 s later is skipped at 2 Hz.
  sensor.sense(0, Vec3(8, 8, 2), 0.1 + 1.0, pts);
  maps.record(0, *sensor.lastScan(0), 0.1, 2.0);
  EXPECT_EQ(maps.inserted(), 1);
}

TEST(SensingMap, AMissionBuildsTheMapsAndWritesThem) {
  Scenario s;
  s.world.map = std::string(VMCS_SOURCE_DIR) + "/maps/forest.bt";
  s.world.sensingMap = true;
  s.uvs.count = 4;
  s.time.timeout = 4.0;
  Mission m(s);
  const RunSummary r = m.run();
  ASSERT_TRUE(r.stationMappedVolume.has_value());
  EXPECT_GT(*r.stationMappedVolume, 1000.0);
  EXPECT_GT(r.sensingScans, 4 * 4);
  double last = 0.0;
  for (const TimeSample& t : m.simulator().timeSeries()) {
    ASSERT_TRUE(t.mappedVolume.has_value());
    EXPECT_GE(*t.mappedVolume, last);
    last = *t.mappedVolume;
  }
  const auto& truth = dynamic_cast<const OccupancyWorld&>(m.environment());
  const auto a = m.simulator().sensingMaps()->station().agreementWith(truth, truth.bounds());
  EXPECT_GT(a.fraction, 0.97) << a.cells << " cells";
  // Sensing needs a map and a sensor.
  Scenario open;
  open.world.sensingMap = true;
  EXPECT_THROW((void)Mission(open), std::invalid_argument);
}

// The station plans in copies of its sensed map: a copy is a world of the given box, with what
// the map knows at the time of the copy, unknown cells per the policy chosen.
TEST(SensingMap, ACopyIsAWorldOfTheBoxThatLaterScansLeaveAlone) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  RaySensor sensor = denseSensor(w);
  SensedMap m(w.resolution());
  // Before any scan: all unknown (a world of the box all the same).
  const auto none = m.snapshot(UnknownPolicy::Free, w.bounds());
  EXPECT_TRUE(none->bounds().min.isApprox(w.bounds().min));
  EXPECT_TRUE(none->bounds().max.isApprox(w.bounds().max));
  EXPECT_EQ(none->cellAt(Vec3(5, 5, 2)), vmcs::mapping::Cell::Unknown);
  EXPECT_TRUE(none->isFree(Vec3(5, 5, 2), 0.5));
  EXPECT_FALSE(m.snapshot(UnknownPolicy::Occupied, w.bounds())->isFree(Vec3(5, 5, 2), 0.5));
  std::vector<WeightedPoint> pts;
  sensor.sense(0, Vec3(2, 5, 2), 0.0, pts);
  m.insertScan(sensor.lastScan(0)->origin, sensor.lastScan(0)->hits, sensor.lastScan(0)->missEnds, 12.0);
  EXPECT_EQ(m.revision(), 1);
  const auto first = m.snapshot(UnknownPolicy::Free, w.bounds());
  EXPECT_EQ(first->cellAt(Vec3(4.25, 5.0, 2.0)), vmcs::mapping::Cell::Occupied);  // the face seen
  EXPECT_EQ(first->cellAt(Vec3(3.0, 5.0, 2.0)), vmcs::mapping::Cell::Free);       // in front of it
  EXPECT_EQ(first->cellAt(Vec3(5.75, 5.0, 2.0)), vmcs::mapping::Cell::Unknown);   // its far side
  EXPECT_FALSE(first->isFree(Vec3(3.6, 5.0, 2.0), 0.5));
  sensor.sense(0, Vec3(8, 5, 2), 1.0, pts);
  m.insertScan(sensor.lastScan(0)->origin, sensor.lastScan(0)->hits, sensor.lastScan(0)->missEnds, 12.0);
  EXPECT_EQ(m.revision(), 2);
  EXPECT_EQ(first->cellAt(Vec3(5.75, 5.0, 2.0)), vmcs::mapping::Cell::Unknown);  // the copy stays
  EXPECT_EQ(m.snapshot(UnknownPolicy::Free, w.bounds())->cellAt(Vec3(5.75, 5.0, 2.0)), vmcs::mapping::Cell::Occupied);
}

// A recording draws the station's map cell by cell as it learnt them: each occupied cell with
// the time a scan first marked it, a prior's cells (even pruned ones) from time 0.
TEST(SensingMap, OccupiedCellsKeepTheTimeTheyWereFirstSeen) {
  const OccupancyWorld w(vmcs::testing::blockWorld(false), UnknownPolicy::Occupied, "block");
  RaySensor sensor = denseSensor(w);
  SensedMap m(w.resolution());
  m.trackOccupiedTimes();
  std::vector<WeightedPoint> pts;
  sensor.sense(0, Vec3(2, 5, 2), 0.0, pts);
  m.insertScan(sensor.lastScan(0)->origin, sensor.lastScan(0)->hits, sensor.lastScan(0)->missEnds, 12.0, 3.0);
  sensor.sense(0, Vec3(8, 5, 2), 1.0, pts);
  m.insertScan(sensor.lastScan(0)->origin, sensor.lastScan(0)->hits, sensor.lastScan(0)->missEnds, 12.0, 7.0);
  const auto cells = m.occupiedCells();
  ASSERT_FALSE(cells.empty());
  int early = 0, late = 0;
  for (const auto& c : cells) {
    EXPECT_EQ(w.cellAt(c.centre), vmcs::mapping::Cell::Occupied) << c.centre.transpose();  // only true obstacles
    early += c.firstOccupied == 3.0 ? 1 : 0;
    late += c.firstOccupied == 7.0 ? 1 : 0;
    if (c.centre.x() < 4.5) {
      EXPECT_EQ(c.firstOccupied, 3.0) << "the face toward the first scan";
    }
    if (c.centre.x() > 5.5) {
      EXPECT_EQ(c.firstOccupied, 7.0) << "the face toward the second";
    }
  }
  EXPECT_GT(early, 0);
  EXPECT_GT(late, 0);
  EXPECT_EQ(static_cast<std::size_t>(early + late), cells.size());

  // A prior written to a file (OctoMap prunes the block into larger leaves): all 128 cells.
  const std::string file = ::testing::TempDir() + "vmcs_prior_block.bt";
  vmcs::mapping::writeBinaryTree(*vmcs::testing::blockWorld(false), file);
  const auto prior = SensedMap::fromPrior(file);
  prior->trackOccupiedTimes();
  const auto priorCells = prior->occupiedCells();
  EXPECT_EQ(priorCells.size(), 4u * 4u * 8u);
  for (const auto& c : priorCells) {
    EXPECT_EQ(c.firstOccupied, 0.0);
    EXPECT_EQ(w.cellAt(c.centre), vmcs::mapping::Cell::Occupied);
  }
  std::remove(file.c_str());
}

// The maps are the station's and the OMPL scheme's business: VMCS decides from its sensor
// alone, so building them changes none of its moves.
TEST(SensingMap, BuildingTheMapsChangesNoVmcsDecision) {
  Scenario s;
  s.world.map = std::string(VMCS_SOURCE_DIR) + "/maps/forest.bt";
  s.uvs.count = 4;
  s.time.timeout = 3.0;
  Mission plain(s);
  s.world.sensingMap = true;
  Mission mapped(s);
  const RunSummary a = plain.run(), b = mapped.run();
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.meanDistanceFlown, b.meanDistanceFlown);
  EXPECT_EQ(a.raysCast, b.raysCast);
  for (std::size_t i = 0; i < plain.simulator().uvs().size(); ++i)
    EXPECT_EQ(plain.simulator().uvs()[i].position, mapped.simulator().uvs()[i].position) << "UV " << i;
}

// A ray that enters a cell a hair from its edge (the hit point on the face, 7e-5 m from the
// neighbouring cell) marks that cell occupied, not the free neighbour a fixed nudge along the
// ray would reach (the failure this guards: forest.bt, a cyan cell drawn beside a tree).
TEST(SensingMap, AHitNearACellEdgeMarksTheCellTheRayEntered) {
  vmcs::mapping::SensedMap m(0.5);
  m.trackOccupiedTimes();
  const Vec3 origin(53.80394816, 62.08428472, 13.85662349);
  const Vec3 hit(52.00006898, 72.0, 11.0797779);  // on the face y = 72 of cell x in [52, 52.5)
  m.insertScan(origin, std::vector<Vec3>{hit}, {}, 20.0, 1.0);
  const auto cells = m.occupiedCells();
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_NEAR(cells[0].centre.x(), 52.25, 1e-9);
  EXPECT_NEAR(cells[0].centre.y(), 72.25, 1e-9);
  EXPECT_NEAR(cells[0].centre.z(), 11.25, 1e-9);
}

// The geodesic escape's view test on a sensed map: a segment is blocked only by an occupied
// cell it enters before its end (OctoMap's range limit counts to cell centres, so a cell just
// past the end would block and one the end is inside could be missed); unknown cells are free.
TEST(SensingMap, ASegmentIsBlockedOnlyByAnOccupiedCellItReaches) {
  vmcs::mapping::SensedMap map(0.5);
  map.insertScan(Vec3(1.1, 1.2, 1.3), std::vector<Vec3>{Vec3(5.25, 1.25, 1.25)}, {}, 20.0);  // cell x in [5, 5.5]
  EXPECT_TRUE(map.segmentClear(Vec3(1.1, 1.2, 1.3), Vec3(4.9, 1.2, 1.3))) << "ends 0.1 m before the cell";
  EXPECT_FALSE(map.segmentClear(Vec3(1.1, 1.2, 1.3), Vec3(5.05, 1.2, 1.3))) << "ends just inside it";
  EXPECT_FALSE(map.segmentClear(Vec3(1.1, 1.2, 1.3), Vec3(8.0, 1.2, 1.3))) << "crosses it";
  EXPECT_TRUE(map.segmentClear(Vec3(1.1, 1.2, 1.3), Vec3(8.0, 2.2, 1.3))) << "passes beside it";
  EXPECT_TRUE(map.segmentClear(Vec3(1.1, 9.2, 1.3), Vec3(8.0, 9.2, 1.3))) << "through unknown cells only";
  EXPECT_TRUE(map.segmentClear(Vec3(2, 2, 2), Vec3(2, 2, 2)));
}
