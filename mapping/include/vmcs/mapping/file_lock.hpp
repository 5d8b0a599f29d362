#pragma once
/// @file
/// Exclusive locks that name the thing itself, not a spelling of it: an flock on the file
/// (or folder) itself, so a symlink, a hard link or another relative path to it meets the
/// same lock, and nothing is left beside it when the holder ends. Used for a sweep's results
/// file (held for the sweep's life), a server's data folder and a database's folder while it
/// is rewritten.
///
/// Thread-safety rule: one FileLock per holder; the lock is released when it is destroyed
/// (or the process ends, however it ends).

#include <string>

namespace vmcs::mapping {

class FileLock {
 public:
  enum class Wait : bool { No, Yes };

  /// Locks the regular file @p path, creating it (empty) when absent. Throws InputError
  /// naming it for a folder, a device or anything but a regular file ("expected @p what"),
  /// one it cannot open, and, with Wait::No, one another holder locks ("... is in use by
  /// @p holderWhat (pid N)"). With Wait::Yes it waits for the holder.
  static FileLock onFile(const std::string& path, const std::string& what, const std::string& holderWhat,
                         Wait wait = Wait::No);
  /// Locks the folder @p path itself (its own descriptor), as onFile does.
  static FileLock onFolder(const std::string& path, const std::string& holderWhat, Wait wait = Wait::No);

  FileLock(FileLock&& o) noexcept;
  FileLock& operator=(FileLock&& o) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();

  /// Whether onFile() created the file (it did not exist before).
  [[nodiscard]] bool created() const { return created_; }
  /// The descriptor the lock is held on.
  [[nodiscard]] int fd() const { return fd_; }
  /// Removes the file onFile() created, if it is still empty (nothing was written into it),
  /// then releases the lock: a refused or failed run leaves no empty file behind.
  void releaseRemovingIfEmpty();

 private:
  FileLock(int fd, std::string path, bool created) : fd_(fd), path_(std::move(path)), created_(created) {}
  int fd_ = -1;
  std::string path_;
  bool created_ = false;
};

/// Who holds an flock on the file open as @p fd, from /proc/locks ("pid N"), or "" when
/// unknown (held from another machine, or no /proc).
[[nodiscard]] std::string lockHolder(int fd);

}  // namespace vmcs::mapping
