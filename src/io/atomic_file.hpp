#pragma once
// Files appear whole or not at all: written under a temporary name, flushed, then renamed.
#include <string>

namespace intrude {

// Throws RunError naming the path if the file cannot be written.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace intrude
