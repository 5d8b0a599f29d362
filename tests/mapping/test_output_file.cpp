// Whole files written all or nothing (StagedFile, writeWholeFile): a reader sees the old file
// or the whole new one, and a writer that fails or throws leaves nothing beside the target.
#include "vmcs/mapping/output_file.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

using namespace vmcs::mapping;
namespace fs = std::filesystem;

namespace {
fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vmcs_output_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
std::size_t entries(const fs::path& d) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}
}  // namespace

TEST(StagedFile, IsWrittenUnderAHiddenNameAndReplacesTheTargetOnlyOnCommit) {
  const fs::path d = freshDir("commit");
  const fs::path target = d / "out.json";
  std::ofstream(target) << "old\n";
  {
    StagedFile s(target);
    EXPECT_EQ(s.path().parent_path(), d);
    EXPECT_EQ(s.path().filename().string().rfind(".out.json.partial-" + std::to_string(::getpid()), 0), 0U);
    std::ofstream(s.path()) << "new\n";
    EXPECT_EQ(slurp(target), "old\n");  // not yet
    EXPECT_FALSE(s.commit());
  }
  EXPECT_EQ(slurp(target), "new\n");
  EXPECT_EQ(entries(d), 1U);
}

TEST(StagedFile, NeverCommittedItLeavesTheOldFileAndNothingElse) {
  const fs::path d = freshDir("abandon");
  const fs::path target = d / "runs.db";
  std::ofstream(target) << "old\n";
  try {
    StagedFile s(target);
    s.alsoRemove("-journal");
    std::ofstream(s.path()) << "half";
    std::ofstream(s.path().string() + "-journal") << "j";
    throw std::runtime_error("the writer failed");
  } catch (const std::runtime_error&) {}
  EXPECT_EQ(slurp(target), "old\n");
  EXPECT_EQ(entries(d), 1U);
}

TEST(StagedFile, ARelativeTargetIsStagedInTheWorkingFolder) {
  EXPECT_EQ(stagingPath("map.bt").parent_path(), fs::path());
  EXPECT_EQ(stagingPath("a/map.bt", "-7").filename().string(), ".map.bt.partial-" + std::to_string(::getpid()) + "-7");
}

TEST(WriteWholeFile, WritesTheBytesOrThrowsTheGivenKindNamingTheTarget) {
  const fs::path d = freshDir("whole");
  const fs::path target = d / "port";
  writeWholeFile<InputError>(target, std::string("8080\n\0x", 7));
  EXPECT_EQ(slurp(target), std::string("8080\n\0x", 7));
  const fs::path missing = d / "no-such-folder" / "port";
  try {
    writeWholeFile<InputError>(missing, "1\n");
    FAIL() << "a file in a missing folder was written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string() + ": cannot write the file"), std::string::npos) << e.what();
  }
  EXPECT_EQ(entries(d), 1U);
}
