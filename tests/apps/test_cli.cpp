// The vmcs command line as a user runs it: exit codes, messages, outputs.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
struct Result {
  int status = -1;
  std::string out;  // stdout + stderr
};

/// Runs vmcs with @p args (in folder @p cwd when given); stdout and stderr together.
Result run(const std::string& args, const fs::path& cwd = {}) {
  const std::string cmd =
      (cwd.empty() ? std::string() : "cd '" + cwd.string() + "' && ") + std::string(VMCS_EXE) + " " + args + " 2>&1";
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) r.out += buf.data();
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vmcs_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// The folder holds nothing but @p allowed (no output, no staging leftovers).
bool onlyHolds(const fs::path& dir, std::initializer_list<std::string> allowed) {
  for (const auto& e : fs::directory_iterator(dir)) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || e.path().filename() == a;
    if (!ok) return false;
  }
  return true;
}
}  // namespace

TEST(Cli, HelpListsSubcommands) {
  const Result r = run("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* s : {"run", "bench", "scenario"}) EXPECT_NE(r.out.find(s), std::string::npos) << s;
  const Result rr = run("run --help");
  EXPECT_EQ(rr.status, 0);
  EXPECT_NE(rr.out.find("--comm-range"), std::string::npos);
  EXPECT_NE(rr.out.find("W_max"), std::string::npos);
}

TEST(Cli, DefaultRunWritesOutputsAndPrintsASummary) {
  const fs::path d = scratch("default");
  const Result r = run("run -o " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("completed in"), std::string::npos) << r.out;
  std::ifstream f(d / "out" / "summary.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["scheme"], "vmcs");
  EXPECT_EQ(j["num_uvs"], 10);
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_NEAR(j["delivered_load"].get<double>(), j["total_load"].get<double>(), 1e-6);
  for (const char* file : {"timeseries.csv", "uvs.csv", "targets.csv", "scenario.yaml"}) {
    EXPECT_TRUE(fs::exists(d / "out" / file)) << file;
  }
  // The scenario written beside the run reproduces it exactly.
  const Result again = run("run " + (d / "out" / "scenario.yaml").string() + " -o " + (d / "again").string() + " -q");
  ASSERT_EQ(again.status, 0) << again.out;
  std::ifstream g(d / "again" / "summary.json");
  const auto k = nlohmann::json::parse(g);
  EXPECT_EQ(j["completion_time_s"], k["completion_time_s"]);
  EXPECT_EQ(j["per_uv_collected_load"], k["per_uv_collected_load"]);
  fs::remove_all(d);
}

TEST(Cli, OverridesApply) {
  const fs::path d = scratch("overrides");
  const Result r = run("run -n 7 -m 3 -w 35 --seed 4 -d 5 --mapping tx_power -q -o " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream f(d / "o" / "summary.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["num_uvs"], 7);
  EXPECT_EQ(j["num_targets"], 3);
  EXPECT_EQ(j["seed"], 4);
  EXPECT_LE(j["sim_time_s"].get<double>(), 5.0 + 1e-9);
  EXPECT_TRUE(j["mean_levels"].contains("tx_power_dBm"));
  std::ifstream u(d / "o" / "uvs.csv");
  std::string header;
  std::getline(u, header);
  EXPECT_NE(header.find("tx_power_dBm"), std::string::npos);
  fs::remove_all(d);
}

TEST(Cli, BadInputExitsTwoNamingTheFieldAndWritesNothing) {
  const fs::path d = scratch("bad");
  struct Case {
    std::string yaml, expect;
  };
  const Case cases[] = {
      {"uvs:\n  count: 0\n", "uvs.count"},
      {"uvs:\n  colour: red\n", "uvs.colour: unknown key"},
      {"network:\n  range_m: .nan\n", "network.range_m: expected a number in (0, 1e+06], got '.nan'"},
      {"network:\n  range_m: thirty\n", "network.range_m: expected a number in (0, 1e+06], got 'thirty'"},
      {"mission:\n  targets: -3\n", "mission.targets"},
      {"vmcs:\n  gateway_reconnect_probability: 2\n", "vmcs.gateway_reconnect_probability"},
      {"scheme: telepathy\n", "scheme: expected one of"},
      {"uvs: [\n", "not valid YAML"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const fs::path file = d / ("s" + std::to_string(k++) + ".yaml");
    write(file, c.yaml);
    const Result r = run("run " + file.string() + " -o " + (d / "out").string());
    EXPECT_EQ(r.status, 2) << c.yaml << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << r.out;
    EXPECT_NE(r.out.find(file.string()), std::string::npos) << r.out;  // names the file
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line: " << r.out;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
  EXPECT_TRUE(onlyHolds(d, {"s0.yaml", "s1.yaml", "s2.yaml", "s3.yaml", "s4.yaml", "s5.yaml", "s6.yaml", "s7.yaml"}));
  fs::remove_all(d);
}

TEST(Cli, BadFlagsExitTwo) {
  const fs::path d = scratch("flags");
  EXPECT_EQ(run("run -n 0 -o " + (d / "o").string()).status, 2);
  EXPECT_EQ(run("run -n abc -o " + (d / "o").string()).status, 2);
  EXPECT_EQ(run("run --comm-range nan -o " + (d / "o").string()).status, 2);
  EXPECT_EQ(run("run --comm-range -5 -o " + (d / "o").string()).status, 2);
  EXPECT_EQ(run("run --no-such-flag").status, 2);
  EXPECT_EQ(run("run /no/such/scenario.yaml").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_FALSE(fs::exists(d / "o"));
  fs::remove_all(d);
}

TEST(Cli, ShippedMapsScenariosAndExperimentsAreFoundByNameFromAnyFolder) {
  const fs::path d = scratch("shipped");  // no maps/ here: only the data dir has them
  const Result runForest = run("run forest -d 3 -o out", d);
  EXPECT_EQ(runForest.status, 0) << runForest.out;
  ASSERT_TRUE(fs::exists(d / "out" / "scenario.yaml"));
  std::ifstream used(d / "out" / "scenario.yaml");
  const std::string text((std::istreambuf_iterator<char>(used)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("share/vmcs/maps/forest.bt"), std::string::npos) << text.substr(0, 400);

  const Result info = run("map info urban --json", d);
  EXPECT_EQ(info.status, 0) << info.out;
  EXPECT_EQ(nlohmann::json::parse(info.out)["name"], "urban");
  EXPECT_EQ(run("plan --map boxes --from 2,2,2 --to 3,3,2", d).status, 0);
  const Result list = run("sweep fig8 --list", d);
  EXPECT_EQ(list.status, 0) << list.out;
  EXPECT_NE(list.out.find("\"seed\""), std::string::npos);

  // An unknown name lists what would work; a name with a folder or an extension is a path.
  const Result bad = run("run nosuch -o out2", d);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("nosuch: no such file, and no shipped scenario of that name (shipped: boxes, default, forest"),
            std::string::npos)
      << bad.out;
  const Result badMap = run("plan --map forst --from 1,1,1 --to 2,2,2", d);
  EXPECT_EQ(badMap.status, 2);
  EXPECT_NE(badMap.out.find("shipped: boxes, forest, urban"), std::string::npos) << badMap.out;
  EXPECT_NE(run("run ./forest -o out3", d).out.find("./forest: no such file"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "out2"));
  EXPECT_FALSE(fs::exists(d / "out3"));
  fs::remove_all(d);
}

TEST(Cli, AWrittenScenarioRerunsFromAnyFolderWhenTheMapWasGivenRelative) {
  // A relative --map was written as given, but a scenario file's paths are read relative to
  // the file's folder: the run's own scenario.yaml, and `vmcs scenario --map` saved elsewhere,
  // could not be run ("cannot open").
  const fs::path d = scratch("relmap");
  fs::create_directories(d / "maps");
  fs::create_directories(d / "elsewhere" / "deeper");
  fs::copy_file(fs::path(VMCS_SOURCE_DIR) / "maps" / "boxes.bt", d / "maps" / "room.bt");
  const Result first = run("run --map maps/room.bt -d 3 -o out -q", d);
  ASSERT_EQ(first.status, 0) << first.out;
  const Result again = run("run ../out/scenario.yaml -o ../again -q", d / "elsewhere");
  EXPECT_EQ(again.status, 0) << again.out;
  std::ifstream a(d / "out" / "summary.json");
  std::ifstream b(d / "again" / "summary.json");
  auto strip = [](nlohmann::json j) {
    for (const char* k : {"wall_time_s", "cpu_time_s", "real_time_factor"}) j.erase(k);
    return j;
  };
  ASSERT_TRUE(a && b);
  EXPECT_EQ(strip(nlohmann::json::parse(a)), strip(nlohmann::json::parse(b)));

  const Result printed = run("scenario --map maps/room.bt -d 3", d);
  ASSERT_EQ(printed.status, 0) << printed.out;
  write(d / "elsewhere" / "deeper" / "fitted.yaml", printed.out);
  const Result fromFile = run("run elsewhere/deeper/fitted.yaml -o fitted-out -q", d);
  EXPECT_EQ(fromFile.status, 0) << fromFile.out;
  fs::remove_all(d);
}

TEST(Cli, PlanningBenchmarkRunsFromAnyFolderAndWritesOmplsLogAndDatabase) {
  const fs::path d = scratch("bench_planning");
  fs::create_directories(d / "logs");
  write(d / "q.txt", "# from x y z, to x y z (m)\n2 2 2  3 3 2\n2,2,2,2,3,2\n");
  const Result r = run(
      "bench --planning --maps boxes --query-file q.txt --planners RRTConnect,PRM --param PRM:max_nearest_neighbors=6 "
      "--runs 2 --budget 0.05 --log-dir logs --db b.db --json b.json",
      d);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("2 queries from q.txt x 2 run(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("boxes             RRTConnect            4/  4"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d / "logs" / "boxes.log"));
  EXPECT_TRUE(fs::exists(d / "b.db"));
  std::ifstream jf(d / "b.json");
  const auto j = nlohmann::json::parse(jf);
  ASSERT_EQ(j.size(), 1U);
  ASSERT_EQ(j[0]["planners"].size(), 2U);
  EXPECT_EQ(j[0]["planners"][1]["settings"]["max_nearest_neighbors"], "6");
  EXPECT_EQ(j[0]["planners"][0]["runs"].size(), 4U);

  // Bad input: one line naming what is wrong, exit 2, no database.
  write(d / "bad.txt", "2 2 2 3 3\n");
  Result bad = run("bench --planning --maps boxes --query-file bad.txt --db c.db", d);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("bad.txt:1: expected 6 numbers (from x y z, to x y z), got 5"), std::string::npos) << bad.out;
  write(d / "outside.txt", "-5 2 2 3 3 2\n");
  bad = run("bench --planning --maps boxes --query-file outside.txt --db c.db", d);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("queries[0].from: expected a point inside the map"), std::string::npos) << bad.out;
  bad = run("bench --planning --maps boxes --queries 1 --planners RRTConnect,Dijkstra --db c.db", d);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("planner: expected one of RRTConnect"), std::string::npos) << bad.out;
  bad = run("bench --planning --maps boxes --queries 1 --param range=3 --db c.db", d);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--param: expected PLANNER:NAME=VALUE, got 'range=3'"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(d / "c.db"));
  fs::remove_all(d);
}

TEST(Cli, UnwritableOrForeignOutputFolderExitsTwo) {
  const fs::path d = scratch("unwritable");
  const fs::path file = d / "not-a-folder";
  write(file, "x");
  const Result r = run("run -o " + (file / "out").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("not-a-folder"), std::string::npos) << r.out;

  fs::create_directories(d / "mine");
  write(d / "mine" / "notes.txt", "keep");
  const Result f = run("run -o " + (d / "mine").string());
  EXPECT_EQ(f.status, 2) << f.out;
  EXPECT_TRUE(fs::exists(d / "mine" / "notes.txt"));
  EXPECT_TRUE(onlyHolds(d, {"not-a-folder", "mine"}));
  fs::remove_all(d);
}

// Issue 17: a folder is replaced only if vmcs run wrote it (marker, and nothing else in
// it); a summary.json alone no longer makes a folder replaceable. Each case failed before.
TEST(Cli, OutputFolderIsReplacedOnlyIfThisToolWroteIt) {
  const fs::path d = scratch("never_destroy");
  // A folder that merely holds a summary.json (and the user's files): refused, untouched.
  fs::create_directories(d / "theirs");
  write(d / "theirs" / "summary.json", "{}");
  write(d / "theirs" / "thesis.tex", "keep");
  const Result a = run("run -q -d 3 -o " + (d / "theirs").string());
  EXPECT_EQ(a.status, 2) << a.out;
  EXPECT_NE(a.out.find("not a vmcs run folder"), std::string::npos) << a.out;
  EXPECT_TRUE(fs::exists(d / "theirs" / "thesis.tex"));
  // A real run folder is replaced...
  ASSERT_EQ(run("run -q -d 3 -o " + (d / "run").string()).status, 0);
  EXPECT_TRUE(fs::exists(d / "run" / ".vmcs-run"));
  EXPECT_EQ(run("run -q -d 3 --seed 2 -o " + (d / "run").string()).status, 0);
  // ...but not once the user put something of theirs in it.
  write(d / "run" / "notes.txt", "keep");
  const Result b = run("run -q -d 3 -o " + (d / "run").string());
  EXPECT_EQ(b.status, 2) << b.out;
  EXPECT_NE(b.out.find("'notes.txt'"), std::string::npos) << b.out;
  EXPECT_TRUE(fs::exists(d / "run" / "notes.txt"));
  EXPECT_TRUE(fs::exists(d / "run" / "summary.json"));
  EXPECT_TRUE(onlyHolds(d, {"theirs", "run"}));  // no staging folder left behind
  fs::remove_all(d);
}

TEST(Cli, OutputPathSpellingsNameOneFolder) {
  const fs::path d = scratch("spellings");
  // Trailing slash: a new folder, then a previous run, both work (both failed after the run before).
  ASSERT_EQ(run("run -q -d 3 -o " + (d / "new").string() + "/").status, 0);
  EXPECT_TRUE(fs::exists(d / "new" / "summary.json"));
  EXPECT_EQ(run("run -q -d 3 -o " + (d / "new").string() + "/.").status, 0);
  EXPECT_EQ(run("run -q -d 3 -o " + (d / "new").string() + "/../new/").status, 0);
  // "." is the working folder: it holds other things, so it is refused before simulating.
  write(d / "keep.txt", "x");
  const Result r = run("run -q -o .", d);  // refused at once (before the run), nothing moved or made
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_TRUE(onlyHolds(d, {"new", "keep.txt"}));
  fs::remove_all(d);
}

TEST(Cli, SignalsEndARunCleanly) {
  const fs::path d = scratch("signals");
  for (const auto& [sig, status] : {std::pair{SIGINT, 130}, std::pair{SIGTERM, 143}}) {
    // A long continuous run in the background, stopped by the signal after it started.
    const std::string cmd = "(" + std::string(VMCS_EXE) + " run -q docs/scenarios/robustness-1h.yaml -n 40 -o " +
                            (d / "o").string() + " & pid=$!; sleep 1; kill -" + std::to_string(sig) +
                            " $pid; wait $pid; echo status=$?) 2>&1";
    FILE* p = ::popen(("cd " + std::string(VMCS_SOURCE_DIR) + " && " + cmd).c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    std::array<char, 512> buf{};
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
    ::pclose(p);
    EXPECT_NE(out.find("status=" + std::to_string(status)), std::string::npos) << out;
    EXPECT_NE(out.find("interrupted"), std::string::npos) << out;
    EXPECT_TRUE(onlyHolds(d, {})) << "staging folder left behind";
  }
  fs::remove_all(d);
}

TEST(Cli, SeedsOutOfRangeAreRefusedNotWrapped) {
  // Both became 2^64 - 1 before, and that run's own scenario.yaml was then rejected.
  for (const char* seed : {"-1", "18446744073709551616", "9223372036854775808"}) {
    const Result r = run(std::string("scenario --seed ") + seed);
    EXPECT_EQ(r.status, 2) << seed << ": " << r.out;
    EXPECT_NE(r.out.find("--seed"), std::string::npos) << r.out;
  }
  const fs::path d = scratch("seed_rerun");
  ASSERT_EQ(run("run -q -d 3 --seed 9223372036854775807 -o " + (d / "a").string()).status, 0);
  EXPECT_EQ(run("run -q " + (d / "a" / "scenario.yaml").string() + " -o " + (d / "b").string()).status, 0);
  fs::remove_all(d);
}

TEST(Cli, SpecialFilesAreRefusedNotRead) {
  // Before: /dev/zero as a map read until memory ran out, and a FIFO hung every reader.
  const fs::path d = scratch("special");
  const fs::path fifo = d / "in.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::vector<std::string> cmds{"map info /dev/zero",     "map info " + fifo.string(), "run -q " + fifo.string(),
                                      "run -q --map /dev/zero", "sweep " + fifo.string(),    "map info " + d.string()};
  for (const std::string& cmd : cmds) {
    const Result r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("not a regular file"), std::string::npos) << cmd << ": " << r.out;
  }
  fs::remove_all(d);
}

TEST(Cli, ScenarioPrintsAParseableDefault) {
  const fs::path d = scratch("scenario");
  const Result r = run("scenario -n 12");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("count: 12"), std::string::npos);
  write(d / "s.yaml", r.out);
  EXPECT_EQ(run("scenario " + (d / "s.yaml").string()).out, r.out);
  fs::remove_all(d);
}

TEST(Cli, BenchRejectsAZeroRepeat) {
  const Result r = run("bench --uvs 5 --sim-time 0.2 --repeat 0");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--repeat"), std::string::npos) << r.out;
}

// bench --planning names planners as --planners takes them (OMPL calls BITstar kBITstar) and says
// before it starts how many runs there are and how long they may take.
TEST(Cli, BenchPlanningNamesPlannersAsItsFlagAndEstimatesTheWork) {
  const Result r = run("bench --planning --maps boxes --queries 1 --planners BITstar --budget 0.05");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("kBITstar"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("boxes: BITstar (1 runs, planner 1 of 1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 runs (1 map(s) x 1 planner(s) x 1 queries x 1), at most about 1 s"), std::string::npos)
      << r.out;
}

// bench --service prints a table, one row per phase (as the other benches), and --json the whole
// report, every time in it in ms (first_planning_ms was in seconds beside its median in ms).
TEST(Cli, BenchServicePrintsATableAndItsJsonIsInMilliseconds) {
  const fs::path d = scratch("bench_service");
  const Result r = run("bench --service --map boxes --clients 1 --requests 3 --batch 2 --batch-roadmaps 1 --json " +
                       (d / "s.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("plan   1 clients x RRTConnect: 3 requests"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("batch  1 PRM roadmaps x 2 queries"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("soak"), std::string::npos) << r.out;  // no --soak, no soak row
  std::ifstream f(d / "s.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["batch"]["first_planning_ms"].size(), 1u);
  EXPECT_DOUBLE_EQ(j["batch"]["first_planning_ms"][0].get<double>(),
                   j["batch"]["first_planning_median_ms"].get<double>());
}

TEST(Cli, BenchReportsRealTimeFactor) {
  const fs::path d = scratch("bench");
  const Result r = run("bench --uvs 5,10 --sim-time 0.2 --repeat 3 --json " + (d / "b.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("RTF"), std::string::npos);
  EXPECT_NE(r.out.find("median of 3 runs"), std::string::npos) << r.out;
  std::ifstream f(d / "b.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j.size(), 2u);
  for (const auto& row : j) {
    EXPECT_EQ(row["repeats"].get<int>(), 3);
    EXPECT_DOUBLE_EQ(row["sim_time_s"].get<double>(), 0.2);
    const double rtf = row["real_time_factor"].get<double>();
    EXPECT_GT(rtf, 0.0);
    // The median lies within the range of the runs, and is sim time over the median wall time.
    EXPECT_LE(row["real_time_factor_min"].get<double>(), rtf);
    EXPECT_GE(row["real_time_factor_max"].get<double>(), rtf);
    EXPECT_NEAR(rtf * row["wall_time_s"].get<double>(), 0.2, 1e-9);
  }
  EXPECT_EQ(j[0]["num_uvs"].get<int>(), 5);
  EXPECT_EQ(j[1]["num_uvs"].get<int>(), 10);
  fs::remove_all(d);
}

TEST(CliMap, InfoOnTheRealMapAndBadMapsExitTwo) {
  const std::string real = std::string(VMCS_SOURCE_DIR) + "/../shared/maps/ecmrv4_withfree.ot";
  if (fs::exists(real)) {
    const Result r = run("map info " + real);
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("resolution 0.125 m"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("Reading"), std::string::npos) << "OctoMap chatter leaked: " << r.out;
    const Result j = run("map info --json " + real);
    ASSERT_EQ(j.status, 0);
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(j.out)["resolution_m"].get<double>(), 0.125);
  }
  const fs::path d = scratch("badmap");
  write(d / "junk.bt", "not a map\n");
  const Result bad = run("map info " + (d / "junk.bt").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("junk.bt"), std::string::npos);
  EXPECT_EQ(run("map info /no/such.ot").status, 2);
  // A run on a bad map: exit 2, no output folder.
  const Result rr = run("run --map " + (d / "junk.bt").string() + " -o " + (d / "out").string());
  EXPECT_EQ(rr.status, 2) << rr.out;
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST(CliMap, QueryTellsWhetherABodyFitsAtAPointAndWhyNot) {
  // Users scanned clearances in Python to find valid plan ends: vmcs map query says it.
  const Result centre = run("map query forest 50,50,25 --json");
  ASSERT_EQ(centre.status, 0) << centre.out;
  const auto c = nlohmann::json::parse(centre.out);
  EXPECT_EQ(c["cell"], "free");
  EXPECT_TRUE(c["fits"].get<bool>()) << c.dump();
  EXPECT_GT(c["clearance_m"].get<double>(), 0.5);
  const Result outside = run("map query forest -3,50,25 --json");
  ASSERT_EQ(outside.status, 0) << outside.out;
  const auto o = nlohmann::json::parse(outside.out);
  EXPECT_EQ(o["cell"], "outside");
  EXPECT_FALSE(o["fits"].get<bool>());
  EXPECT_EQ(o["problem"], "outside_box");
  EXPECT_EQ(o["reason"], "3 m outside the map's box on x");
  const Result text = run("map query forest 50,50,49.8");
  EXPECT_EQ(text.status, 0) << text.out;
  EXPECT_NE(text.out.find("does not fit: 0.2 m from the box's wall, less than the radius 0.5 m"), std::string::npos)
      << text.out;
  const std::string real = std::string(VMCS_SOURCE_DIR) + "/../shared/maps/ecmrv4_withfree.ot";
  if (fs::exists(real)) {  // the real map: a point in its box, whatever it holds, gets an answer
    const Result r = run("map query " + real + " 0,0,0.5 --radius 0.2 --json");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["fits"].get<bool>() || j.contains("reason")) << j.dump();
  }
  EXPECT_EQ(run("map query forest 1,2").status, 2);
  EXPECT_EQ(run("map query forest 1,2,3 --radius -1").status, 2);
}

TEST(CliMap, GenerateThenRunOnIt) {
  const fs::path d = scratch("gen");
  const std::string map = (d / "f.bt").string();
  const Result g = run("map generate forest --seed 3 --density 0.02 --size 40,40,20 --clear-radius 8 -o " + map);
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_LT(fs::file_size(map), 2u * 1024u * 1024u);
  const Result again =
      run("map generate forest --seed 3 --density 0.02 --size 40,40,20 --clear-radius 8 -o " + (d / "g.bt").string());
  ASSERT_EQ(again.status, 0);
  std::ifstream a(map, std::ios::binary), b(d / "g.bt", std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), std::string(std::istreambuf_iterator<char>(b), {}));
  EXPECT_EQ(run("map generate jungle -o " + (d / "x.bt").string()).status, 2);
  EXPECT_EQ(run("map generate forest --density 2 -o " + (d / "x.bt").string()).status, 2);
  EXPECT_FALSE(fs::exists(d / "x.bt"));
  const Result r = run("run --map " + map + " -n 4 -m 2 -d 5 -w 20 -o " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("0 UV-obstacle collisions"), std::string::npos) << r.out;
  std::ifstream f(d / "out" / "summary.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["collisions"], 0);
  EXPECT_TRUE(j["min_obstacle_clearance_m"].is_number());
  EXPECT_GT(j["rays_cast"].get<long long>(), 0);
  fs::remove_all(d);
}

TEST(CliMap, AMapAloneRunsInItsOwnFrameAndTheFittedScenarioIsPrinted) {
  const fs::path d = scratch("frame");
  const std::string map = (d / "c.bt").string();
  ASSERT_EQ(run("map generate forest --centered --size 60,60,20 -o " + map).status, 0);
  const Result info = run("map info " + map);
  EXPECT_NE(info.out.find("bounds   [-30.000, -30.000, -10.000] to [30.000, 30.000, 10.000] m"), std::string::npos)
      << info.out;
  const Result r = run("run --map " + map + " -n 5 -o " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("from [-30, -30, -10]"), std::string::npos) << r.out;
  std::ifstream sc(d / "out" / "scenario.yaml");
  const std::string yaml((std::istreambuf_iterator<char>(sc)), {});
  EXPECT_NE(yaml.find("bounds_m: [[-30, -30, -10], [30, 30, 10]]"), std::string::npos) << yaml;
  // uvs.csv positions are in the map's frame: some are negative.
  std::ifstream uvs(d / "out" / "uvs.csv");
  std::string header, line;
  std::getline(uvs, header);
  bool negative = false;
  while (std::getline(uvs, line) && !negative) negative = line.find(",-") != std::string::npos;
  EXPECT_TRUE(negative);
  const std::string real = std::string(VMCS_SOURCE_DIR) + "/../shared/maps/ecmrv4_withfree.ot";
  if (fs::exists(real)) {
    const Result rr = run("run --map " + real + " -o " + (d / "real").string());
    ASSERT_EQ(rr.status, 0) << rr.out;
    EXPECT_NE(rr.out.find("vmcs run: fitted to the map: uvs.max_speed_mps"), std::string::npos) << rr.out;
    EXPECT_NE(rr.out.find(" 0 UV-obstacle collisions"), std::string::npos) << rr.out;
    const Result s = run("scenario --map " + real);
    ASSERT_EQ(s.status, 0) << s.out;
    EXPECT_NE(s.out.find("# fitted to the map"), std::string::npos) << s.out;
    write(d / "fitted.yaml", s.out);
    const Result again = run("run " + (d / "fitted.yaml").string() + " -o " + (d / "again").string());
    ASSERT_EQ(again.status, 0) << again.out;
    EXPECT_EQ(again.out.find("fitted to the map"), std::string::npos) << again.out;  // nothing left to fit
    write(d / "margin.yaml", "mission:\n  target_margin_m: 1.5\n");
    const Result bad = run("run " + (d / "margin.yaml").string() + " --map " + real + " -o " + (d / "bad").string());
    EXPECT_EQ(bad.status, 2) << bad.out;
    EXPECT_NE(bad.out.find("mission.target_margin_m: expected less than 1 m"), std::string::npos) << bad.out;
    EXPECT_FALSE(fs::exists(d / "bad"));
  }
  fs::remove_all(d);
}

TEST(CliMap, ConvertAPointCloudAndRefuseBadOnes) {
  const fs::path d = scratch("convert");
  std::ostringstream cloud;
  for (int i = -20; i <= 20; ++i)
    for (int k = 0; k <= 10; ++k) cloud << "5 " << i * 0.25 << " " << k * 0.25 << "\n";  // a wall at x = 5
  write(d / "wall.xyz", cloud.str());
  const Result r = run("map convert " + (d / "wall.xyz").string() + " -o " + (d / "wall.bt").string() +
                       " --resolution 0.25 --sensor-origin 0,0,1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("(xyz, 451 points)"), std::string::npos) << r.out;
  const Result info = run("map info --json " + (d / "wall.bt").string());
  ASSERT_EQ(info.status, 0) << info.out;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["name"], "wall");
  EXPECT_EQ(j["frame"], "map");
  EXPECT_DOUBLE_EQ(j["resolution_m"].get<double>(), 0.25);
  EXPECT_GT(j["free_volume_m3"].get<double>(), 0.0);  // the rays' cells
  // Bad clouds: one line naming the file, exit 2, no output written.
  write(d / "nan.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\nnan nan nan\n");
  write(d / "cut.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
        "property float y\nproperty float z\nend_header\nabc");
  write(d / "empty.xyz", "");
  for (const char* bad : {"nan.pcd", "cut.ply", "empty.xyz", "none.ply"}) {
    const Result b = run("map convert " + (d / bad).string() + " -o " + (d / "out.bt").string());
    EXPECT_EQ(b.status, 2) << bad << ": " << b.out;
    EXPECT_NE(b.out.find(bad), std::string::npos) << b.out;
    EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), 1) << b.out;
    EXPECT_FALSE(fs::exists(d / "out.bt")) << bad;
  }
  EXPECT_EQ(run("map convert " + (d / "wall.xyz").string() + " -o " + (d / "w.bt").string() + " --resolution 0").status,
            2);
  fs::remove_all(d);
}

TEST(CliMap, ConvertAScanListAndAGraphAndRefuseWhatCannotWork) {
  const fs::path d = scratch("scans");
  std::ostringstream wall;  // a wall 5 m ahead of each sensor, in the sensor's frame
  for (int i = -20; i <= 20; ++i)
    for (int k = -4; k <= 4; ++k) wall << "5 " << i * 0.25 << " " << k * 0.25 << "\n";
  write(d / "wall.xyz", wall.str());
  write(d / "scans.yaml",
        "scans:\n  - {cloud: wall.xyz, origin: [0, 0, 1], frame: sensor}\n"
        "  - {cloud: wall.xyz, origin: [0, 0, 1], frame: sensor, orientation: [0.7071068, 0, 0, 0.7071068]}\n");
  for (const char* out : {"scans.bt", "scans.ot"}) {
    const Result r =
        run("map convert " + (d / "scans.yaml").string() + " -o " + (d / out).string() + " --resolution 0.25");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("(scan list, 2 scans, 738 points)"), std::string::npos) << r.out;
    const Result info = run("map info --json " + (d / out).string());
    ASSERT_EQ(info.status, 0) << info.out;
    EXPECT_GT(nlohmann::json::parse(info.out)["free_volume_m3"].get<double>(), 0.0);
  }
  // Refusals: one line, exit 2, nothing written.
  write(d / "bad.graph", std::string("\x02\x00\x00\x00\x05", 5));
  for (const std::string& args :
       {std::string("map convert ") + (d / "scans.yaml").string() + " -o " + (d / "o.bt").string() +
            " --sensor-origin 0,0,0",
        std::string("map convert ") + (d / "wall.xyz").string() + " -o " + (d / "o.bt").string() + " --global",
        std::string("map convert ") + (d / "wall.xyz").string() + " -o " + (d / "o.ply").string(),
        std::string("map convert ") + (d / "bad.graph").string() + " -o " + (d / "o.bt").string()}) {
    const Result b = run(args);
    EXPECT_EQ(b.status, 2) << args << ": " << b.out;
    EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), 1) << b.out;
    EXPECT_FALSE(fs::exists(d / "o.bt"));
  }
  EXPECT_NE(run("map convert " + (d / "bad.graph").string() + " -o " + (d / "o.bt").string())
                .out.find("bad.graph: node 0's point count at byte 4"),
            std::string::npos);
  fs::remove_all(d);
}

TEST(CliMap, ASensingRunWritesItsMapsAndCanBeReplaced) {
  const fs::path d = scratch("sensing");
  write(d / "s.yaml", "world:\n  map: " + std::string(VMCS_SOURCE_DIR) +
                          "/maps/forest.bt\n  sensing_map: true\nuvs:\n  count: 3\ntime:\n  timeout_s: 3\n");
  for (int k = 0; k < 2; ++k) {  // the second run replaces the first (its sensed maps included)
    const Result r = run("run " + (d / "s.yaml").string() + (k == 0 ? " -q" : "") + " -o " + (d / "out").string());
    ASSERT_EQ(r.status, 0) << r.out;
    if (k == 1) {
      EXPECT_NE(r.out.find("  sensed map: the station knows "), std::string::npos) << r.out;
    }
  }
  EXPECT_TRUE(fs::exists(d / "out" / "sensed_station.bt"));
  EXPECT_TRUE(fs::exists(d / "out" / "sensed_uv2.bt"));
  EXPECT_EQ(run("map info " + (d / "out" / "sensed_uv0.bt").string()).status, 0);
  std::ifstream ts(d / "out" / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_NE(header.find(",mapped_volume_m3"), std::string::npos) << header;
  write(d / "out" / "sensed_uvx.bt", "not ours");
  EXPECT_EQ(run("run " + (d / "s.yaml").string() + " -q -o " + (d / "out").string()).status, 2);
  fs::remove_all(d);
}

TEST(CliPlan, SolvesReportsAndRejectsBadQueries) {
  const fs::path d = scratch("plan");
  const std::string map = std::string(VMCS_SOURCE_DIR) + "/maps/forest.bt";
  const Result r = run("plan --map " + map + " --from 50,50,25 --to 20,80,10 --planner RRTConnect --time 1 --json " +
                       (d / "p.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("solved"), std::string::npos);
  std::ifstream f(d / "p.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_TRUE(j["solved"].get<bool>());
  EXPECT_GE(j["waypoints_m"].size(), 2u);
  EXPECT_GT(j["path_length_m"].get<double>(), 0.0);
  // A goal outside the map: bad input naming --to, exit 2.
  const Result out = run("plan --map " + map + " --from 50,50,25 --to 50,50,-3");
  EXPECT_EQ(out.status, 2) << out.out;
  EXPECT_NE(out.out.find("--to: expected a point inside the map"), std::string::npos) << out.out;
  EXPECT_EQ(run("plan --map " + map + " --from 50,50,25 --to 20,80,10 --planner Dijkstra").status, 2);
  EXPECT_EQ(run("plan --map " + map + " --from 50,50 --to 20,80,10").status, 2);
  EXPECT_EQ(run("plan --map /no/map.bt --from 1,1,1 --to 2,2,2").status, 2);
  fs::remove_all(d);
}

TEST(CliDocs, ShippedDefaultScenarioMatchesTheBuiltInDefaults) {
  // docs/scenarios/default.yaml is the base of every reproduction experiment: it must not
  // drift from the defaults compiled into vmcs.
  std::ifstream f(std::string(VMCS_SOURCE_DIR) + "/docs/scenarios/default.yaml");
  const std::string shipped((std::istreambuf_iterator<char>(f)), {});
  EXPECT_EQ(run("scenario").out, shipped) << "regenerate with: vmcs scenario > docs/scenarios/default.yaml";
}

TEST(CliDocs, ScenarioReferenceMatchesTheDeclarations) {
  // docs/scenario-reference.md is generated from the settings each component declares.
  std::ifstream f(std::string(VMCS_SOURCE_DIR) + "/docs/scenario-reference.md");
  const std::string shipped((std::istreambuf_iterator<char>(f)), {});
  const Result r = run("scenario --reference");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, shipped) << "regenerate with: vmcs scenario --reference > docs/scenario-reference.md";
  // Keys of every section (core, VMCS, the centralized schemes) are in it.
  for (const char* key : {"`mission.pickup_distance_m`", "`vmcs.tx_power.saturation`", "`network.delay.cw_min`",
                          "`routes.params`", "`sensor.rate_hz`"})
    EXPECT_NE(shipped.find(key), std::string::npos) << key;
}

TEST(Cli, ContinuousScheduleBeyondTheThroughputBoundWarns) {
  // 20 UVs of capacity 100 carry about 440 load units/s; the schedule brings 600 (Fig. 11).
  const fs::path d = scratch("bound");
  const std::string base =
      "uvs: {count: 20, capacity: 100}\nmission: {schedule: continuous, interval_s: 0.5, pickup_distance_m: 2, "
      "station_distance_m: 2}\ntime: {timeout_s: 3}\n";
  write(d / "tight.yaml", base);
  const Result tight = run("run " + (d / "tight.yaml").string() + " -o " + (d / "t").string());
  ASSERT_EQ(tight.status, 0) << tight.out;
  EXPECT_NE(tight.out.find("warning: targets bring 600 load units/s but 20 UVs can deliver at most about"),
            std::string::npos)
      << tight.out;
  EXPECT_NE(tight.out.find("arrivals 600 load units/s, round-trip bound of the swarm"), std::string::npos) << tight.out;
  const Result quiet = run("run " + (d / "tight.yaml").string() + " -q -o " + (d / "q").string());
  EXPECT_EQ(quiet.out, "");  // -q: nothing but errors
  std::ifstream f(d / "t" / "summary.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["arrival_rate_ups"].get<double>(), 600.0);
  EXPECT_LT(j["throughput_bound_ups"].get<double>(), 600.0);
  write(d / "roomy.yaml",
        "uvs: {count: 20, capacity: 2000}\nmission: {schedule: continuous, interval_s: 0.5}\ntime: {timeout_s: 3}\n");
  const Result roomy = run("run " + (d / "roomy.yaml").string() + " -o " + (d / "r").string());
  ASSERT_EQ(roomy.status, 0) << roomy.out;
  EXPECT_EQ(roomy.out.find("warning"), std::string::npos) << roomy.out;
  fs::remove_all(d);
}

TEST(Cli, SummaryShowsContactsAndDiagnostics) {
  const fs::path d = scratch("diag");
  const Result r = run("run -d 10 -o " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("contacts: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" UV-UV"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("% of UV-steps, full UVs not unloading "), std::string::npos) << r.out;
  std::ifstream f(d / "o" / "summary.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* k : {"stalled_uv_steps", "full_not_unloading_uv_s", "uv_contacts", "topology_changes"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_TRUE(j["arrival_rate_ups"].is_null());  // batch mission
  fs::remove_all(d);
}

TEST(CliSweep, ProgressIsPlainLinesWhenStderrIsNotATerminal) {
  const fs::path d = scratch("progress");
  write(d / "e.yaml", "name: e\nseed: 3\nseeds: 3\nschemes: [vmcs]\nscenario: {time: {timeout_s: 3}}\n");
  const Result s = run("sweep " + (d / "e.yaml").string() + " -j 1 -o " + (d / "r.jsonl").string());
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_EQ(s.out.find('\r'), std::string::npos) << s.out;  // no bar redrawn into a log
  EXPECT_NE(s.out.find("vmcs sweep: 3/3 runs, "), std::string::npos) << s.out;
  fs::remove_all(d);
}

TEST(CliSweep, ListPrintsTheRunsAndTheirSeedsWithoutRunning) {
  const fs::path d = scratch("list");
  write(d / "e.yaml",
        "name: e\nseed: 3\nseeds: 2\nschemes: [vmcs]\nscenario: {time: {timeout_s: 3}}\nparameters:\n  uvs.count: [2, "
        "3]\n");
  const Result l = run("sweep " + (d / "e.yaml").string() + " --list");
  ASSERT_EQ(l.status, 0) << l.out;
  std::vector<nlohmann::json> listed;
  std::istringstream in(l.out);
  for (std::string line; std::getline(in, line);) listed.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(listed.size(), 4u);
  EXPECT_FALSE(fs::exists(d / "sweep.jsonl"));
  const Result s = run("sweep " + (d / "e.yaml").string() + " -q -j 1 -o " + (d / "r.jsonl").string());
  ASSERT_EQ(s.status, 0) << s.out;
  std::ifstream f(d / "r.jsonl");
  std::map<long long, std::uint64_t> ran;
  for (std::string line; std::getline(f, line);) {
    const auto j = nlohmann::json::parse(line);
    ran[j["run"].get<long long>()] = j["seed"].get<std::uint64_t>();
  }
  for (const auto& j : listed) EXPECT_EQ(ran.at(j["run"].get<long long>()), j["seed"].get<std::uint64_t>());
  EXPECT_EQ(listed[2]["params"]["uvs.count"], "3");
  fs::remove_all(d);
}

TEST(CliSweep, AFailedRunExitsOneNamingItAndTheDatabaseTakesEachRunOnce) {
  const fs::path d = scratch("failing");
  fs::copy_file(fs::path(VMCS_SOURCE_DIR) / "maps" / "boxes.bt", d / "there.bt", fs::copy_options::overwrite_existing);
  fs::copy_file(d / "there.bt", d / "gone.bt", fs::copy_options::overwrite_existing);
  write(d / "e.yaml",
        "name: e\nseed: 3\nseeds: 1\nschemes: [vmcs]\nscenario: {time: {timeout_s: 3}, uvs: {count: 3}}\n"
        "parameters:\n  world.map: [there.bt, gone.bt]\n");
  const std::string sweep = "sweep " + (d / "e.yaml").string() + " -q -j 1 -o " + (d / "r.jsonl").string();
  // The experiment loads (both maps are there); the second is gone when its run starts.
  const Result listed = run("sweep " + (d / "e.yaml").string() + " --list");
  ASSERT_EQ(listed.status, 0) << listed.out;
  fs::remove(d / "gone.bt");
  const Result s = run(sweep + " --db " + (d / "r.db").string());
  EXPECT_EQ(s.status, 1) << s.out;
  EXPECT_NE(s.out.find("vmcs sweep: 1 of 2 runs failed (run 1); first: "), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("gone.bt: cannot open"), std::string::npos) << s.out;
  EXPECT_TRUE(fs::exists(d / "r.db"));  // the database still holds both, the failed one as failed
  // An existing database is refused without --append (exit 2, unchanged), taken with it.
  const Result again = run("db " + (d / "r.jsonl").string() + " -o " + (d / "r.db").string());
  EXPECT_EQ(again.status, 2) << again.out;
  EXPECT_NE(again.out.find("r.db: exists; pass --append"), std::string::npos) << again.out;
  fs::copy_file(d / "there.bt", d / "gone.bt");
  const Result resumed = run(sweep + " --resume --db " + (d / "r.db").string() + " --db-append");
  EXPECT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("1 runs done now, results in"), std::string::npos) << resumed.out;
  const Result twice = run("db " + (d / "r.jsonl").string() + " -o " + (d / "r.db").string() + " --append");
  EXPECT_EQ(twice.status, 0) << twice.out;
  EXPECT_NE(twice.out.find("holds 2 runs"), std::string::npos) << twice.out;
  fs::remove_all(d);
}

// ---- Issue 32: the second adversarial audit, the command line's part.

namespace {
/// Runs @p shell (a command line) and returns its exit status and output.
Result shell(const std::string& cmd) {
  Result r;
  FILE* p = ::popen(("(" + cmd + ") 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) r.out += buf.data();
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
const char* kExperiment = "name: x\nseed: 1\nseeds: 2\nscenario:\n  time: {timeout_s: 3}\n  uvs: {count: 3}\n";
}  // namespace

TEST(CliAudit, AMissionWhoseTimeSeriesWouldFillMemoryIsRefused) {
  // Passed validation and grew `vmcs run` by gigabytes (sample buffers doubling).
  const fs::path d = scratch("bomb");
  write(d / "bomb.yaml",
        "mission: {schedule: continuous, interval_s: 10}\n"
        "time: {timeout_s: 1000000, sample_interval_s: 0.01, uv_sample_interval_s: 0.01}\n");
  const Result r = run("run -q " + (d / "bomb.yaml").string() + " -o " + (d / "o").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("time.uv_sample_interval_s: expected time series of at most 4096 MB"), std::string::npos)
      << r.out;
  EXPECT_TRUE(onlyHolds(d, {"bomb.yaml"}));
  // 100 000 UVs for a long time: refused by UVs x steps, not run for hours.
  const Result big = run("run -q -n 100000 -d 100000 -o " + (d / "o").string());
  EXPECT_EQ(big.status, 2) << big.out;
  EXPECT_NE(big.out.find("uvs.count x steps"), std::string::npos) << big.out;
  // A wall-clock budget ends a run there, and says so.
  write(d / "wall.yaml",
        "mission: {schedule: continuous, interval_s: 0.5}\ntime: {timeout_s: 3600, max_wall_s: 0.5, "
        "uv_sample_interval_s: 10}\nuvs: {count: 20}\n");
  const Result w = run("run -q " + (d / "wall.yaml").string() + " -o " + (d / "wo").string());
  EXPECT_EQ(w.status, 0) << w.out;
  std::ifstream f(d / "wo" / "summary.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["end_reason"], "wall_budget");
  EXPECT_FALSE(j["completed"].get<bool>());
  EXPECT_LT(j["sim_time_s"].get<double>(), 3600.0);
  fs::remove_all(d);
}

TEST(CliAudit, ASweepIntoAFolderOrADeviceIsRefusedAndLeavesNothing) {
  // A raw "filesystem error" before, and DIR.lock or /dev/null.lock left behind.
  const fs::path d = scratch("sweep_out");
  write(d / "e.yaml", kExperiment);
  fs::create_directories(d / "dir");
  const Result r = run("sweep -q " + (d / "e.yaml").string() + " -o " + (d / "dir").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("a folder; expected a results file"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(d / "dir"));
  EXPECT_TRUE(onlyHolds(d, {"e.yaml", "dir"})) << "a lock file was left beside the folder";
  const Result n = run("sweep -q " + (d / "e.yaml").string() + " -o /dev/null");
  EXPECT_EQ(n.status, 2) << n.out;
  EXPECT_NE(n.out.find("/dev/null: a character device"), std::string::npos) << n.out;
  EXPECT_FALSE(fs::exists("/dev/null.lock"));
  // A refused experiment leaves no empty results file behind either.
  write(d / "bad.yaml", std::string(kExperiment) + "parameters: {uvs.count: [0]}\n");
  EXPECT_EQ(run("sweep -q " + (d / "bad.yaml").string() + " -o " + (d / "r.jsonl").string()).status, 2);
  EXPECT_FALSE(fs::exists(d / "r.jsonl"));
  fs::remove_all(d);
}

TEST(CliAudit, TheSweepLockIsTheFileItselfWhateverItsSpelling) {
  // The lock was NAME.lock beside the path given: a --resume through a symlink or a hard link
  // to the same file ran beside the first and wrote 150-170 duplicate rows.
  const fs::path d = scratch("sweep_links");
  // Long enough that the first sweep is still running when the second starts (it is killed then).
  write(d / "e.yaml", "name: x\nseed: 1\nseeds: 500\nscenario:\n  time: {timeout_s: 60}\n  uvs: {count: 30}\n");
  fs::create_directories(d / "other");
  write(d / "r.jsonl", "");
  fs::create_symlink(d / "r.jsonl", d / "other" / "sym.jsonl");
  fs::create_hard_link(d / "r.jsonl", d / "other" / "hard.jsonl");
  const std::string vmcs = VMCS_EXE;
  for (const char* alias : {"sym.jsonl", "hard.jsonl"}) {
    const Result r =
        shell(vmcs + " sweep -q " + (d / "e.yaml").string() + " --resume --threads 1 -o " + (d / "r.jsonl").string() +
              " & first=$!; sleep 0.5; " + vmcs + " sweep -q " + (d / "e.yaml").string() + " --resume -o " +
              (d / "other" / alias).string() + "; echo second=$?; kill $first; wait $first; true");
    EXPECT_NE(r.out.find("second=2"), std::string::npos) << alias << ": " << r.out;
    EXPECT_NE(r.out.find("in use by another vmcs sweep (pid"), std::string::npos) << alias << ": " << r.out;
  }
  // Every run at most once.
  std::ifstream f(d / "r.jsonl");
  std::set<long long> runs;
  std::size_t lines = 0;
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line.back() != '}') continue;
    ++lines;
    runs.insert(nlohmann::json::parse(line)["run"].get<long long>());
  }
  EXPECT_EQ(lines, runs.size());
  EXPECT_TRUE(onlyHolds(d / "other", {"sym.jsonl", "hard.jsonl"}));
  fs::remove_all(d);
}

TEST(CliAudit, ConcurrentDatabaseAppendsKeepEveryWritersRuns) {
  // Two or three `vmcs db --append` at once lost a writer's runs in 10 of 10 trials, every
  // process exiting 0. Now the second writer waits for the first and adds to what it stored.
  const fs::path d = scratch("db_append");
  const std::string vmcs = VMCS_EXE;
  for (int part = 0; part < 3; ++part) {
    write(d / ("e" + std::to_string(part) + ".yaml"), "name: x" + std::to_string(part) +
                                                          "\nseed: 1\nseeds: 2\nscenario:\n  time: {timeout_s: 3}\n"
                                                          "  uvs: {count: 3}\n");
    ASSERT_EQ(run("sweep -q " + (d / ("e" + std::to_string(part) + ".yaml")).string() + " -o " +
                  (d / ("p" + std::to_string(part) + ".jsonl")).string())
                  .status,
              0);
  }
  for (int trial = 0; trial < 3; ++trial) {
    fs::remove(d / "all.db");
    std::string cmd;
    for (int part = 0; part < 3; ++part)
      cmd += vmcs + " db " + (d / ("p" + std::to_string(part) + ".jsonl")).string() + " -o " + (d / "all.db").string() +
             " --append & ";
    const Result r =
        shell(cmd + "wait; " + vmcs + " db " + (d / "p0.jsonl").string() + " -o " + (d / "check.db").string() +
              " --append >/dev/null; /usr/bin/python3 -c \"import sqlite3,sys; "
              "print(sqlite3.connect(sys.argv[1]).execute('SELECT COUNT(*) FROM runs').fetchone()[0])\" " +
              (d / "all.db").string());
    EXPECT_NE(r.out.find("\n6\n"), std::string::npos) << "trial " << trial << ": " << r.out;
    fs::remove(d / "check.db");
  }
  fs::remove_all(d);
}

TEST(CliAudit, DuplicateKeysInsideMapSettingsAreRefused) {
  // {0: 4, 0: 3} and {range: 1, range: 2} were accepted silently; {0: 4, 00: 3} kept both.
  const fs::path d = scratch("dupmap");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"faults: {failures_at_s: {0: 4, 0: 3}}\n", "faults.failures_at_s.0: given twice"},
      {"routes: {params: {range: 1, range: 2}}\n", "routes.params.range: given twice"},
      {"faults: {failures_at_s: {0: 4, 00: 3}}\n", "UV 0 is given twice"}};
  for (const auto& [text, expected] : cases) {
    write(d / "s.yaml", text);
    const Result r = run("scenario " + (d / "s.yaml").string());
    EXPECT_EQ(r.status, 2) << text << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << text << r.out;
  }
  fs::remove_all(d);
}

TEST(CliAudit, AFullDiskExitsOneAndLeavesNothingHalfWritten) {
  // Exited 2 (bad input) where docs/reliability.md promises 1. A small tmpfs is a full disk;
  // where mounting is not allowed, a file-size limit (EFBIG) stands in for it.
  const fs::path d = scratch("fulldisk");
  const fs::path mnt = d / "small";
  fs::create_directories(mnt);
  const bool mounted = shell("mount -t tmpfs -o size=64k tmpfs " + mnt.string()).status == 0;
  const std::string limit = mounted ? "" : "ulimit -f 16; trap '' XFSZ; ";
  const std::string vmcs = VMCS_EXE;
  const Result r = shell(limit + vmcs + " run -q -d 30 -o " + (mnt / "o").string());
  EXPECT_EQ(r.status, 1) << (mounted ? "tmpfs" : "ulimit -f") << ": " << r.out;
  EXPECT_NE(r.out.find("failed:"), std::string::npos) << r.out;
  EXPECT_TRUE(onlyHolds(mnt, {})) << "a half-written run was left";
  write(d / "e.yaml", "name: x\nseed: 1\nseeds: 200\nscenario:\n  time: {timeout_s: 3}\n  uvs: {count: 3}\n");
  const Result s = shell(limit + vmcs + " sweep -q " + (d / "e.yaml").string() + " -o " + (mnt / "r.jsonl").string());
  EXPECT_EQ(s.status, 1) << s.out;
  if (mounted) (void)shell("umount " + mnt.string());
  fs::remove_all(d);
}

TEST(CliAudit, SighupAndSigkillLeaveNoStagingFolderForGood) {
  // SIGHUP or SIGKILL of `vmcs run` left .OUT.partial-PID-N folders nothing cleaned.
  const fs::path d = scratch("hup");
  const std::string vmcs = VMCS_EXE;
  const std::string start = "cd " + std::string(VMCS_SOURCE_DIR) + " && " + vmcs +
                            " run -q docs/scenarios/robustness-1h.yaml -n 40 -o " + (d / "o").string();
  const Result hup = shell(start + " & pid=$!; sleep 1; kill -HUP $pid; wait $pid; echo status=$?");
  EXPECT_NE(hup.out.find("status=129"), std::string::npos) << hup.out;
  EXPECT_NE(hup.out.find("interrupted by SIGHUP"), std::string::npos) << hup.out;
  EXPECT_TRUE(onlyHolds(d, {}));
  const Result kill = shell(start + " & pid=$!; sleep 1; kill -KILL $pid; wait $pid; echo status=$?");
  EXPECT_NE(kill.out.find("status=137"), std::string::npos) << kill.out;
  bool left = false;
  for (const auto& e : fs::directory_iterator(d))
    left = left || e.path().filename().string().rfind(".o.partial-", 0) == 0;
  EXPECT_TRUE(left) << "SIGKILL cannot be caught: its staging folder stays until the next run";
  EXPECT_EQ(run("run -q -d 3 -o " + (d / "o").string()).status, 0);
  EXPECT_TRUE(onlyHolds(d, {"o"})) << "the next run into the same folder removes the dead run's staging";
  fs::remove_all(d);
}
