// Scenario YAML: round trip and every kind of bad input naming its field.
#include "scenario_fixtures.hpp"
#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/occupancy_world.hpp"
#include "vmcs/swarm/limits.hpp"
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>

using namespace vmcs::swarm;

namespace {
std::string errorOf(const std::string& yaml) { return vmcs::testing::parseError(yaml); }
}  // namespace

TEST(ScenarioIo, EmptyFileIsTheDefault) {
  const Scenario s = parseScenario("", "s.yaml");
  EXPECT_EQ(s.uvs.count, Scenario{}.uvs.count);
  EXPECT_EQ(s.scheme, "vmcs");
  const Scenario t = parseScenario("vmcs:\nuvs:\n", "s.yaml");  // empty sections too
  EXPECT_EQ(t.uvs.count, Scenario{}.uvs.count);
}

TEST(ScenarioIo, DumpParsesBackToTheSameScenario) {
  Scenario s;
  s.seed = 77;
  s.uvs.count = 23;
  s.mission.schedule = TargetSchedule::Continuous;
  s.mission.interval = 0.25;
  s.mission.gateway = Vec3(10.5, 20.25, 5.125);
  s.mission.completion = CompletionRule::TargetsEmpty;
  s.network.commRange = 40.0;
  s.options<VmcsOptions>().potentials.gainCollision = 12.5;
  s.options<VmcsOptions>().topology.strainRatio = 0.8;
  s.options<VmcsOptions>().extraMappings = {"tx_power"};
  s.mission.targetBroadcastRange = 55.0;
  const Scenario r = parseScenario(dumpScenario(s), "dump");
  EXPECT_EQ(dumpScenario(r), dumpScenario(s));
  EXPECT_EQ(r.seed, 77u);
  EXPECT_EQ(r.uvs.count, 23);
  EXPECT_EQ(r.mission.schedule, TargetSchedule::Continuous);
  ASSERT_TRUE(r.mission.gateway.has_value());
  EXPECT_EQ(*r.mission.gateway, Vec3(10.5, 20.25, 5.125));
  EXPECT_EQ(vmcsOptionsFor(r).potentials.commRange, 40.0);  // taken from network.range_m
  EXPECT_EQ(r.options<VmcsOptions>().extraMappings.size(), 1u);
  // The default scenario round-trips too (unlimited broadcast range, centre gateway).
  EXPECT_EQ(dumpScenario(parseScenario(dumpScenario(Scenario{}), "d")), dumpScenario(Scenario{}));
}

TEST(ScenarioIo, UnknownKeyNamesTheKey) {
  const auto e = errorOf("uvs:\n  cont: 3\n");
  EXPECT_NE(e.find("s.yaml: uvs.cont: unknown key"), std::string::npos) << e;
  EXPECT_NE(errorOf("colour: red\n").find("colour: unknown key"), std::string::npos);
}

