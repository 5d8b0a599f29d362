// Recordings (vmcs run --record): the format round trip against the simulator's own
// series, target deltas, collision flags, thinning, and corrupt files.
#include "../mapping/map_fixtures.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/mission.hpp"
#include "vmcs/swarm/recording.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/simulator.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

using namespace vmcs::swarm;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vmcs_rec_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// Runs @p sim to the end while recording into @p dir at @p interval s.
long long recordRun(Simulator& sim, const vmcs::mapping::Environment& env, const fs::path& dir, double interval) {
  RecordingWriter w(dir, sim, env, interval);
  sim.addObserver(w);
  sim.run();
  w.finish(sim);
  sim.removeObserver(w);
  return w.frames();
}

/// A mission in open space run to the end with a recording in a scratch folder.
struct RecordedOpenRun {
  RecordedOpenRun(Scenario scenario, const std::string& name, double interval)
      : s(std::move(scenario)), env(s.world.size), c(vmcsOptionsFor(s)), sim(s, env, c), dir(scratch(name)) {
    frames = recordRun(sim, env, dir, interval);
    rec = readRecording(dir);
  }
  ~RecordedOpenRun() { fs::remove_all(dir); }
  Scenario s;
  vmcs::mapping::OpenSpace env;
  VmcsController c;
  Simulator sim;
  fs::path dir;
  long long frames = 0;
  Recording rec;
};

/// R_k of every target after applying the spawns and updates of frames [0, f].
std::vector<double> remainingAt(const std::vector<RecordedFrame>& frames, std::size_t f, std::size_t ntargets) {
  std::vector<double> r(ntargets, std::nan(""));
  for (std::size_t i = 0; i <= f; ++i) {
    for (const auto& s : frames[i].spawns) r[s.id] = s.initialLoad;
    for (const auto& u : frames[i].updates) r[u.id] = u.remaining;
  }
  return r;
}

/// A controller that flies every UV at constant velocity (into whatever is in the way).
class Straight final : public Controller {
 public:
  explicit Straight(Vec3 v) : v_(std::move(v)) {}
  void decide(const StepContext& /*ctx*/, std::span<Operation> ops) override {
    for (Operation& o : ops) o.velocity = v_;
  }
  [[nodiscard]] std::string name() const override { return "straight"; }

 private:
  Vec3 v_;
};

}  // namespace

