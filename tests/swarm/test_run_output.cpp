// Output files: the summary.json contract and all-or-nothing folders.
#include "vmcs/swarm/run_output.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

using namespace vmcs::swarm;
namespace fs = std::filesystem;

namespace {
fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("vmcs_test_" + name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(p);
  return p;
}
}  // namespace

TEST(RunOutput, SummaryHasTheContractFields) {
  Scenario s;
  const vmcs::mapping::OpenSpace env(s.world.size);
  VmcsController c(vmcsOptionsFor(s));
  Simulator sim(s, env, c);
  sim.run();
  const nlohmann::json j = summaryJson(sim.summary());
  for (const char* k :
       {"scheme", "seed", "num_uvs", "num_targets", "completed", "completion_time_s", "total_load", "delivered_load",
        "min_uv_distance_m", "connectivity_fraction", "jain_fairness", "sim_time_s", "wall_time_s", "cpu_time_s"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  // The loop's thread CPU time: positive, and no more than its wall time (plus clock granularity).
  EXPECT_GT(j["cpu_time_s"].get<double>(), 0.0);
  EXPECT_LE(j["cpu_time_s"].get<double>(), j["wall_time_s"].get<double>() + 2e-3);
  EXPECT_EQ(j["scheme"], "vmcs");
  EXPECT_EQ(j["num_uvs"], s.uvs.count);
  EXPECT_TRUE(j["completed"].is_boolean());

  const fs::path dir = tempDir("outputs");
  {
    StagedDirectory out(dir);
    writeRunOutputs(sim, out.path());
    EXPECT_FALSE(fs::exists(dir));  // nothing visible before commit
    out.commit();
  }
  for (const char* f : {"summary.json", "timeseries.csv", "uvs.csv", "targets.csv", "scenario.yaml"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  std::ifstream ts(dir / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_EQ(header.rfind("time_s,remaining_load,", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(ts, line);) ++rows;
  EXPECT_NEAR(rows, sim.summary().simTime / s.time.sampleInterval, 2);
  fs::remove_all(dir);
}

TEST(RunOutput, UncommittedStagingLeavesNothing) {
  const fs::path dir = tempDir("abandoned");
  fs::path staging;
  {
    StagedDirectory out(dir);
    staging = out.path();
    std::ofstream(out.path() / "summary.json") << "{}";
  }
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(staging));
}

TEST(RunOutput, RefusesToReplaceAForeignFolder) {
  const fs::path dir = tempDir("foreign");
  fs::create_directories(dir);
  std::ofstream(dir / "thesis.tex") << "precious";
  EXPECT_THROW(StagedDirectory{dir}, OutputError);
  EXPECT_TRUE(fs::exists(dir / "thesis.tex"));
  fs::remove_all(dir);
}

TEST(RunOutput, ReplacesAPreviousRun) {
  const fs::path dir = tempDir("previous");
  fs::create_directories(dir);
  std::ofstream(dir / kRunMarker) << "{}";
  std::ofstream(dir / "summary.json") << "{\"old\": true}";
  std::ofstream(dir / "recording.bin") << "x";  // ours, from an earlier --record run
  {
    StagedDirectory out(dir);
    std::ofstream(out.path() / "summary.json") << "{\"new\": true}";
    out.commit();
  }
  EXPECT_FALSE(fs::exists(dir / "recording.bin"));
  EXPECT_TRUE(fs::exists(dir / kRunMarker));
  std::ifstream f(dir / "summary.json");
  std::string body((std::istreambuf_iterator<char>(f)), {});
  EXPECT_NE(body.find("new"), std::string::npos);
  fs::remove_all(dir);
}

// Issue 17: a summary.json alone made a folder "a previous run", and every other file in it
// was deleted with it. Now only folders this tool wrote are replaced.
TEST(RunOutput, NeverDeletesWhatItDidNotWrite) {
  const fs::path dir = tempDir("foreign");
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << "{}";
  std::ofstream(dir / "data.csv") << "precious";
  EXPECT_THROW(StagedDirectory{dir}, OutputError);  // no marker
  std::ofstream(dir / kRunMarker) << "{}";
  EXPECT_THROW(StagedDirectory{dir}, OutputError);  // marker, but data.csv is not ours
  EXPECT_TRUE(fs::exists(dir / "data.csv"));
  // A file appearing during the run is caught at commit, before anything is replaced.
  fs::remove(dir / "data.csv");
  {
    StagedDirectory out(dir);
    std::ofstream(dir / "added-meanwhile.txt") << "keep";
    EXPECT_THROW(out.commit(), OutputError);
  }
  EXPECT_TRUE(fs::exists(dir / "added-meanwhile.txt"));
  for (const auto& e : fs::directory_iterator(dir.parent_path())) {
    const std::string name = e.path().filename().string();
    EXPECT_FALSE(name.find(dir.filename().string()) != std::string::npos && name.find(".partial") != std::string::npos)
        << "staging folder left behind: " << e.path();
  }
  fs::remove_all(dir);
}
