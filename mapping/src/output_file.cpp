#include "vmcs/mapping/output_file.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

namespace vmcs::mapping {

int writeFailureCause(int err, const std::filesystem::path& where) {
  if (err != 0) return err;
  std::filesystem::path dir = where;
  std::error_code ec;
  while (!dir.empty() && !std::filesystem::is_directory(dir, ec)) dir = dir.parent_path();
  struct statvfs st {};
  if (dir.empty() || ::statvfs(dir.c_str(), &st) != 0) return 0;
  const unsigned long long freeBytes = static_cast<unsigned long long>(st.f_bavail) * st.f_frsize;
  return freeBytes < (1ULL << 20) || (st.f_files > 0 && st.f_favail == 0) ? ENOSPC : 0;
}

OutputFile::OutputFile(const std::filesystem::path& path, std::ios::openmode mode) {
  errno = 0;
  open_ = buf_.open(path, mode | std::ios::out) != nullptr;
  if (!open_) {
    openErr_ = errno;
    os_.setstate(std::ios::badbit);
  }
}

OutputFile::Buf::int_type OutputFile::Buf::overflow(int_type c) {
  errno = 0;
  const int_type r = std::filebuf::overflow(c);
  if (traits_type::eq_int_type(r, traits_type::eof()) && err == 0) err = errno != 0 ? errno : EIO;
  return r;
}

std::streamsize OutputFile::Buf::xsputn(const char* s, std::streamsize n) {
  errno = 0;
  const std::streamsize r = std::filebuf::xsputn(s, n);
  if (r < n && err == 0) err = errno != 0 ? errno : EIO;
  return r;
}

int OutputFile::Buf::sync() {
  errno = 0;
  const int r = std::filebuf::sync();
  if (r != 0 && err == 0) err = errno != 0 ? errno : EIO;
  return r;
}

int OutputFile::finish() {
  os_.flush();
  errno = 0;
  if (buf_.close() == nullptr && buf_.err == 0 && open_) buf_.err = errno != 0 ? errno : EIO;
  open_ = false;
  return os_.good() || buf_.err != 0 ? buf_.err : EIO;
}

std::string stagingPrefix(const std::filesystem::path& target) {
  // Appended piece by piece: GCC 12 reports a false -Wrestrict on "." + string (GCC bug 105329).
  std::string name(1, '.');
  name += target.filename().string();
  name += ".partial-";
  return name;
}

std::filesystem::path stagingPath(const std::filesystem::path& target, const std::string& suffix) {
  std::string name = stagingPrefix(target);
  name += std::to_string(::getpid());
  name += suffix;
  return target.parent_path() / name;
}

StagedFile::StagedFile(std::filesystem::path target) : target_(std::move(target)), path_(stagingPath(target_)) {
  std::error_code ec;
  std::filesystem::remove(path_, ec);  // a leftover of this process id's earlier life
}

StagedFile::~StagedFile() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove(path_, ec);
  for (const std::string& c : companions_) std::filesystem::remove(path_.string() + c, ec);
}

std::error_code StagedFile::commit() {
  std::error_code ec;
  std::filesystem::rename(path_, target_, ec);
  if (!ec) committed_ = true;
  return ec;
}

}  // namespace vmcs::mapping
