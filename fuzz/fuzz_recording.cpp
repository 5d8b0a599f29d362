// The recording reader: input = header JSON, a 0xFF 0x00 separator, frame bytes, separator,
// obstacle bytes (each part optional), written as a run folder and read back.
#include "fuzz_common.hpp"
#include "vmcs/swarm/recording.hpp"

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::string all = vmcs::fuzz::text(data, size);
  const std::string sep("\xff\x00", 2);
  const std::size_t a = all.find(sep);
  const std::size_t b = a == std::string::npos ? std::string::npos : all.find(sep, a + 2);
  const fs::path dir = vmcs::fuzz::scratch() / "rec";
  fs::remove_all(dir);
  fs::create_directories(dir);
  vmcs::fuzz::writeFile(dir / vmcs::swarm::kRecordingHeaderFile, all.substr(0, a));
  if (a != std::string::npos)
    vmcs::fuzz::writeFile(dir / vmcs::swarm::kRecordingFramesFile,
                          all.substr(a + 2, b == std::string::npos ? std::string::npos : b - a - 2));
  if (b != std::string::npos) vmcs::fuzz::writeFile(dir / vmcs::swarm::kRecordingObstaclesFile, all.substr(b + 2));
  try {
    (void)vmcs::swarm::readRecording(dir);
  } catch (const vmcs::mapping::InputError&) {}
  return 0;
}
