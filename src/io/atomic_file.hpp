#pragma once
// Files appear whole or not at all: written under a temporary name (PATH.partial), synced to
// disk, renamed over PATH, and the folder synced, so a crash or a full disk at any moment leaves
// either the old file or the new one.
#include <string>

namespace intrude {

// Throws RunError naming the path and the system's reason (a full disk, an unwritable folder)
// if the file cannot be written; the temporary file is removed and an existing PATH is untouched.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace intrude
