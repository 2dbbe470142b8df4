#include "grainscale/file_output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>

#include "grainscale/error.hpp"
#include "signal_cleanup.hpp"

namespace grainscale {
namespace {

// Removes the temporary file unless release() was called: every early exit cleans up.
class TemporaryFile {
 public:
  explicit TemporaryFile(std::string path) : path_(std::move(path)) {}
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  std::string& path() { return path_; }
  int& fd() { return fd_; }
  void release() { path_.clear(); }

 private:
  std::string path_;
  int fd_ = -1;
};

[[noreturn]] void fail(const std::string& path, const std::string& step, int error) {
  throw Error("cannot write " + path + ": " + step + ": " + std::strerror(error) +
              " (nothing was written; an existing file is unchanged)");
}

void refuse_existing(const std::string& path) { throw InputError(path + " already exists: refusing to replace it"); }

}  // namespace

bool path_exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

void write_file_atomically(const std::string& path, const std::string& content, ExistingFile existing) {
  if (path.empty()) throw InputError("output file name is empty");
  if (existing == ExistingFile::refuse && path_exists(path)) refuse_existing(path);

  // mkstemp wants a writable template; the file lands next to the target, so the rename below
  // stays within one file system (atomic).
  std::string pattern = path + ".tmp.XXXXXX";
  // Interrupted (SIGINT, SIGTERM, SIGHUP) before the rename: the temporary file goes too. Declared
  // before `tmp`, so it outlives the unlink of a failed write; a signal between mkstemp and the
  // registration is held back until the file is registered.
  std::optional<detail::RemoveOnSignal> remove_on_signal;
  TemporaryFile tmp("");
  int fd = -1;
  {
    const detail::BlockFatalSignals hold;
    fd = ::mkstemp(pattern.data());
    if (fd >= 0) remove_on_signal.emplace(pattern);
  }
  if (fd < 0) fail(path, "cannot create a temporary file in its directory", errno);
  tmp.path() = pattern;
  tmp.fd() = fd;
  // mkstemp creates 0600; give the result the permissions a plain create would (0666 & ~umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);

  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "write failed", errno);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail(path, "fsync failed", errno);
  const int closed = ::close(fd);
  tmp.fd() = -1;
  if (closed != 0) fail(path, "close failed", errno);

  if (existing == ExistingFile::refuse) {
    // link() fails with EEXIST instead of replacing: no window between the check and the rename.
    if (::link(tmp.path().c_str(), path.c_str()) == 0) return;  // ~TemporaryFile unlinks the temporary name
    const int error = errno;
    if (error == EEXIST) refuse_existing(path);
    // File systems without hard links (vfat, some FUSE): check, then rename (a tiny window).
    if (error != EPERM && error != EOPNOTSUPP && error != EXDEV) fail(path, "cannot create it", error);
    if (path_exists(path)) refuse_existing(path);
  }
  if (std::rename(tmp.path().c_str(), path.c_str()) != 0) fail(path, "rename failed", errno);
  tmp.release();
}

}  // namespace grainscale
