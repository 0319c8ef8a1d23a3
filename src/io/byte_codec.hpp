#pragma once
// Plain little-endian byte encoding for checkpoints: trivially copyable values and arrays of
// them, each array preceded by its length. The reader checks every length against what is left
// and names the file in its one-line InputError.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace intrude {

// FNV-1a, 64 bit: the checkpoints' checksum, and the fingerprint of a bed file's content.
inline std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

class ByteWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(v.size());
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void text(std::string_view s) {
    value<std::uint64_t>(s.size());
    out.append(s.data(), s.size());
  }
  std::string out;
};

class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string name) : data_(bytes), name_(std::move(name)) {}
  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    if (data_.size() - at_ < sizeof(T)) fail("it is truncated");
    std::memcpy(&v, data_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> array() {
    const auto n = value<std::uint64_t>();
    if (n > (data_.size() - at_) / sizeof(T)) fail("an array runs past the end of the file");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) std::memcpy(v.data(), data_.data() + at_, static_cast<std::size_t>(n) * sizeof(T));
    at_ += static_cast<std::size_t>(n) * sizeof(T);
    return v;
  }
  std::string text() {
    const auto n = value<std::uint64_t>();
    if (n > data_.size() - at_) fail("a text runs past the end of the file");
    std::string s(data_.substr(at_, static_cast<std::size_t>(n)));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  bool at_end() const { return at_ == data_.size(); }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(name_, "(checkpoint)", "is not usable: " + why); }

 private:
  std::string_view data_;
  std::string name_;
  std::size_t at_ = 0;
};

}  // namespace intrude
