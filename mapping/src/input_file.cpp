#include "vmcs/mapping/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vmcs/mapping/environment.hpp"

namespace vmcs::mapping {

namespace {

/// Closes a descriptor on every path out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_;
};

const char* kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "a special file";
}

/// Opens and checks; returns the open descriptor and the file size.
int openChecked(const std::string& path, std::uint64_t maxBytes, const std::string& what, std::uint64_t& size) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer for ever.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open (" + std::strerror(errno) + "); expected " + what);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw InputError(path + ": cannot read (" + std::strerror(err) + "); expected " + what);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path + ": " + kindOf(st.st_mode) + ", not a regular file; expected " + what);
  }
  size = static_cast<std::uint64_t>(st.st_size);
  if (size > maxBytes) {
    ::close(fd);
    throw InputError(path + ": " + std::to_string(size) + " bytes, more than the " + std::to_string(maxBytes) +
                     " bytes allowed for " + what);
  }
  return fd;
}

}  // namespace

void checkInputFile(const std::string& path, std::uint64_t maxBytes, const std::string& what) {
  std::uint64_t size = 0;
  const Fd fd(openChecked(path, maxBytes, what, size));
}

std::string readInputFile(const std::string& path, std::uint64_t maxBytes, const std::string& what) {
  std::uint64_t size = 0;
  const Fd fd(openChecked(path, maxBytes, what, size));
  std::string bytes;
  bytes.resize(static_cast<std::size_t>(size));
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd.get(), bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path + ": read failed (" + std::strerror(errno) + "); expected " + what);
    if (n == 0) break;  // shrank while we read: take what is there
    got += static_cast<std::size_t>(n);
  }
  bytes.resize(got);
  return bytes;
}

}  // namespace vmcs::mapping
