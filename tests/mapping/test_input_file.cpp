// Reading user files: special files never block or fill memory, oversized files are refused
// before a byte is read, and a map whose query grid would be too large is refused before
// anything is allocated.
#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/occupancy_world.hpp"

#include <octomap/OcTree.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace vmcs::mapping;
namespace fs = std::filesystem;

namespace {
fs::path scratchDir() {
  const fs::path d = fs::temp_directory_path() / ("vmcs_input_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
std::string errorOf(const std::string& path, std::uint64_t cap = kMaxTextInputBytes) {
  try {
    (void)readInputFile(path, cap, "a test file");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(InputFile, ReadsARegularFileWhole) {
  const fs::path p = scratchDir() / "plain.txt";
  std::ofstream(p, std::ios::binary) << "abc\n\0def";
  EXPECT_EQ(readInputFile(p.string(), 100, "a test file"), std::string("abc\n"));
  fs::remove(p);
}

TEST(InputFile, AFifoIsRefusedAtOnceInsteadOfWaitingForAWriter) {
  const fs::path p = scratchDir() / "fifo";
  fs::remove(p);
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  // A blocking open would never return: the test would hang until ctest's timeout.
  const std::string e = errorOf(p.string());
  EXPECT_NE(e.find("a FIFO, not a regular file; expected a test file"), std::string::npos) << e;
  fs::remove(p);
}

TEST(InputFile, DevicesAndFoldersAreRefusedWithoutReading) {
  EXPECT_NE(errorOf("/dev/zero").find("/dev/zero: a character device, not a regular file"), std::string::npos);
  EXPECT_NE(errorOf(scratchDir().string()).find("a folder, not a regular file"), std::string::npos);
  EXPECT_NE(errorOf("/no/such/file").find("/no/such/file: cannot open"), std::string::npos);
}

TEST(InputFile, AnOversizedFileIsRefusedBeforeItIsRead) {
  // A sparse file: 2 GiB on paper, nothing on disk; reading it would take 2 GiB of memory.
  const fs::path p = scratchDir() / "huge.bt";
  { std::ofstream(p, std::ios::binary) << "# Octomap OcTree binary file\n"; }
  fs::resize_file(p, 2ULL << 30);
  const std::string e = errorOf(p.string(), kMaxMapFileBytes);
  EXPECT_NE(e.find("2147483648 bytes, more than the 1073741824 bytes allowed for a test file"), std::string::npos) << e;
  try {
    (void)OccupancyWorld::load(p.string());
    ADD_FAILURE() << "an oversized map loaded";
  } catch (const MapError& ex) {
    EXPECT_NE(std::string(ex.what()).find("more than the 1073741824 bytes allowed"), std::string::npos) << ex.what();
  }
  fs::remove(p);
}

TEST(MapLimits, AGridTooLargeIsRefusedBeforeAllocationWithItsSize) {
  // Two known leaves 600 m apart at 1 cm: a few hundred bytes of tree, (6e4)^3 cells of grid.
  auto tree = std::make_shared<octomap::OcTree>(0.01);
  tree->updateNode(octomap::point3d(-300.0F, -300.0F, -300.0F), true);
  tree->updateNode(octomap::point3d(300.0F, 300.0F, 300.0F), true);
  const fs::path p = scratchDir() / "far_apart.bt";
  ASSERT_TRUE(tree->writeBinary(p.string()));
  EXPECT_LT(fs::file_size(p), 2000U);
  try {
    (void)OccupancyWorld::load(p.string());
    ADD_FAILURE() << "a map needing a huge grid loaded";
  } catch (const MapError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the query grid would need"), std::string::npos) << m;
    EXPECT_NE(m.find("more than the 1024 MiB allowed"), std::string::npos) << m;
    EXPECT_NE(m.find(p.string()), std::string::npos) << m;
  }
  fs::remove(p);
}

TEST(MapLimits, AnAbsurdResolutionIsRefusedFromTheHeader) {
  // Issue 17: res 1e-300 gave a zero-size world and "-nan%" in map info.
  const std::string bytes =
      std::string("# Octomap OcTree binary file\nid OcTree\nsize 1\nres 1e-300\ndata\n") + std::string(2, '\0');
  try {
    (void)OccupancyWorld::fromBytes(bytes, "tiny.bt");
    ADD_FAILURE() << "a 1e-300 m resolution was accepted";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("tiny.bt: header 'res': expected a resolution in [0.0001, 1000] m"),
              std::string::npos)
        << e.what();
  }
}

TEST(MapLimits, NumbersInMessagesAreShortNotFixedPoint) {
  EXPECT_EQ(formatNumber(13.1), "13.1");
  EXPECT_EQ(formatNumber(1e300), "1e+300");
  EXPECT_EQ(formatNumber(0.5), "0.5");
}
