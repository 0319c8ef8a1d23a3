#pragma once
// Files appear whole or not at all: written under a temporary name, synced to disk, renamed
// over PATH, and the folder synced, so a crash or a full disk at any moment leaves either the
// old file or the new one. The temporary name is the writer's own (PATH.partial.PID): two
// processes writing one file at once, as the array tasks of one study write its summary, each
// rename a whole file of their own, the last one winning, instead of one renaming the other's
// away under it.
#include <string>

namespace intrude {

// PATH.partial.PID, this process's temporary name for PATH.
std::string temporary_path_of(const std::string& path);

// Throws RunError naming the path and the system's reason (a full disk, an unwritable folder)
// if the file cannot be written; the temporary file is removed and an existing PATH is untouched.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace intrude
