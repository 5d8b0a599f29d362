#pragma once
/// @file
/// Reading an input file safely: every reader of user files (maps, scenarios, experiments,
/// recordings, result rows) goes through here, so a FIFO cannot hang a command, a device
/// such as /dev/zero cannot fill memory, and an oversized file is refused before it is read.

#include <cstdint>
#include <string>

namespace vmcs::mapping {

/// Largest file each kind of input may be (bytes). docs/reliability.md lists them.
inline constexpr std::uint64_t kMaxMapFileBytes = 1ULL << 30;         ///< 1 GiB: an OctoMap .bt/.ot
inline constexpr std::uint64_t kMaxTextInputBytes = 16ULL << 20;      ///< 16 MiB: a scenario or experiment
inline constexpr std::uint64_t kMaxResultsFileBytes = 16ULL << 30;    ///< 16 GiB: sweep rows (JSONL)
inline constexpr std::uint64_t kMaxRecordingFileBytes = 16ULL << 30;  ///< 16 GiB: a recording's frames

/// Throws InputError ("PATH: cannot open WHAT", "PATH: not a regular file (a FIFO); expected
/// WHAT", "PATH: N bytes; at most M for WHAT") unless @p path is a readable regular file of
/// at most @p maxBytes. Never blocks: a FIFO is opened non-blocking and refused.
void checkInputFile(const std::string& path, std::uint64_t maxBytes, const std::string& what);

/// checkInputFile, then the whole file. @p what says what was expected ("an OctoMap .bt or
/// .ot file"); it ends every message.
[[nodiscard]] std::string readInputFile(const std::string& path, std::uint64_t maxBytes, const std::string& what);

}  // namespace vmcs::mapping
