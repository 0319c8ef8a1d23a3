// Meshes: the closest point of a triangle against points worked out by hand in each of its
// seven Voronoi regions, and the STL reader (binary and ASCII give the same facets; a scale
// multiplies them) refusing truncated files, non-finite vertices, zero-area facets and
// normals against the winding, naming the file and the facet.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "expect_vec.hpp"
#include "geometry/triangle.hpp"
#include "geometry/body.hpp"
#include "geometry/triangle_mesh.hpp"
#include "io/stl_reader.hpp"

namespace intrude {
namespace {

using test::expect_vec;

TEST(Triangle, ClosestPointInEveryRegion) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  struct Case {
    Vec3 p, want;
    TriangleFeature feature;
  } cases[] = {
      {{0.2, 0.2, 1.0}, {0.2, 0.2, 0.0}, TriangleFeature::face},      // above the face: straight down
      {{0.5, -1.0, 0.3}, {0.5, 0.0, 0.0}, TriangleFeature::edge_ab},  // beside ab: its foot on ab
      {{1.0, 1.0, -0.2}, {0.5, 0.5, 0.0}, TriangleFeature::edge_bc},  // beyond bc: the midpoint
      {{-1.0, 0.5, 0.0}, {0.0, 0.5, 0.0}, TriangleFeature::edge_ca},
      {{-1.0, -1.0, 0.5}, a, TriangleFeature::vertex_a},
      {{2.0, -1.0, 0.0}, b, TriangleFeature::vertex_b},
      {{-0.5, 3.0, 0.0}, c, TriangleFeature::vertex_c},
  };
  for (const Case& k : cases) {
    const TrianglePoint t = closest_on_triangle(k.p, a, b, c);
    expect_vec(t.point, k.want, 1e-15);
    EXPECT_EQ(t.feature, k.feature) << k.p.x << " " << k.p.y << " " << k.p.z;
  }
}

// A tetrahedron with its facets wound counter-clockwise seen from outside.
const Vec3 kTet[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const int kFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

Vec3 facet_normal(int f) {
  const Vec3 n = cross(kTet[kFaces[f][1]] - kTet[kFaces[f][0]], kTet[kFaces[f][2]] - kTet[kFaces[f][0]]);
  return n * (1.0 / norm(n));
}

std::string ascii_tet(double nan_at = -1, bool flip = false) {
  std::string s = "solid tet\n";
  for (int f = 0; f < 4; ++f) {
    const Vec3 n = facet_normal(f) * (flip && f == 2 ? -1.0 : 1.0);
    s += "facet normal " + std::to_string(n.x) + " " + std::to_string(n.y) + " " + std::to_string(n.z) + "\nouter loop\n";
    for (int v = 0; v < 3; ++v) {
      const Vec3& p = kTet[kFaces[f][v]];
      s += "vertex " + (nan_at == f && v == 1 ? std::string("nan") : std::to_string(p.x)) + " " + std::to_string(p.y) + " " +
           std::to_string(p.z) + "\n";
    }
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid tet\n";
}

std::string binary_tet() {
  std::string s(80, ' ');
  const std::uint32_t n = 4;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (int f = 0; f < 4; ++f) {
    const Vec3 nn = facet_normal(f);
    float v[12] = {static_cast<float>(nn.x), static_cast<float>(nn.y), static_cast<float>(nn.z)};
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = kTet[kFaces[f][k]];
      v[3 + 3 * k] = static_cast<float>(p.x), v[4 + 3 * k] = static_cast<float>(p.y), v[5 + 3 * k] = static_cast<float>(p.z);
    }
    s.append(reinterpret_cast<const char*>(v), sizeof v);
    s.append(2, '\0');
  }
  return s;
}

TEST(Stl, BinaryAndAsciiGiveTheSameFacets) {
  const StlMesh a = parse_stl(ascii_tet(), "tet.stl", 0.01);
  const StlMesh b = parse_stl(binary_tet(), "tet.stl", 0.01);
  ASSERT_EQ(a.facets.size(), 4u);
  ASSERT_EQ(b.facets.size(), 4u);
  for (int f = 0; f < 4; ++f) {
    for (int v = 0; v < 3; ++v) {
      expect_vec(a.facets[f][v], kTet[kFaces[f][v]] * 0.01, 1e-15);
      expect_vec(b.facets[f][v], kTet[kFaces[f][v]] * 0.01, 1e-15);
    }
  }
}

void expect_refused(const std::string& bytes, const std::string& says) {
  try {
    parse_stl(bytes, "part.stl");
    ADD_FAILURE() << "accepted; expected: " << says;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("part.stl"), std::string::npos) << what;
    EXPECT_NE(what.find(says), std::string::npos) << what;
  }
}

TEST(Stl, BadFilesAreRefusedNamingTheFacet) {
  const std::string bin = binary_tet();
  expect_refused(bin.substr(0, bin.size() - 20), "truncated");
  const std::string ascii = ascii_tet();
  expect_refused(ascii.substr(0, ascii.find("endloop", ascii.find("facet", 200))), "truncated");
  expect_refused(ascii_tet(1), "facet 2");
  expect_refused(ascii_tet(-1, true), "facet 3: its normal points against");
  std::string flat = ascii_tet();
  // Facet 4's three vertices on one line: (1,0,0), (0,1,0) -> (0.5,0.5,0), (0,0,1) -> (0,0,0)... made collinear.
  const std::string last = "vertex 0.000000 0.000000 1.000000\nendloop\nendfacet\nendsolid";
  flat.replace(flat.rfind(last), last.size(), "vertex 2.000000 -1.000000 0.000000\nendloop\nendfacet\nendsolid");
  expect_refused(flat, "facet 4: zero area");
  expect_refused("solid empty\nendsolid empty\n", "at least one facet");
  expect_refused("garbage", "neither a binary STL file");
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

// A box of 12 facets against the analytic plate of the same size (geometry/body.hpp): the same
// signed distance, outward normal and closest point, outside (faces, edges, corners) and
// inside, at points on a grid around and through it.
std::vector<std::array<Vec3, 3>> box_facets(const Vec3& h) {
  const Vec3 c[8] = {{-h.x, -h.y, -h.z}, {h.x, -h.y, -h.z}, {h.x, h.y, -h.z}, {-h.x, h.y, -h.z},
                     {-h.x, -h.y, h.z},  {h.x, -h.y, h.z},  {h.x, h.y, h.z},  {-h.x, h.y, h.z}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};  // outward
  std::vector<std::array<Vec3, 3>> f;
  for (const auto& q : quads) {
    f.push_back({c[q[0]], c[q[1]], c[q[2]]});
    f.push_back({c[q[0]], c[q[2]], c[q[3]]});
  }
  return f;
}

TEST(TriangleMesh, BoxAgreesWithTheAnalyticBox) {
  const Vec3 h{0.01, 0.006, 0.002};
  const TriangleMesh mesh(box_facets(h));
  EXPECT_EQ(mesh.vertices().size(), 8u);
  const Body box = Body::plate({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, h * 2.0);
  int inside = 0, checked = 0;
  for (double x = -0.0137; x <= 0.014; x += 0.0023) {
    for (double y = -0.0091; y <= 0.0091; y += 0.0017) {
      for (double z = -0.0049; z <= 0.005; z += 0.0011) {
        const Vec3 p{x, y, z};
        const SurfacePoint m = mesh.closest(p), a = box.closest(p);
        EXPECT_NEAR(m.distance, a.distance, 1e-15) << x << " " << y << " " << z;
        expect_vec(m.point, a.point, 1e-15);
        expect_vec(m.normal, a.normal, 1e-12);
        inside += a.distance < 0.0;
        ++checked;
      }
    }
  }
  EXPECT_GT(inside, 20);
  EXPECT_GT(checked, 1000);
}

}  // namespace
}  // namespace intrude
