#pragma once
// Closed triangle meshes for the tests, written as ASCII STL: a box and an n-sided prism (a
// rod), counter-clockwise seen from outside.
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace intrude::test {

// `bad_vertex` replaces the third facet's first vertex (for the reader's refusals).
inline void write_ascii_stl(const std::filesystem::path& path, const std::vector<std::array<Vec3, 3>>& facets, const std::string& bad_vertex = "") {
  std::ofstream f(path);
  f << "solid part\n";
  for (std::size_t k = 0; k < facets.size(); ++k) {
    f << "facet normal 0 0 0\nouter loop\n";
    for (int v = 0; v < 3; ++v) {
      if (k == 2 && v == 0 && !bad_vertex.empty()) {
        f << "vertex " << bad_vertex << "\n";
        continue;
      }
      char line[200];
      std::snprintf(line, sizeof line, "vertex %.17g %.17g %.17g\n", facets[k][v].x, facets[k][v].y, facets[k][v].z);
      f << line;
    }
    f << "endloop\nendfacet\n";
  }
  f << "endsolid part\n";
}

inline std::vector<std::array<Vec3, 3>> box(const Vec3& h) {
  const Vec3 c[8] = {{-h.x, -h.y, -h.z}, {h.x, -h.y, -h.z}, {h.x, h.y, -h.z}, {-h.x, h.y, -h.z},
                     {-h.x, -h.y, h.z},  {h.x, -h.y, h.z},  {h.x, h.y, h.z},  {-h.x, h.y, h.z}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  std::vector<std::array<Vec3, 3>> f;
  for (const auto& q : quads) {
    f.push_back({c[q[0]], c[q[1]], c[q[2]]});
    f.push_back({c[q[0]], c[q[2]], c[q[3]]});
  }
  return f;
}

// A closed n-sided prism of radius r (vertices on the circle) from z = 0 to z = height.
inline std::vector<std::array<Vec3, 3>> rod(double r, double height, int n) {
  std::vector<std::array<Vec3, 3>> f;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2.0 * M_PI * k / n, a1 = 2.0 * M_PI * (k + 1) / n;
    const Vec3 p0{r * std::cos(a0), r * std::sin(a0), 0.0}, p1{r * std::cos(a1), r * std::sin(a1), 0.0};
    const Vec3 up{0.0, 0.0, height};
    f.push_back({p0, p1, p1 + up});
    f.push_back({p0, p1 + up, p0 + up});
    f.push_back({Vec3{0, 0, 0}, p1, p0});          // bottom, seen from below
    f.push_back({up, p0 + up, p1 + up});          // top
  }
  return f;
}

}  // namespace intrude::test
