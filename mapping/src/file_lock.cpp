#include "vmcs/mapping/file_lock.hpp"

#include "vmcs/mapping/environment.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace vmcs::mapping {

namespace {

std::string kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

/// flock(LOCK_EX) on @p fd, waiting or not: 0 when held, EWOULDBLOCK when another holder has
/// it (Wait::No), another errno when the file system cannot lock (NFS without flock, ENOLCK).
int lockFd(int fd, FileLock::Wait wait) {
  for (;;) {
    if (::flock(fd, LOCK_EX | (wait == FileLock::Wait::No ? LOCK_NB : 0)) == 0) return 0;
    const int err = errno;
    if (err == EINTR) continue;
    return err;
  }
}

/// Whether @p fd still is the file at @p path (not unlinked or replaced while we waited).
bool stillThere(int fd, const std::string& path) {
  struct stat open {
  }, named{};
  return ::fstat(fd, &open) == 0 && ::stat(path.c_str(), &named) == 0 && open.st_nlink > 0 &&
         open.st_dev == named.st_dev && open.st_ino == named.st_ino;
}

/// Throws: busy (another holder, named) or the file system's refusal to lock.
[[noreturn]] void refuseLock(const std::string& path, int fd, int err, const std::string& holderWhat);

std::string busyMessage(const std::string& path, int fd, const std::string& holderWhat) {
  const std::string holder = lockHolder(fd);
  return quoteValue(path, 200) + ": in use by " + holderWhat + " (" + (holder.empty() ? "holder unknown" : holder) +
         ")";
}

[[noreturn]] void refuseLock(const std::string& path, int fd, int err, const std::string& holderWhat) {
  const std::string message = err == EWOULDBLOCK
                                  ? busyMessage(path, fd, holderWhat)
                                  : quoteValue(path, 200) + ": cannot be locked here (" + std::strerror(err) +
                                        "); expected a local file system that supports flock";
  ::close(fd);
  throw InputError(message);
}

}  // namespace

std::string lockHolder(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return {};
  // "1: FLOCK  ADVISORY  WRITE 4242 08:01:131077 0 EOF": the inode is the last part of the id.
  // Matched by inode alone: under overlay file systems the device /proc/locks names is the
  // layer's, not the one fstat reports.
  std::ifstream locks("/proc/locks");
  std::string ino(1, ':');  // appended piece by piece: GCC 12's false -Wrestrict (GCC bug 105329)
  ino += std::to_string(st.st_ino);
  for (std::string line; std::getline(locks, line);) {
    std::istringstream is(line);
    std::string n, kind, advisory, mode, pid, id;
    if (!(is >> n >> kind)) continue;
    if (kind == "->") continue;  // a waiter, not the holder
    if (!(is >> advisory >> mode >> pid >> id)) continue;
    if (kind != "FLOCK" || id.size() < ino.size() || id.compare(id.size() - ino.size(), ino.size(), ino) != 0) continue;
    std::string out = "pid ";
    out += pid;
    if (pid == std::to_string(::getpid())) out += ", this process";
    return out;
  }
  return {};
}

FileLock FileLock::onFile(const std::string& path, const std::string& what, const std::string& holderWhat, Wait wait) {
  // A few tries: a holder may remove the (still empty) file it created just as we lock it.
  for (int attempt = 0;; ++attempt) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
      throw InputError(quoteValue(path, 200) + ": " + kindOf(st.st_mode) + "; expected " + what);
    bool created = false;
    int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      created = true;
    } else if (errno == EEXIST) {
      fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK);  // never waits on a FIFO swapped in meanwhile
      if (fd >= 0) (void)::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    }
    if (fd < 0) {
      const int err = errno;
      throw InputError(quoteValue(path, 200) + ": cannot open (" + std::strerror(err) + "); expected " + what);
    }
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw InputError(quoteValue(path, 200) + ": " + kindOf(st.st_mode) + "; expected " + what);
    }
    if (const int err = lockFd(fd, wait); err != 0) refuseLock(path, fd, err, holderWhat);
    if (stillThere(fd, path) || attempt >= 3) return FileLock(fd, path, created);
    ::close(fd);  // locked a file that is gone from its path: lock the one there now
  }
}

FileLock FileLock::onFolder(const std::string& path, const std::string& holderWhat, Wait wait) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw InputError(quoteValue(path, 200) + ": cannot open the folder (" + std::strerror(err) + ")");
  }
  if (const int err = lockFd(fd, wait); err != 0) refuseLock(path, fd, err, holderWhat);
  return FileLock(fd, path, false);
}

FileLock::FileLock(FileLock&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)), created_(o.created_) { o.fd_ = -1; }

FileLock& FileLock::operator=(FileLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    path_ = std::move(o.path_);
    created_ = o.created_;
    o.fd_ = -1;
  }
  return *this;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

void FileLock::releaseRemovingIfEmpty() {
  if (fd_ < 0) return;
  struct stat st {};
  if (created_ && ::fstat(fd_, &st) == 0 && st.st_size == 0) (void)::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

}  // namespace vmcs::mapping
