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

}  // namespace vmcs::mapping
