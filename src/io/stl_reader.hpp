#pragma once
// A triangle mesh from an STL file, binary or ASCII (told apart by the binary header's facet
// count matching the file's size, as readers commonly do), each vertex scaled by `scale`.
// Checked whole: a truncated file, a vertex that is not finite, a facet of zero area, or a
// facet whose stored normal points against its winding's (the right-hand rule; a zero stored
// normal is accepted, as many exporters write one) is an InputError naming the file and the
// facet (1-based).
#include <array>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace intrude {

struct StlMesh {
  std::vector<std::array<Vec3, 3>> facets;
};

StlMesh read_stl(const std::string& path, double scale = 1.0);
StlMesh parse_stl(const std::string& bytes, const std::string& path, double scale = 1.0);

}  // namespace intrude
