// Scenario YAML: round trip and every kind of bad input naming its field.
#include "vmcs/swarm/scenario_io.hpp"
#include "vmcs/swarm/vmcs_controller.hpp"

#include <gtest/gtest.h>

using namespace vmcs::swarm;

namespace {
std::string errorOf(const std::string& yaml) {
  try {
    (void)parseScenario(yaml, "s.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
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
  EXPECT_NE(errorOf("network:\n  range_m: [1, 2]\n").find("network.range_m: expected a finite number > 0, got a list"),
            std::string::npos);
  EXPECT_NE(errorOf("world:\n  size_m: [1, 2]\n").find("world.size_m: expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(errorOf("uvs: 5\n").find("uvs: expected a mapping"), std::string::npos);
  EXPECT_NE(errorOf("vmcs:\n  return_when_idle: maybe\n").find("vmcs.return_when_idle: expected true or false"),
            std::string::npos);
  EXPECT_NE(errorOf("mission:\n  completion: soon\n").find("mission.completion: expected one of"), std::string::npos);
}

TEST(ScenarioIo, NanAndInfinityAreRejected) {
  EXPECT_NE(errorOf("network:\n  range_m: .nan\n").find("network.range_m: expected a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf("time:\n  step_s: .inf\n").find("time.step_s: expected a number in (0, 1]"), std::string::npos);
}

TEST(ScenarioIo, OutOfRangeValuesNameTheField) {
  EXPECT_NE(errorOf("uvs:\n  count: 0\n").find("uvs.count"), std::string::npos);
  EXPECT_NE(errorOf("uvs:\n  count: -4\n").find("uvs.count"), std::string::npos);
  EXPECT_NE(errorOf("mission:\n  targets: 0\n").find("mission.targets"), std::string::npos);
  EXPECT_NE(errorOf("network:\n  range_m: -1\n").find("network.range_m: expected a finite number > 0"),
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

// Issue 17, strict YAML: each of these was accepted silently (or failed without a field) before.
TEST(ScenarioIo, DuplicateKeysAreRefusedWithTheLine) {
  const auto e = errorOf("uvs:\n  count: 5\n  count: 7\n");
  EXPECT_NE(e.find("s.yaml: uvs.count: given twice (again at line 3)"), std::string::npos) << e;
  EXPECT_NE(errorOf("uvs: {count: 5}\nuvs: {count: 7}\n").find("uvs: given twice"), std::string::npos);
}

TEST(ScenarioIo, ASecondDocumentIsRefused) {
  const auto e = errorOf("uvs: {count: 5}\n---\nuvs: {count: 7}\n");
  EXPECT_NE(e.find("s.yaml: expected one YAML document, got 2"), std::string::npos) << e;
}

TEST(ScenarioIo, NonScalarKeysNameTheSection) {
  const auto e = errorOf("[a, b]: 1\n");
  EXPECT_NE(e.find("s.yaml: (top level): expected key names, got a list as a key (line 1)"), std::string::npos) << e;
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