TEST(Recording, RoundTripMatchesTheSimulatorSeries) {
  Scenario base;  // the default mission
  base.seed = 4;
  const RecordedOpenRun run(base, "roundtrip", base.time.uvSampleInterval);
  const Scenario& s = run.s;
  const Simulator& sim = run.sim;
  const Recording& rec = run.rec;
  const fs::path& dir = run.dir;
  ASSERT_EQ(static_cast<long long>(rec.frames.size()), run.frames);
  EXPECT_EQ(rec.header["num_uvs"], s.uvs.count);
  EXPECT_EQ(rec.header["num_targets"], sim.targets().size());
  EXPECT_EQ(rec.header["completed"], sim.summary().completed);

  // Frames at the uvs.csv sample times hold exactly what uvs.csv holds.
  const auto n = static_cast<std::size_t>(s.uvs.count);
  const auto& series = sim.uvSeries();
  ASSERT_EQ(series.size() / n + 1, rec.frames.size());  // + the final state
  for (std::size_t f = 0; f + 1 < rec.frames.size(); ++f) {
    const RecordedFrame& fr = rec.frames[f];
    ASSERT_EQ(fr.uvs.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      const UvSample& u = series[f * n + i];
      ASSERT_DOUBLE_EQ(fr.time, u.time);
      EXPECT_NEAR(fr.uvs[i].x, u.position.x(), 1e-4);
      EXPECT_NEAR(fr.uvs[i].y, u.position.y(), 1e-4);
      EXPECT_NEAR(fr.uvs[i].z, u.position.z(), 1e-4);
      EXPECT_NEAR(fr.uvs[i].load, u.load, 1e-4);
      EXPECT_EQ(fr.uvs[i].trueHops, u.trueHops);
      EXPECT_EQ(fr.uvs[i].believedHops, u.believedHops);
      EXPECT_EQ((fr.uvs[i].flags & kFlagConnected) != 0, u.trueHops > 0);
      for (int k = 0; k < 2; ++k) {
        const std::int16_t want =
            k < u.nextHops.size ? static_cast<std::int16_t>(u.nextHops.ids[static_cast<std::size_t>(k)]) : kNoHop;
        EXPECT_EQ(fr.uvs[i].nextHops[k], want);
      }
    }
  }
  // The last frame is the final state.
  const RecordedFrame& last = rec.frames.back();
  EXPECT_DOUBLE_EQ(last.time, sim.time());
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(last.uvs[i].load, sim.uvs()[i].load, 1e-4);
  // Targets: spawned once each, and the deltas rebuild every R_k at the end.
  const auto r = remainingAt(rec.frames, rec.frames.size() - 1, sim.targets().size());
  for (std::size_t k = 0; k < sim.targets().size(); ++k) EXPECT_NEAR(r[k], sim.targets()[k].remaining, 1e-3) << k;
  // Load is conserved frame by frame in the recording too: spawned = remaining + carried + delivered,
  // so remaining + carried never exceeds what spawned.
  double spawned = 0;
  for (std::size_t f = 0; f < rec.frames.size(); ++f) {
    for (const auto& sp : rec.frames[f].spawns) spawned += sp.initialLoad;
    const auto rf = remainingAt(rec.frames, f, sim.targets().size());
    double held = 0;
    for (double v : rf) held += std::isnan(v) ? 0.0 : v;
    for (const auto& u : rec.frames[f].uvs) held += u.load;
    EXPECT_LE(held, spawned + 1e-2);
  }
  // The file is exactly the documented layout.
  std::uintmax_t expect = 0;
  for (const auto& f : rec.frames) expect += 28 + 28 * n + 24 * f.spawns.size() + 8 * f.updates.size();
  EXPECT_EQ(fs::file_size(dir / kRecordingFramesFile), expect);
}

TEST(Recording, DoesNotChangeTheRun) {
  Scenario s;
  s.seed = 7;
  const vmcs::mapping::OpenSpace env(s.world.size);
  VmcsController c1(vmcsOptionsFor(s)), c2(vmcsOptionsFor(s));
  Simulator plain(s, env, c1), recorded(s, env, c2);
  plain.run();
  const fs::path dir = scratch("unchanged");
  (void)recordRun(recorded, env, dir, 0.05);
  const RunSummary a = plain.summary(), b = recorded.summary();
  EXPECT_EQ(a.completionTime, b.completionTime);
  EXPECT_EQ(a.deliveredLoad, b.deliveredLoad);
  EXPECT_EQ(a.minUvDistance, b.minUvDistance);
  EXPECT_EQ(a.perUvCollected, b.perUvCollected);
  fs::remove_all(dir);
}

