#include "io/checkpoint_codec.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace intrude {

std::string read_checkpoint_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "(checkpoint)", "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(checkpoint)", "cannot be read");
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (in.bad()) throw InputError(path, "(checkpoint)", "cannot be read");
  return bytes;
}

ByteReader open_checkpoint(const std::string& bytes, const std::string& name, std::string_view magic, std::string_view kind) {
  if (bytes.size() < magic.size() + sizeof(std::uint64_t) || std::memcmp(bytes.data(), magic.data(), magic.size()) != 0) {
    throw InputError(name, "(checkpoint)", "is not an intrude " + std::string(kind) + " checkpoint");
  }
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
  if (stored != fnv1a(bytes.data(), bytes.size() - sizeof(stored))) {
    throw InputError(name, "(checkpoint)", "is damaged: its checksum does not match (truncated or altered)");
  }
  return ByteReader(std::string_view(bytes).substr(magic.size(), bytes.size() - magic.size() - sizeof(stored)), name);
}

}  // namespace intrude
