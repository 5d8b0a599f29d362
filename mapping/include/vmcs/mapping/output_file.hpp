#pragma once
/// @file
/// Writing output files so that a failure keeps its cause: a full disk (the machine's fault:
/// the tools exit 1) is told apart from a path the user gave that cannot be written (bad
/// input: exit 2). iostreams forget errno by the time a failure is noticed; OutputFile's
/// buffer records the errno of the first write that failed.

#include "vmcs/mapping/environment.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace vmcs::mapping {

/// A write that failed for a reason that is the machine's, not the input's: the disk or the
/// quota is full, an I/O error. The tools exit 1 for it (exit 2 is for bad input); nothing
/// half-written is left (the writers stage and rename).
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Whether errno value @p err is the machine's failure (ENOSPC, EDQUOT, EIO, EFBIG) rather
/// than something the user named (a path that cannot be written, a read-only folder).
[[nodiscard]] inline bool isMachineWriteFailure(int err) {
  return err == ENOSPC || err == EDQUOT || err == EIO || err == EFBIG;
}

/// Throws for a write of @p what that failed with errno @p err: WriteError (exit 1) when the
/// machine failed, else @p InputKind (an InputError: exit 2). The message gives the reason.
template <class InputKind>
[[noreturn]] void throwWriteFailure(const std::string& what, int err) {
  const std::string message = what + " (" + (err != 0 ? std::strerror(err) : "write failed") + ")";
  if (isMachineWriteFailure(err)) throw WriteError(message);
  throw InputKind(message);
}

/// @p err, or when it is 0 (a stream that kept no errno) ENOSPC if the file system holding
/// @p where has less than 1 MiB or no inodes left, else 0.
[[nodiscard]] int writeFailureCause(int err, const std::filesystem::path& where);

/// A file written through a buffer that keeps the errno of its first failed write.
/// Thread-safety rule: one writer per OutputFile.
class OutputFile {
 public:
  /// Opens @p path for writing (truncating); ok() tells whether it opened, error() why not.
  explicit OutputFile(const std::filesystem::path& path, std::ios::openmode mode = std::ios::binary | std::ios::trunc);
  [[nodiscard]] bool ok() const { return open_; }
  [[nodiscard]] std::ostream& stream() { return os_; }
  /// Flushes; the errno of the first write that failed (0: everything was written, or the
  /// failure left no errno).
  [[nodiscard]] int finish();
  /// Whether every write so far went through.
  [[nodiscard]] bool good() const { return os_.good(); }
  [[nodiscard]] int error() const { return buf_.err != 0 ? buf_.err : openErr_; }

 private:
  struct Buf : std::filebuf {
    int err = 0;
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;
    int sync() override;
  };
  Buf buf_;
  std::ostream os_{&buf_};
  bool open_ = false;
  int openErr_ = 0;
};

/// The hidden name a file or folder is staged under beside @p target until it is whole:
/// ".NAME.partial-PID" followed by @p suffix, so two processes never share one and a listing
/// that skips dot files never shows it.
[[nodiscard]] std::filesystem::path stagingPath(const std::filesystem::path& target, const std::string& suffix = "");
/// The start every staging name of @p target shares, whatever the process: ".NAME.partial-"
/// (for finding the leftovers of a process that was killed).
[[nodiscard]] std::string stagingPrefix(const std::filesystem::path& target);

/// A file written all or nothing: the writer writes path() (stagingPath(target)); commit()
/// moves it over target() in one rename, so a reader sees the old file or the whole new one.
/// Destroyed uncommitted (an error, a throw), it removes what was staged and the companions
/// named by alsoRemove() (SQLite's "-journal"). The project's writers of whole files (maps,
/// databases, replays, the port file) stage through it; run folders through
/// swarm::StagedDirectory, which names its folder the same way.
///
/// Thread-safety rule: one writer per StagedFile.
class StagedFile {
 public:
  explicit StagedFile(std::filesystem::path target);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  /// A file beside path() that the writer may leave (path() + @p suffix), removed with it.
  void alsoRemove(const std::string& suffix) { companions_.push_back(suffix); }
  /// Moves the staged file over target(); on failure returns why (the staged file is then
  /// removed by the destructor).
  [[nodiscard]] std::error_code commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path path_;
  std::vector<std::string> companions_;
  bool committed_ = false;
};

/// Writes @p bytes to @p target all or nothing. Throws WriteError when the machine failed
/// (a full disk), else @p InputKind, each "TARGET: cannot write the file (why)".
template <class InputKind>
void writeWholeFile(const std::filesystem::path& target, std::string_view bytes) {
  StagedFile staged(target);
  {
    OutputFile f(staged.path());
    if (!f.ok()) throwWriteFailure<InputKind>(target.string() + ": cannot write the file", f.error());
    f.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (const int err = f.finish(); err != 0)
      throwWriteFailure<InputKind>(target.string() + ": cannot write the file", writeFailureCause(err, staged.path()));
  }
  if (const std::error_code ec = staged.commit())
    throw InputKind(target.string() + ": cannot move the file into place (" + ec.message() + ")");
}

}  // namespace vmcs::mapping