TEST(ScenarioIo, WrongTypeNamesTheField) {
  EXPECT_NE(errorOf("uvs:\n  count: many\n").find("uvs.count: expected an integer"), std::string::npos);
  EXPECT_NE(errorOf("uvs:\n  count: 3.5\n").find("uvs.count: expected an integer"), std::string::npos);
  EXPECT_NE(
      errorOf("network:\n  range_m: [1, 2]\n").find("network.range_m: expected a number in (0, 1e+06], got [1, 2]"),
      std::string::npos);
  EXPECT_NE(errorOf("world:\n  size_m: [1, 2]\n").find("world.size_m: expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(errorOf("uvs: 5\n").find("uvs: expected a mapping"), std::string::npos);
  EXPECT_NE(errorOf("vmcs:\n  return_when_idle: maybe\n").find("vmcs.return_when_idle: expected true or false"),
            std::string::npos);
  EXPECT_NE(errorOf("mission:\n  completion: soon\n").find("mission.completion: expected one of"), std::string::npos);
}

TEST(ScenarioIo, NanAndInfinityAreRejected) {
  EXPECT_NE(errorOf("network:\n  range_m: .nan\n").find("network.range_m: expected a number in (0, 1e+06], got '.nan'"),
            std::string::npos);
  EXPECT_NE(errorOf("time:\n  step_s: .inf\n").find("time.step_s: expected a number in (0, 1]"), std::string::npos);
}

TEST(ScenarioIo, OutOfRangeValuesNameTheField) {
  EXPECT_NE(errorOf("uvs:\n  count: 0\n").find("uvs.count"), std::string::npos);
  EXPECT_NE(errorOf("uvs:\n  count: -4\n").find("uvs.count"), std::string::npos);
  EXPECT_NE(errorOf("mission:\n  targets: 0\n").find("mission.targets"), std::string::npos);
  EXPECT_NE(errorOf("network:\n  range_m: -1\n").find("network.range_m: expected a number in (0, 1e+06]"),
            std::string::npos);
  EXPECT_NE(errorOf("vmcs:\n  load_threshold_fraction: 1.5\n")
                .find("vmcs.load_threshold_fraction: expected a number in [0, 1]"),
            std::string::npos);
  EXPECT_NE(errorOf("mission:\n  load_min: 500\n  load_max: 100\n").find("mission.load_max"), std::string::npos);
  EXPECT_NE(errorOf("mission:\n  gateway_m: [500, 1, 1]\n").find("mission.gateway_m: expected a point inside"),
            std::string::npos);
  EXPECT_NE(errorOf("vmcs:\n  collision_range_m: 40\n").find("vmcs.collision_range_m"), std::string::npos);
  EXPECT_NE(errorOf("time:\n  step_s: 0.01\n  sample_interval_s: 0.001\n").find("time.sample_interval_s"),
            std::string::npos);
}

TEST(ScenarioIo, SyntaxErrorNamesTheFileAndLine) {
  const auto e = errorOf("uvs:\n  count: [1,\n");
  EXPECT_NE(e.find("s.yaml: not valid YAML"), std::string::npos) << e;
}

TEST(ScenarioIo, MissingFileNamesTheFile) {
  try {
    (void)loadScenario("/nonexistent/x.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml"), std::string::npos);
  }
}

TEST(ScenarioIo, CollisionRangeCanFollowTheCommRange) {
  // vmcs.collision_range_per_comm_range > 0 ties D_c to W_max (Fig. 10a's explanation).
  const Scenario s = parseScenario("network: {range_m: 40}\nvmcs: {collision_range_per_comm_range: 0.5}\n", "s.yaml");
  EXPECT_DOUBLE_EQ(vmcsOptionsFor(s).potentials.collisionRange, 20.0);
  const Scenario r = parseScenario(dumpScenario(s), "dump");  // the dump round-trips
  EXPECT_DOUBLE_EQ(vmcsOptionsFor(r).potentials.collisionRange, 20.0);
  EXPECT_EQ(dumpScenario(r), dumpScenario(s));
  // Off (0): D_c is collision_range_m whatever the range.
  const Scenario off = parseScenario("network: {range_m: 40}\nvmcs: {collision_range_m: 7}\n", "s.yaml");
  EXPECT_DOUBLE_EQ(vmcsOptionsFor(off).potentials.collisionRange, 7.0);
  EXPECT_NE(errorOf("vmcs: {collision_range_per_comm_range: 1.5}\n")
                .find("vmcs.collision_range_per_comm_range: expected a number in [0, 1], got 1.5"),
            std::string::npos)
      << errorOf("vmcs: {collision_range_per_comm_range: 1.5}\n");
}

// vmcs.escape is a list of methods; one name, or the word none (files written when it was a
// single choice), still reads; the empty list is written as none.
TEST(ScenarioIo, EscapeMethodsAreAListAndOneNameOrNoneStillReads) {
  EXPECT_TRUE(parseScenario("", "s.yaml").options<VmcsOptions>().escape.empty());
  EXPECT_TRUE(parseScenario("vmcs: {escape: none}\n", "s.yaml").options<VmcsOptions>().escape.empty());
  EXPECT_EQ(parseScenario("vmcs: {escape: yield}\n", "s.yaml").options<VmcsOptions>().escape,
            std::vector<std::string>{"yield"});
  const Scenario both = parseScenario("vmcs: {escape: [yield, geodesic]}\n", "s.yaml");
  const VmcsOptions o = vmcsOptionsFor(both);
  EXPECT_TRUE(o.escapes("geodesic") && o.escapes("yield") && !o.escapes("commit"));
  EXPECT_EQ(o.escapeName(), "geodesic-yield");  // canonical order, whatever the file's
  EXPECT_EQ(dumpScenario(parseScenario(dumpScenario(both), "dump")), dumpScenario(both));
  EXPECT_NE(dumpScenario(Scenario{}).find("  escape: none"), std::string::npos);
  EXPECT_NE(errorOf("vmcs: {escape: [yield, yield]}\n")
                .find("vmcs.escape[1]: expected each method at most once, got yield twice"),
            std::string::npos)
      << errorOf("vmcs: {escape: [yield, yield]}\n");
  EXPECT_NE(errorOf("vmcs: {escape: wander}\n")
                .find("vmcs.escape: expected a list of names from [commit, geodesic, yield] or 'none', got"),
            std::string::npos)
      << errorOf("vmcs: {escape: wander}\n");
  // The geodesic cell follows the body radius unless given in metres.
  EXPECT_DOUBLE_EQ(vmcsOptionsFor(parseScenario("uvs: {body_radius_m: 0.2}\n", "s.yaml")).geodesicCell, 0.6);
  EXPECT_DOUBLE_EQ(
      vmcsOptionsFor(parseScenario("uvs: {body_radius_m: 0.2}\nvmcs: {geodesic_cell_m: 1.5}\n", "s.yaml")).geodesicCell,
      1.5);
}

// Issue 17, strict YAML: each of these was accepted silently (or failed without a field) before.
TEST(ScenarioIo, DuplicateKeysAreRefusedWithTheLine) {
  const auto e = errorOf("uvs:\n  count: 5\n  count: 7\n");
  EXPECT_NE(e.find("s.yaml: uvs.count: given twice (again at line 3)"), std::string::npos) << e;
  EXPECT_NE(errorOf("uvs: {count: 5}\nuvs: {count: 7}\n").find("uvs: given twice"), std::string::npos);
}

TEST(ScenarioIo, ASecondDocumentIsRefused) {
  const auto e = errorOf("uvs: {count: 5}\n---\nuvs: {count: 7}\n");
  EXPECT_NE(e.find("s.yaml: expected one YAML document, got more (a second one starts at line"), std::string::npos)
      << e;
}

TEST(ScenarioIo, InputTheParserCannotAdvanceThroughIsRefusedNotLoopedOn) {
  // Found by fuzz_scenario: yaml-cpp 0.7's LoadAll repeats an empty document for ever on
  // ",/" (and ","), allocating until memory runs out; the CLI hung on a 2-byte file.
  for (const char* text : {",/", ",", "a: 1\n,\n"}) {
    const std::string e = errorOf(text);
    EXPECT_NE(e.find("s.yaml: not valid YAML"), std::string::npos) << text << ": " << e;
  }
}

TEST(ScenarioIo, NonScalarKeysNameTheSection) {
  const auto e = errorOf("[a, b]: 1\n");
  EXPECT_NE(e.find("s.yaml: (top level): expected key names, got [a, b] as a key (line 1)"), std::string::npos) << e;
  EXPECT_NE(errorOf("uvs:\n  {a: 1}: 2\n").find("uvs: expected key names"), std::string::npos);
}

TEST(ScenarioIo, IntegersAreDecimal) {
  EXPECT_EQ(parseScenario("uvs: {count: 010}\n", "s.yaml").uvs.count, 10);  // not octal 8
  EXPECT_NE(errorOf("uvs: {count: 0x10}\n").find("uvs.count: expected an integer"), std::string::npos);
  EXPECT_NE(errorOf("uvs: {count: 5.0}\n").find("uvs.count: expected an integer"), std::string::npos);
  EXPECT_NE(errorOf("seed: 9223372036854775808\n").find("seed: expected an integer"), std::string::npos);
  EXPECT_EQ(parseScenario("seed: 9223372036854775807\n", "s.yaml").seed, 9223372036854775807ULL);
}

TEST(ScenarioIo, AWrittenScenarioAlwaysReadsBack) {
  Scenario s;
  s.seed = 9223372036854775807ULL;  // the largest seed flags and files accept
  EXPECT_EQ(parseScenario(dumpScenario(s), "dump").seed, s.seed);
  s.seed = 9223372036854775808ULL;  // one more cannot be written: refused as a value
  EXPECT_THROW(s.validate(), std::invalid_argument);
}

// limits.hpp: every count and product that could exhaust memory, run for ever or overflow is
// refused at validation with the bound in the message (each of these ran or crashed before).
TEST(ScenarioLimits, CountsAndProductsAreRefusedWithTheBound) {
  EXPECT_NE(
      errorOf("sensor:\n  horizontal_rays: 100000\n").find("sensor.horizontal_rays: expected an integer in [1, 4096]"),
      std::string::npos);
  EXPECT_NE(errorOf("sensor:\n  horizontal_rays: 1000\n  vertical_rays: 1000\n")
                .find("at most 65536 rays per scan, got 1000000"),
            std::string::npos);
  EXPECT_NE(errorOf("uvs:\n  count: 20000\nsensor:\n  horizontal_rays: 100\n  vertical_rays: 10\n")
                .find("uvs.count x rays per scan at most 10000000, got 20000 x 1000"),
            std::string::npos);
  const std::string spawn = errorOf("mission:\n  schedule: continuous\n  interval_s: 1e-6\n");
  EXPECT_NE(spawn.find("mission.interval_s: expected at most 100000 targets in a run"), std::string::npos) << spawn;
  EXPECT_NE(spawn.find("raise mission.interval_s to at least"), std::string::npos) << spawn;
  EXPECT_NE(errorOf("mission:\n  schedule: continuous\n  interval_s: 1e-300\n").find("got more than 2^63"),
            std::string::npos);
  EXPECT_NE(errorOf("uvs:\n  count: 1000\nmission:\n  targets: 100000\n")
                .find("uvs.count: expected uvs.count x targets in a run at most 10000000, got 1000 x 100000"),
            std::string::npos);
  EXPECT_NE(errorOf("time:\n  step_s: 1e-9\n").find("time.timeout_s: expected at most 1e+09 steps"), std::string::npos);
  // At the bounds, still accepted.
  EXPECT_EQ(errorOf("uvs:\n  count: 100\nmission:\n  targets: 100000\n"), "");
  EXPECT_EQ(errorOf("sensor:\n  pattern: grid\n  horizontal_rays: 4096\n  vertical_rays: 16\n"), "");
}

TEST(ScenarioLimits, MagnitudesThatWouldOverflowAreInputErrors) {
  EXPECT_NE(errorOf("vmcs:\n  gain_collision: 1e308\n").find("vmcs.gain_collision: expected a number in [0, 1e+09]"),
            std::string::npos);
  EXPECT_NE(errorOf("mission:\n  load_min: 1e308\n  load_max: 1e308\n")
                .find("mission.load_min: expected a number in (0, 1e+12]"),
            std::string::npos);
  EXPECT_NE(errorOf("uvs:\n  max_speed_mps: 1e300\n").find("uvs.max_speed_mps"), std::string::npos);
  EXPECT_NE(errorOf("world:\n  size_m: [1e300, 2, 3]\n")
                .find("world.size_m: expected components a number in (0, 1e+06], got [1e300, 2, 3]"),
            std::string::npos);
  // Eq. 8's exp(700) cap times G_n: a bound past 1e308 would turn |A| infinite.
  const std::string gn = errorOf("vmcs:\n  gain_network: 5000\n");
  EXPECT_NE(gn.find("vmcs.gain_network: expected gains small enough that |A| (eq. 2) stays below 1e+308"),
            std::string::npos)
      << gn;
  EXPECT_EQ(errorOf("vmcs:\n  gain_network: 70\n"), "");  // the previous defaults still run
}

TEST(ScenarioLimits, LongValuesAreCutInMessages) {
  const std::string e = errorOf("uvs:\n  capacity: 1" + std::string(300, '0') + "\n");
  EXPECT_NE(e.find("uvs.capacity: expected a number in (0, 1e+12], got 1000000000"), std::string::npos) << e;
  EXPECT_NE(e.find("(301 characters)"), std::string::npos) << e;
  EXPECT_LT(e.size(), 200U) << e;
}

TEST(ScenarioLimits, TheDocumentedLimitsAreTheEnforcedOnes) {
  // docs/reliability.md lists each bound as "| `kName` | value |"; they must be these numbers.
  std::ifstream f(std::string(VMCS_SOURCE_DIR) + "/docs/reliability.md");
  ASSERT_TRUE(f) << "docs/reliability.md";
  std::map<std::string, double> documented;
  for (std::string line; std::getline(f, line);) {
    const auto a = line.find("| `k");
    if (a != 0) continue;
    const auto b = line.find('`', a + 3);
    const auto c = line.find('|', b);
    const auto d = line.find('|', c + 1);
    if (b == std::string::npos || c == std::string::npos || d == std::string::npos) continue;
    std::string value = line.substr(c + 1, d - c - 1);
    value.erase(std::remove(value.begin(), value.end(), ' '), value.end());
    documented[line.substr(a + 3, b - a - 3)] = std::stod(value);
  }
  const std::map<std::string, double> enforced{
      {"kMaxLength", limits::kMaxLength},
      {"kMaxSpeed", limits::kMaxSpeed},
      {"kMaxLoad", limits::kMaxLoad},
      {"kMaxGain", limits::kMaxGain},
      {"kMaxSteps", limits::kMaxSteps},
      {"kMaxUvs", static_cast<double>(limits::kMaxUvs)},
      {"kMaxTargets", static_cast<double>(limits::kMaxTargets)},
      {"kMaxUvTargetPairs", static_cast<double>(limits::kMaxUvTargetPairs)},
      {"kMaxRaysPerAxis", static_cast<double>(limits::kMaxRaysPerAxis)},
      {"kMaxRaysPerScan", static_cast<double>(limits::kMaxRaysPerScan)},
      {"kMaxUvRays", static_cast<double>(limits::kMaxUvRays)},
      {"kMaxRunsPerExperiment", static_cast<double>(limits::kMaxRunsPerExperiment)},
      {"kMaxUvSteps", limits::kMaxUvSteps},
      {"kMaxSeriesBytes", static_cast<double>(limits::kMaxSeriesBytes)},
      {"kMaxPotential", limits::kMaxPotential},
      {"kMaxMapFileBytes", static_cast<double>(vmcs::mapping::kMaxMapFileBytes)},
      {"kMaxTextInputBytes", static_cast<double>(vmcs::mapping::kMaxTextInputBytes)},
      {"kMaxResultsFileBytes", static_cast<double>(vmcs::mapping::kMaxResultsFileBytes)},
      {"kMaxRecordingFileBytes", static_cast<double>(vmcs::mapping::kMaxRecordingFileBytes)},
      {"kMaxGridBytes", static_cast<double>(vmcs::mapping::kMaxGridBytes)},
  };
  EXPECT_EQ(documented, enforced);
}
