#include "io/stl_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/error.hpp"

namespace intrude {

namespace {

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check_facet(const std::string& path, std::size_t k, const Vec3& stored_normal, const std::array<Vec3, 3>& v) {
  for (const Vec3& p : v) {
    if (!finite(p)) throw InputError(path, fmt::format("facet {}: vertex ({}, {}, {})", k + 1, p.x, p.y, p.z), "every vertex must be finite");
  }
  const Vec3 n = cross(v[1] - v[0], v[2] - v[0]);
  const double scale = std::max({norm2(v[1] - v[0]), norm2(v[2] - v[0]), norm2(v[2] - v[1])});
  if (!(norm(n) > 1e-12 * scale)) throw InputError(path, fmt::format("facet {}: zero area", k + 1), "every facet must have three distinct, non-collinear vertices");
  if (!finite(stored_normal)) throw InputError(path, fmt::format("facet {}: normal not finite", k + 1), "a facet normal must be finite (or zero)");
  if (dot(stored_normal, n) < 0.0) {
    throw InputError(path, fmt::format("facet {}: its normal points against its vertices' winding", k + 1),
                     "the normal and the counter-clockwise winding seen from outside must agree (or the normal be zero)");
  }
}

StlMesh parse_binary(const std::string& bytes, const std::string& path, double scale) {
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  StlMesh m;
  const char* at = bytes.data() + 84;
  for (std::uint32_t k = 0; k < count; ++k, at += 50) {
    float f[12];
    std::memcpy(f, at, sizeof f);
    const Vec3 n{f[0], f[1], f[2]};
    std::array<Vec3, 3> v{Vec3{f[3], f[4], f[5]}, Vec3{f[6], f[7], f[8]}, Vec3{f[9], f[10], f[11]}};
    check_facet(path, k, n, v);
    for (Vec3& p : v) p *= scale;
    m.facets.push_back(v);
  }
  return m;
}

StlMesh parse_ascii(const std::string& bytes, const std::string& path, double scale) {
  std::istringstream in(bytes);
  std::string word;
  StlMesh m;
  auto expect = [&](const char* want, std::size_t k) {
    if (!(in >> word) || word != want) {
      throw InputError(path, fmt::format("facet {}: \"{}\" where \"{}\" belongs", k + 1, in ? word : "(end of file)", want),
                       "an ASCII STL file of facet normal / outer loop / 3 vertex / endloop / endfacet blocks (truncated?)");
    }
  };
  auto number = [&](std::size_t k) {
    if (!(in >> word)) throw InputError(path, fmt::format("facet {}: (end of file)", k + 1), "an ASCII STL file must not end inside a facet (truncated?)");
    if (word == "nan" || word == "-nan" || word == "NaN" || word == "inf" || word == "-inf") return std::nan("");
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0') throw InputError(path, fmt::format("facet {}: \"{}\"", k + 1, word), "must be a number");
    return v;
  };
  in >> word;  // solid
  std::getline(in, word);  // its name
  for (std::size_t k = 0;; ++k) {
    if (!(in >> word)) throw InputError(path, "(no endsolid)", "an ASCII STL file ends with endsolid (truncated?)");
    if (word == "endsolid") break;
    if (word != "facet") throw InputError(path, fmt::format("facet {}: \"{}\"", k + 1, word), "each facet begins with \"facet normal\"");
    expect("normal", k);
    const Vec3 n{number(k), number(k), number(k)};
    expect("outer", k);
    expect("loop", k);
    std::array<Vec3, 3> v;
    for (Vec3& p : v) {
      expect("vertex", k);
      p = {number(k), number(k), number(k)};
    }
    expect("endloop", k);
    expect("endfacet", k);
    check_facet(path, k, n, v);
    for (Vec3& p : v) p *= scale;
    m.facets.push_back(v);
  }
  return m;
}

}  // namespace

StlMesh parse_stl(const std::string& bytes, const std::string& path, double scale) {
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50 * static_cast<std::size_t>(count)) {
      if (count == 0) throw InputError(path, "0 facets", "an STL file must hold at least one facet");
      return parse_binary(bytes, path, scale);
    }
  }
  if (bytes.compare(0, 5, "solid") == 0) {
    StlMesh m = parse_ascii(bytes, path, scale);
    if (m.facets.empty()) throw InputError(path, "0 facets", "an STL file must hold at least one facet");
    return m;
  }
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    throw InputError(path, fmt::format("{} bytes for {} facets", bytes.size(), count),
                     fmt::format("a binary STL file of {} facets has {} bytes (truncated?)", count, 84 + 50 * static_cast<std::size_t>(count)));
  }
  throw InputError(path, fmt::format("{} bytes", bytes.size()), "is neither a binary STL file (84-byte header) nor an ASCII one (\"solid\")");
}

StlMesh read_stl(const std::string& path, double scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(missing)", "the mesh file must exist and be readable");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_stl(bytes, path, scale);
}

}  // namespace intrude
