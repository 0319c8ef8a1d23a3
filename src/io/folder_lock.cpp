#include "io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.hpp"

namespace intrude {

namespace {

// The processes holding a flock on the file with this inode, from /proc/locks (Linux): lines
// like "1: FLOCK  ADVISORY  WRITE 1234 08:01:5678 0 EOF".
std::string holders_of(ino_t inode) {
  std::ifstream locks("/proc/locks");
  std::string line, pids;
  while (std::getline(locks, line)) {
    std::istringstream in(line);
    std::string number, kind, advisory, access, pid, device;
    if (!(in >> number >> kind)) continue;
    if (kind == "->") in >> kind;  // a waiting lock
    if (!(in >> advisory >> access >> pid >> device) || kind != "FLOCK") continue;
    const auto last_colon = device.rfind(':');
    if (last_colon == std::string::npos || device.substr(last_colon + 1) != std::to_string(inode)) continue;
    pids += (pids.empty() ? "" : ", ") + pid;
  }
  return pids.empty() ? "another process" : "process " + pids;
}

}  // namespace

FolderLock::FolderLock(const std::filesystem::path& folder, Mode mode, const std::string& key) {
  fd_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(key, folder.string(), std::string("cannot be opened to lock it: ") + std::strerror(errno));
  if (mode == Mode::exclusive_wait) {
    int rc = 0;
    while ((rc = ::flock(fd_, LOCK_EX)) != 0 && errno == EINTR) {
    }
    if (rc == 0) return;
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    throw InputError(key, folder.string(), std::string("cannot be locked: ") + std::strerror(error));
  }
  if (::flock(fd_, (mode == Mode::exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
    struct stat st {};
    const std::string who = ::fstat(fd_, &st) == 0 ? holders_of(st.st_ino) : "another process";
    ::close(fd_);
    fd_ = -1;
    throw InputError(key, folder.string(),
                     "is in use by intrude (" + who + "); wait for it to finish, or choose another folder");
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

}  // namespace intrude
