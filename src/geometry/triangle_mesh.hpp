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
      Vec3 centre = (a + b + c) * (1.0 / 3.0);
      bound_centre_.push_back(centre);
      bound_radius_.push_back(std::max({norm(a - centre), norm(b - centre), norm(c - centre)}));
    }
    for (Vec3& n : vertex_normal_) n = unit(n);
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3& v : vertices_) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    sphere_centre_ = (lo + hi) * 0.5;
    for (const Vec3& v : vertices_) sphere_radius_ = std::max(sphere_radius_, norm(v - sphere_centre_));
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
  SurfacePoint closest(const Vec3& p) const {
    // Farther from the mesh's bounding sphere than its own radius: that gap is a lower bound on
    // the distance, far beyond any grain's reach (io refuses meshes smaller than a grain).
    const Vec3 off = p - sphere_centre_;
    const double gap = norm(off) - sphere_radius_;
    if (gap > sphere_radius_) return {gap, off * (1.0 / norm(off)), sphere_centre_ + off * (sphere_radius_ / norm(off))};
    double best2 = INFINITY;
    std::size_t best = 0;
    TrianglePoint at{};
    for (std::size_t k = 0; k < triangles_.size(); ++k) {
      const double reach = norm(p - bound_centre_[k]) - bound_radius_[k];  // no point of it is nearer
      if (reach > 0.0 && reach * reach >= best2) continue;
      const auto& t = triangles_[k];
      const TrianglePoint q = closest_on_triangle(p, vertices_[t[0]], vertices_[t[1]], vertices_[t[2]]);
      const double d2 = norm2(p - q.point);
      if (d2 < best2) best2 = d2, best = k, at = q;
    }
    const Vec3 pseudo = pseudo_normal(best, at.feature);
    const Vec3 away = p - at.point;
    const double d = std::sqrt(best2);
    const bool outside = dot(away, pseudo) >= 0.0;
    const Vec3 normal = d > 0.0 ? away * ((outside ? 1.0 : -1.0) / d) : pseudo;
    return {outside ? d : -d, normal, at.point};
  }

 private:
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
  std::vector<Vec3> face_normal_, vertex_normal_, bound_centre_;
  std::vector<double> bound_radius_;
  Vec3 sphere_centre_;
  double sphere_radius_ = 0.0;
  std::vector<std::array<Vec3, 3>> edge_normal_;
};

}  // namespace intrude