TEST(Recording, ObstaclesAndCollisionsAreRecorded) {
  // UVs start beside a block and fly into it: the collision flags and counters must show it.
  const vmcs::mapping::OccupancyWorld env(vmcs::testing::blockWorld(false), vmcs::mapping::UnknownPolicy::Occupied,
                                          "block");
  Scenario s;
  s.world.size = env.bounds().size();
  s.uvs.count = 3;
  s.uvs.startRadius = 1.0;
  s.uvs.startSpacing = 0.3;
  s.uvs.bodyRadius = 0.2;
  s.world.placementClearance = 0.2;
  s.mission.gateway = Vec3(2.0, 5.0, 2.0);
  s.mission.targetCount = 1;
  s.mission.targetMargin = 0.5;
  s.time.timeout = 3.0;
  Straight c(Vec3(2.0, 0.0, 0.0));  // +x into the block at x = 4
  Simulator sim(s, env, c);
  const fs::path dir = scratch("collide");
  (void)recordRun(sim, env, dir, 0.1);
  const Recording rec = readRecording(dir);
  const RunSummary sum = sim.summary();
  ASSERT_GT(sum.collisions, 0);
  EXPECT_EQ(rec.frames.back().obstacleCollisions, static_cast<std::uint32_t>(sum.collisions));
  int flagged = 0;
  for (const auto& f : rec.frames) {
    for (const auto& u : f.uvs) flagged += (u.flags & kFlagObstacleCollision) != 0;
  }
  EXPECT_GT(flagged, 0);
  // The obstacle file holds the block's visible surface: its cells, none interior.
  const vmcs::mapping::VoxelSet vox = env.surfaceVoxels();
  ASSERT_EQ(rec.obstacles.cells.size(), vox.cells.size());
  EXPECT_DOUBLE_EQ(rec.obstacles.resolution, 0.5);
  // The block is 4 x 4 x 8 cells = 128; hidden: the 2 x 2 core of layers 1-6 (layer 0 touches the grid edge).
  EXPECT_EQ(vox.cells.size(), 128u - 2u * 2u * 6u);
  for (const auto& cell : rec.obstacles.cells) {
    const Vec3 centre = rec.obstacles.origin + (Vec3(cell[0], cell[1], cell[2]) + Vec3::Constant(0.5)) * 0.5;
    EXPECT_EQ(env.cellAt(centre), vmcs::mapping::Cell::Occupied);
  }
  fs::remove_all(dir);
}

TEST(Recording, ThinningKeepsEndsAndMergesTargetDeltas) {
  Scenario base;
  base.seed = 2;
  base.mission.schedule = TargetSchedule::Continuous;
  base.mission.interval = 0.7;
  base.time.timeout = 20.0;
  const RecordedOpenRun run(base, "thin", 0.1);
  const Recording& rec = run.rec;
  const Simulator& sim = run.sim;
  const std::size_t nt = sim.targets().size();
  ASSERT_GT(nt, 10u);
  for (std::size_t keep : {2u, 7u, 50u, 199u}) {
    const auto thin = thinFrames(rec.frames, keep);
    ASSERT_EQ(thin.size(), keep);
    EXPECT_EQ(thin.front().time, rec.frames.front().time);
    EXPECT_EQ(thin.back().time, rec.frames.back().time);
    // Each kept frame rebuilds the same target state as the full recording at that time.
    std::map<double, std::size_t> index;
    for (std::size_t f = 0; f < rec.frames.size(); ++f) index[rec.frames[f].time] = f;
    for (std::size_t k = 0; k < thin.size(); ++k) {
      const std::size_t f = index.at(thin[k].time);
      const auto a = remainingAt(thin, k, nt), b = remainingAt(rec.frames, f, nt);
      for (std::size_t id = 0; id < nt; ++id) {
        if (std::isnan(b[id])) {
          EXPECT_TRUE(std::isnan(a[id]));
        } else {
          EXPECT_FLOAT_EQ(static_cast<float>(a[id]), static_cast<float>(b[id]));
        }
      }
    }
    // Round trip through the encoder.
    std::vector<std::uint8_t> bytes;
    encodeFrames(thin, bytes);
    EXPECT_GT(bytes.size(), 0u);
  }
}

