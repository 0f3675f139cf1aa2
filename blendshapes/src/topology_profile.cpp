// profile_directions: the ASM profile direction of every vertex (topology.h gives the rules).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <utility>

#include "avateer/blendshapes/topology.h"
#include "avateer/data_schema/check.h"

namespace avateer::face {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The perpendicular (t.y, -t.x), turned to point away from `inside` (the side the surface is on).
Eigen::Vector2d outward_perpendicular(const Eigen::Vector2d& t, const Eigen::Vector2d& p, const Eigen::Vector2d& inside) {
  Eigen::Vector2d n(t.y(), -t.x());
  if (n.dot(inside - p) > 0) n = -n;
  return n.normalized();
}

// Outline neighbours: for each interior edge whose two triangles face opposite ways in the image.
std::vector<std::vector<int>> outline_neighbours(const MeshTopology& topo, const Eigen::MatrixX2d& px) {
  std::vector<double> area(static_cast<std::size_t>(topo.triangles.rows()));
  for (Eigen::Index k = 0; k < topo.triangles.rows(); ++k) {
    const Eigen::Vector2d a = px.row(topo.triangles(k, 0)), b = px.row(topo.triangles(k, 1)), c = px.row(topo.triangles(k, 2));
    area[static_cast<std::size_t>(k)] = cross2(b - a, c - a);
  }
  std::map<std::pair<int, int>, std::vector<Eigen::Index>> edge_triangles;
  for (Eigen::Index k = 0; k < topo.triangles.rows(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const int a = topo.triangles(k, c), b = topo.triangles(k, (c + 1) % 3);
      edge_triangles[{std::min(a, b), std::max(a, b)}].push_back(k);
    }
  }
  std::vector<std::vector<int>> out(static_cast<std::size_t>(topo.vertex_count));
  for (const auto& [edge, tris] : edge_triangles) {
    if (tris.size() != 2) continue;
    const double s0 = area[static_cast<std::size_t>(tris[0])], s1 = area[static_cast<std::size_t>(tris[1])];
    if ((s0 > 0 && s1 < 0) || (s0 < 0 && s1 > 0)) {
      out[static_cast<std::size_t>(edge.first)].push_back(edge.second);
      out[static_cast<std::size_t>(edge.second)].push_back(edge.first);
    }
  }
  for (auto& list : out) std::sort(list.begin(), list.end());
  return out;
}

}  // namespace

Eigen::MatrixX2d profile_directions(const MeshTopology& topology, const Eigen::MatrixX2d& projected, const Eigen::MatrixX2d& image_normals,
                                    const ProfileOptions& options) {
  const int n = topology.vertex_count;
  AVATEER_CHECK(projected.rows() == n && (image_normals.rows() == 0 || image_normals.rows() == n))
      << "avateer::face::profile_directions: projected has " << projected.rows() << " rows, image_normals " << image_normals.rows()
      << " (0 allowed), the topology has " << n << " vertices";
  Eigen::MatrixX2d out(n, 2);
  if (n == 0) return out;

  const Eigen::Vector2d lo = projected.colwise().minCoeff().transpose(), hi = projected.colwise().maxCoeff().transpose();
  const double tiny = 1e-12 * std::max(1.0, (hi - lo).maxCoeff());
  const Eigen::Vector2d centroid = projected.colwise().mean().transpose();
  const std::vector<std::vector<int>> outline = outline_neighbours(topology, projected);

  for (int v = 0; v < n; ++v) {
    const Eigen::Vector2d p = projected.row(v).transpose();
    const std::vector<int>& ring = topology.neighbours[static_cast<std::size_t>(v)];
    Eigen::Vector2d ring_centre = p;
    if (!ring.empty()) {
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (int w : ring) sum += projected.row(w).transpose();
      ring_centre = sum / static_cast<double>(ring.size());
    }
    std::optional<Eigen::Vector2d> dir;

    if (const auto& b = topology.boundary[static_cast<std::size_t>(v)]) {  // rule 1
      Eigen::Vector2d t = projected.row(b->next).transpose() - projected.row(b->previous).transpose();
      if (t.norm() <= tiny) {
        const Eigen::Vector2d ahead = projected.row(b->next).transpose() - p, behind = p - projected.row(b->previous).transpose();
        t = ahead.norm() >= behind.norm() ? ahead : behind;
      }
      if (t.norm() > tiny) dir = outward_perpendicular(t, p, ring_centre);
    } else if (const auto& w = outline[static_cast<std::size_t>(v)]; !w.empty()) {  // rule 2
      if (w.size() == 2) {
        const Eigen::Vector2d t = projected.row(w[1]).transpose() - projected.row(w[0]).transpose();
        if (t.norm() > tiny) dir = outward_perpendicular(t, p, ring_centre);
      }
      if (!dir && (p - ring_centre).norm() > tiny) dir = (p - ring_centre).normalized();
    }
    if (!dir && image_normals.rows() == n) {  // rule 3
      const Eigen::Vector2d m = image_normals.row(v).transpose();
      if (m.allFinite() && m.norm() >= options.min_image_normal) dir = m.normalized();
    }
    if (!dir) {  // rule 4
      const Eigen::Vector2d r = p - centroid;
      dir = r.norm() > tiny ? Eigen::Vector2d(r.normalized()) : Eigen::Vector2d(1, 0);
    }
    out.row(v) = dir->transpose();
  }
  return out;
}

}  // namespace avateer::face
