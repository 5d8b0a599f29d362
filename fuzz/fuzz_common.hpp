#pragma once
/// @file
/// Shared by the libFuzzer harnesses. The rule each harness holds: any input either parses
/// or is refused with the project's InputError (one line naming the file or field). Any
/// other exception escapes and aborts, and libFuzzer reports it as a finding, as it does a
/// crash, a sanitizer report, a leak or a hang.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace vmcs::fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A scratch folder per process (libFuzzer's -jobs/-workers run several), emptied per input.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("vmcs_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void writeFile(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace vmcs::fuzz
