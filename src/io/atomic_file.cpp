#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace intrude {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path, int error) {
  throw RunError("cannot " + what + " " + path + ": " + std::strerror(error) +
                 (error == ENOSPC || error == EDQUOT ? " (the disk is full)"
                  : error == EACCES || error == EPERM || error == EROFS ? " (the folder is not writable)"
                                                                         : ""));
}

// Writes all of `content` to `fd`, retrying short writes; returns 0 or the errno.
int write_all(int fd, const std::string& content) {
  const char* at = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, at, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    at += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

// The rename itself is only durable once the folder's entry is on disk. Some file systems do
// not sync folders (EINVAL); the file's contents are already synced there.
void sync_folder_of(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string folder = parent.empty() ? std::string(".") : parent.string();
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0 && error != EINVAL && error != EROFS) fail("sync the folder of", path, error);
}

}  // namespace

std::string temporary_path_of(const std::string& path) { return path + ".partial." + std::to_string(::getpid()); }

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string temporary = temporary_path_of(path);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail("create", temporary, errno);
  int error = write_all(fd, content);
  if (error == 0 && ::fsync(fd) != 0 && errno != EINVAL) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0 && ::rename(temporary.c_str(), path.c_str()) != 0) {
    error = errno;
    ::unlink(temporary.c_str());
    fail("rename " + temporary + " to", path, error);
  }
  if (error != 0) {
    ::unlink(temporary.c_str());
    fail("write", path, error);
  }
  sync_folder_of(path);
}

}  // namespace intrude
