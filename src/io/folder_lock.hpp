#pragma once
// One writer per result folder: an advisory lock (flock(2)) on the folder itself (no lock file
// is left in it), released when the lock is destroyed or the process dies. A whole study holds it exclusively; a Slurm array
// task (--speed-index) holds it shared, with an exclusive lock on its own run folder, so that
// the tasks of one study run side by side while a second study in the same folder is refused.
// The tasks then write the study's analysis one after the other (Mode::exclusive_wait on the
// analysis folder): each analyses the tasks done when it has the lock, so the last one to take
// it writes the analysis of all of them.
#include <filesystem>
#include <string>

namespace intrude {

class FolderLock {
 public:
  enum class Mode { exclusive, shared, exclusive_wait };
  // Throws InputError naming `key` (the flag that chose the folder), the folder and the process
  // ids that hold it, if the lock is taken (exclusive_wait waits for it instead).
  FolderLock(const std::filesystem::path& folder, Mode mode, const std::string& key);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock(FolderLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

 private:
  int fd_ = -1;
};

}  // namespace intrude
