#pragma once
// A closed triangle mesh in a body's own frame, for a mesh intruder: the signed distance of a
// point to it, the closest surface point and the outward normal there, as the analytic shapes
// answer (geometry/body.hpp). One closest point over the whole mesh, so a grain near the line
// where two facets meet has one contact, not one per facet (DEM-Engine issue 73). The side is
// told by the angle-weighted pseudo-normal of the closest feature (Baerentzen & Aanaes, IEEE
// TVCG 11, 2005): a face's own normal, an edge's the sum of its two faces', a vertex's the sum
// of its faces' weighted by their angles there; the sign is exact for a closed, consistently
// wound mesh. Vertices are merged where their coordinates are equal (STL repeats them).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "geometry/surface_point.hpp"
#include "geometry/triangle.hpp"

namespace intrude {

class TriangleMesh {
 public:
  // Facets wound counter-clockwise seen from outside (io/stl_reader checks the winding against
  // the file's normals).
  explicit TriangleMesh(const std::vector<std::array<Vec3, 3>>& facets) {
    std::map<std::tuple<double, double, double>, std::uint32_t> index;
    for (const auto& f : facets) {
      std::array<std::uint32_t, 3> t{};
      for (int k = 0; k < 3; ++k) {
        const auto key = std::make_tuple(f[k].x, f[k].y, f[k].z);
        const auto [it, fresh] = index.try_emplace(key, static_cast<std::uint32_t>(vertices_.size()));
        if (fresh) vertices_.push_back(f[k]);
        t[k] = it->second;
      }
      triangles_.push_back(t);
    }
    vertex_normal_.assign(vertices_.size(), Vec3{});
    std::map<std::pair<std::uint32_t, std::uint32_t>, Vec3> edge_sum;
    for (const auto& t : triangles_) {
      const Vec3 a = vertices_[t[0]], b = vertices_[t[1]], c = vertices_[t[2]];
      const Vec3 n = unit(cross(b - a, c - a));
      face_normal_.push_back(n);
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = vertices_[t[k]];
        const Vec3 e1 = unit(vertices_[t[(k + 1) % 3]] - p), e2 = unit(vertices_[t[(k + 2) % 3]] - p);
        vertex_normal_[t[k]] += n * std::acos(std::clamp(dot(e1, e2), -1.0, 1.0));
        edge_sum[edge_key(t[k], t[(k + 1) % 3])] += n;
      }
    }
    for (Vec3& n : vertex_normal_) n = unit(n);
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3& v : vertices_) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    sphere_centre_ = (lo + hi) * 0.5;
    for (const Vec3& v : vertices_) sphere_radius_ = std::max(sphere_radius_, norm(v - sphere_centre_));
    order_.resize(triangles_.size());
    for (std::uint32_t k = 0; k < order_.size(); ++k) order_[k] = k;
    nodes_.reserve(2 * triangles_.size());
    nodes_.push_back({});
    build(0, 0, static_cast<std::uint32_t>(triangles_.size()), 0);
    for (const auto& t : triangles_) {
      edge_normal_.push_back({unit(edge_sum[edge_key(t[0], t[1])]), unit(edge_sum[edge_key(t[1], t[2])]),
                              unit(edge_sum[edge_key(t[2], t[0])])});
    }
  }

  const std::vector<Vec3>& vertices() const { return vertices_; }
  // The farthest vertex from the frame's origin (a turning mesh's reach).
  double reach_m() const {
    double r = 0.0;
    for (const Vec3& v : vertices_) r = std::max(r, norm(v));
    return r;
  }
  const std::vector<std::array<std::uint32_t, 3>>& triangles() const { return triangles_; }

  // In the mesh's own frame: distance positive outside, the normal outward (towards the point
  // when it is outside), the closest surface point.
  // The facet a point nearest to (the lowest of equally near ones): a contact's facet.
  std::size_t closest_facet(const Vec3& p) const { return nearest(p).facet; }

  SurfacePoint closest(const Vec3& p) const {
    // Farther from the mesh's bounding sphere than its own radius: that gap is a lower bound on
    // the distance, far beyond any grain's reach (io refuses meshes smaller than a grain).
    const Vec3 off = p - sphere_centre_;
    const double gap = norm(off) - sphere_radius_;
    if (gap > sphere_radius_) return {gap, off * (1.0 / norm(off)), sphere_centre_ + off * (sphere_radius_ / norm(off))};
    const Nearest n = nearest(p);
    const double best2 = n.distance2;
    const std::size_t best = n.facet;
    const TrianglePoint at = n.at;
    const Vec3 pseudo = pseudo_normal(best, at.feature);
    const Vec3 away = p - at.point;
    const double d = std::sqrt(best2);
    const bool outside = dot(away, pseudo) >= 0.0;
    const Vec3 normal = d > 0.0 ? away * ((outside ? 1.0 : -1.0) / d) : pseudo;
    return {outside ? d : -d, normal, at.point};
  }

 private:
  struct Nearest {
    double distance2;
    std::size_t facet;
    TrianglePoint at;
  };
  Nearest nearest(const Vec3& p) const {
    double best2 = INFINITY;
    std::size_t best = 0;
    TrianglePoint at{};
    // Branch and bound down the tree, the nearer child first; a box farther than the best facet
    // so far is passed over.
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (box_distance2(p, node) > best2) continue;  // not >=: a tie may hold a lower facet
      if (node.count > 0) {
        for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
          const std::size_t k = order_[i];
          const auto& t = triangles_[k];
          const TrianglePoint q = closest_on_triangle(p, vertices_[t[0]], vertices_[t[1]], vertices_[t[2]]);
          const double d2 = norm2(p - q.point);
          if (d2 < best2 || (d2 == best2 && k < best)) best2 = d2, best = k, at = q;  // ties: the lowest facet, as a scan would
        }
        continue;
      }
      const std::uint32_t a = node.first, b = node.first + 1;
      const bool a_first = box_distance2(p, nodes_[a]) <= box_distance2(p, nodes_[b]);
      stack[top++] = a_first ? b : a;
      stack[top++] = a_first ? a : b;
    }
    return {best2, best, at};
  }

  // A bounding-volume tree over the facets: an inner node's children are nodes_[first] and
  // nodes_[first + 1]; a leaf (count > 0) holds order_[first, first + count).
  struct Node {
    Vec3 lo, hi;
    std::uint32_t first = 0, count = 0;
  };
  static constexpr std::uint32_t kLeafFacets = 4;

  void build(std::uint32_t at, std::uint32_t first, std::uint32_t count, int depth) {
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY}, clo = lo, chi = hi;
    auto grow = [](Vec3& l, Vec3& h, const Vec3& v) {
      l = {std::min(l.x, v.x), std::min(l.y, v.y), std::min(l.z, v.z)};
      h = {std::max(h.x, v.x), std::max(h.y, v.y), std::max(h.z, v.z)};
    };
    for (std::uint32_t i = first; i < first + count; ++i) {
      const auto& t = triangles_[order_[i]];
      for (int k = 0; k < 3; ++k) grow(lo, hi, vertices_[t[k]]);
      grow(clo, chi, centroid(order_[i]));
    }
    nodes_[at].lo = lo, nodes_[at].hi = hi;
    if (count <= kLeafFacets || depth >= 60) {
      nodes_[at].first = first, nodes_[at].count = count;
      return;
    }
    // Halves by the facets' centroids along the box's longest side.
    const Vec3 span = chi - clo;
    const int axis = span.x >= span.y && span.x >= span.z ? 0 : (span.y >= span.z ? 1 : 2);
    auto key = [&](std::uint32_t k) {
      const Vec3 c = centroid(k);
      return axis == 0 ? c.x : (axis == 1 ? c.y : c.z);
    };
    const std::uint32_t half = count / 2;
    std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                     [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
    const auto children = static_cast<std::uint32_t>(nodes_.size());
    nodes_.push_back({});
    nodes_.push_back({});
    nodes_[at].first = children, nodes_[at].count = 0;
    build(children, first, half, depth + 1);
    build(children + 1, first + half, count - half, depth + 1);
  }

  Vec3 centroid(std::size_t k) const {
    const auto& t = triangles_[k];
    return (vertices_[t[0]] + vertices_[t[1]] + vertices_[t[2]]) * (1.0 / 3.0);
  }

  static double box_distance2(const Vec3& p, const Node& n) {
    const double dx = std::max({n.lo.x - p.x, 0.0, p.x - n.hi.x});
    const double dy = std::max({n.lo.y - p.y, 0.0, p.y - n.hi.y});
    const double dz = std::max({n.lo.z - p.z, 0.0, p.z - n.hi.z});
    return dx * dx + dy * dy + dz * dz;
  }

  static Vec3 unit(const Vec3& v) {
    const double n = norm(v);
    return n > 0.0 ? v * (1.0 / n) : v;
  }
  static std::pair<std::uint32_t, std::uint32_t> edge_key(std::uint32_t a, std::uint32_t b) { return a < b ? std::pair{a, b} : std::pair{b, a}; }

  Vec3 pseudo_normal(std::size_t k, TriangleFeature f) const {
    const auto& t = triangles_[k];
    switch (f) {
      case TriangleFeature::face: return face_normal_[k];
      case TriangleFeature::edge_ab: return edge_normal_[k][0];
      case TriangleFeature::edge_bc: return edge_normal_[k][1];
      case TriangleFeature::edge_ca: return edge_normal_[k][2];
      case TriangleFeature::vertex_a: return vertex_normal_[t[0]];
      case TriangleFeature::vertex_b: return vertex_normal_[t[1]];
      case TriangleFeature::vertex_c: return vertex_normal_[t[2]];
    }
    return face_normal_[k];
  }

  std::vector<Vec3> vertices_;
  std::vector<std::array<std::uint32_t, 3>> triangles_;
  std::vector<Vec3> face_normal_, vertex_normal_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;
  Vec3 sphere_centre_;
  double sphere_radius_ = 0.0;
  std::vector<std::array<Vec3, 3>> edge_normal_;
};

}  // namespace intrude