TEST(Recording, CorruptFilesAreReportedByName) {
  Scenario base;
  base.time.timeout = 3.0;
  const RecordedOpenRun run(base, "corrupt", 0.1);
  const fs::path& dir = run.dir;
  ASSERT_NO_THROW((void)readRecording(dir));
  const fs::path bin = dir / kRecordingFramesFile;
  const auto size = fs::file_size(bin);
  auto expectError = [&](const std::string& fileName) {
    try {
      (void)readRecording(dir);
      ADD_FAILURE() << "no error for a corrupt " << fileName;
    } catch (const RecordingError& e) {
      EXPECT_NE(std::string(e.what()).find(fileName), std::string::npos) << e.what();
    }
  };
  fs::copy_file(bin, dir / "good.bin");
  fs::resize_file(bin, size - 5);  // truncated
  expectError("recording.bin");
  {
    std::fstream f(bin, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(0);
    f.write("XXXX", 4);  // bad magic
  }
  expectError("recording.bin");
  fs::copy_file(dir / "good.bin", bin, fs::copy_options::overwrite_existing);
  {
    std::fstream f(bin, std::ios::in | std::ios::out | std::ios::binary);
    const float nan = std::nanf("");
    f.seekp(28);
    f.write(reinterpret_cast<const char*>(&nan), 4);  // NaN position of UV 0
  }
  expectError("recording.bin");
  fs::copy_file(dir / "good.bin", bin, fs::copy_options::overwrite_existing);
  std::ofstream(dir / kRecordingObstaclesFile) << "nope";
  expectError("obstacles.bin");
  std::ofstream(dir / kRecordingHeaderFile) << "{\"format\": \"vmcs-recording\", \"version\": 99}";
  expectError("recording.json");
  fs::remove(dir / kRecordingHeaderFile);
  expectError("recording.json");
}

// Header fields of the wrong JSON type are refused by name (the fuzzer found obstacles as an
// array escaping the reader as a JSON library error).
TEST(Recording, HeaderFieldsOfTheWrongTypeAreReportedByName) {
  Scenario base;
  base.time.timeout = 3.0;
  const RecordedOpenRun run(base, "badtypes", 0.1);
  const fs::path header = run.dir / kRecordingHeaderFile;
  ASSERT_NO_THROW((void)readRecording(run.dir));
  std::ifstream in(header);
  const nlohmann::json good = nlohmann::json::parse(in);
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> cases{
      {"obstacles",
       [](nlohmann::json& h) {
         h["obstacles"] = nlohmann::json::array({1, 2});
       }},
      {"obstacles.resolution_m", [](nlohmann::json& h) { h["obstacles"]["resolution_m"] = "fine"; }},
      {"obstacles.origin_m",
       [](nlohmann::json& h) {
         h["obstacles"]["origin_m"] = {0, "y", 0};
       }},
  };
  for (const auto& [field, spoil] : cases) {
    nlohmann::json h = good;
    spoil(h);
    std::ofstream(header) << h.dump();
    try {
      (void)readRecording(run.dir);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const RecordingError& e) {
      EXPECT_NE(std::string(e.what()).find(field + ":"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("recording.json"), std::string::npos) << e.what();
    }
  }
}

// With world.sensing_map the recording holds the station's sensed map: its occupied cells,
// each with the time the station first held it, as the simulator's own map has them; a
// damaged sensed.bin is reported by name.
TEST(Recording, TheStationsSensedMapIsRecorded) {
  Scenario s;
  s.world.map = std::string(VMCS_SOURCE_DIR) + "/maps/forest.bt";
  s.world.sensingMap = true;
  s.uvs.count = 4;
  s.time.timeout = 4.0;
  auto env = loadEnvironment(s);
  VmcsController c(vmcsOptionsFor(s));
  auto sensor = makeSensor(s, *env, true);
  Simulator sim(s, *env, c, sensor.get());
  const fs::path dir = scratch("sensed");
  (void)recordRun(sim, *env, dir, 0.1);
  const Recording rec = readRecording(dir);
  const auto cells = sim.sensingMaps()->station().occupiedCells();
  ASSERT_GT(cells.size(), 20u);
  ASSERT_EQ(rec.sensed.size(), cells.size());
  EXPECT_DOUBLE_EQ(rec.sensedResolution, 0.5);
  EXPECT_EQ(rec.header["sensed"]["count"].get<std::size_t>(), cells.size());
  const auto& truth = dynamic_cast<const vmcs::mapping::OccupancyWorld&>(*env);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    EXPECT_EQ(rec.sensed[k].x, static_cast<float>(cells[k].centre.x()));
    EXPECT_EQ(rec.sensed[k].time, static_cast<float>(cells[k].firstOccupied));
    EXPECT_EQ(truth.cellAt(cells[k].centre), vmcs::mapping::Cell::Occupied) << cells[k].centre.transpose();
    EXPECT_LE(rec.sensed[k].time, rec.frames.back().time + 1e-6);
  }
  std::ofstream(dir / kRecordingSensedFile) << "VMSN";
  try {
    (void)readRecording(dir);
    ADD_FAILURE() << "no error for a truncated sensed.bin";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("sensed.bin"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
