// Mesh topology: manifold checks, OpenMesh half-edges for rings and boundary loops, normals.
#include "avateer/blendshapes/topology.h"
#include "avateer/data_schema/check.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <utility>

namespace avateer::face {
namespace {

constexpr const char* kSource = "mesh topology";

struct TopologyTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
};
using HalfEdgeMesh = OpenMesh::TriMesh_ArrayKernelT<TopologyTraits>;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, kSource, field, what); }

std::string triangle_text(const Eigen::MatrixX3i& t, Eigen::Index k) {
  return "(" + std::to_string(t(k, 0)) + ", " + std::to_string(t(k, 1)) + ", " + std::to_string(t(k, 2)) + ")";
}

// Every check that makes OpenMesh's add_face succeed for every triangle, in any order: corners in
// range and distinct, each directed edge used once, each vertex's triangles one fan.
Status check_manifold(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles) {
  const Eigen::Index n = vertices.rows();
  if (!vertices.allFinite()) {
    for (Eigen::Index v = 0; v < n; ++v) {
      if (!vertices.row(v).allFinite()) return invalid("vertices[" + std::to_string(v) + "]", "non-finite coordinate");
    }
  }
  std::map<std::pair<int, int>, Eigen::Index> directed;  // edge a -> b -> triangle
  for (Eigen::Index k = 0; k < triangles.rows(); ++k) {
    const std::string field = "triangles[" + std::to_string(k) + "]";
    for (int c = 0; c < 3; ++c) {
      const int v = triangles(k, c);
      if (v < 0 || v >= n) {
        return invalid(field, triangle_text(triangles, k) + ": vertex index " + std::to_string(v) + " outside 0.." + std::to_string(n - 1));
      }
    }
    if (triangles(k, 0) == triangles(k, 1) || triangles(k, 1) == triangles(k, 2) || triangles(k, 0) == triangles(k, 2)) {
      return invalid(field, triangle_text(triangles, k) + " repeats a vertex");
    }
    for (int c = 0; c < 3; ++c) {
      const std::pair<int, int> e{triangles(k, c), triangles(k, (c + 1) % 3)};
      const auto [it, inserted] = directed.emplace(e, k);
      if (!inserted) {
        return invalid(field, triangle_text(triangles, k) + " and triangles[" + std::to_string(it->second) + "] " +
                                  triangle_text(triangles, it->second) + " both use the directed edge " + std::to_string(e.first) + " -> " +
                                  std::to_string(e.second) +
                                  ": a duplicated triangle, an edge of more than two triangles, or opposite windings"
                                  " (expected an oriented 2-manifold)");
      }
    }
  }
  // Around vertex v, triangle (v, b, c) is the wedge b -> c. Unique directed edges make the wedges
  // disjoint chains and cycles; a manifold vertex has exactly one.
  std::vector<std::vector<std::pair<int, int>>> wedges(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < triangles.rows(); ++k) {
    for (int c = 0; c < 3; ++c) {
      wedges[static_cast<std::size_t>(triangles(k, c))].emplace_back(triangles(k, (c + 1) % 3), triangles(k, (c + 2) % 3));
    }
  }
  for (Eigen::Index v = 0; v < n; ++v) {
    const auto& w = wedges[static_cast<std::size_t>(v)];
    if (w.size() < 2) continue;
    std::map<int, int> next;  // b -> c
    for (const auto& [b, c] : w) next[b] = c;
    std::map<int, bool> is_end;
    for (const auto& [b, c] : w) is_end[c] = true;
    // Walk one component from a chain start (or any wedge for a cycle) and count the wedges it covers.
    int start = w.front().first;
    for (const auto& [b, c] : w) {
      if (!is_end.count(b)) {
        start = b;
        break;
      }
    }
    std::size_t covered = 0;
    int at = start;
    while (covered < w.size()) {
      const auto it = next.find(at);
      if (it == next.end()) break;
      ++covered;
      at = it->second;
      if (at == start) break;
    }
    if (covered != w.size()) {
      return invalid("vertices[" + std::to_string(v) + "]",
                     "non-manifold vertex: its " + std::to_string(w.size()) + " triangles form separate fans (a bow-tie); expected one fan");
    }
  }
  return Ok{};
}

Eigen::Vector3d triangle_area_normal(const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& t, Eigen::Index k) {
  const Eigen::Vector3d a = v.row(t(k, 0)), b = v.row(t(k, 1)), c = v.row(t(k, 2));
  return (b - a).cross(c - a);
}

Eigen::MatrixX3d normals_of(int n, const Eigen::MatrixX3i& triangles, const Eigen::MatrixX3d& vertices) {
  Eigen::MatrixX3d sum = Eigen::MatrixX3d::Zero(n, 3);
  for (Eigen::Index k = 0; k < triangles.rows(); ++k) {
    const Eigen::RowVector3d an = triangle_area_normal(vertices, triangles, k).transpose();
    for (int c = 0; c < 3; ++c) sum.row(triangles(k, c)) += an;
  }
  for (int v = 0; v < n; ++v) {
    const double len = sum.row(v).norm();
    if (len > 0 && std::isfinite(len)) {
      sum.row(v) /= len;
    } else {
      sum.row(v).setZero();
    }
  }
  return sum;
}

// Rotates a cyclic list so that its smallest element comes first.
void start_at_smallest(std::vector<int>& ring) {
  if (ring.empty()) return;
  std::rotate(ring.begin(), std::min_element(ring.begin(), ring.end()), ring.end());
}

}  // namespace

bool MeshTopology::operator==(const MeshTopology& o) const {
  return vertex_count == o.vertex_count && triangles.rows() == o.triangles.rows() && triangles == o.triangles && normals.rows() == o.normals.rows() &&
         normals == o.normals && neighbours == o.neighbours && boundary_loops == o.boundary_loops && boundary == o.boundary;
}

Result<MeshTopology> build_topology(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles) {
  if (Status s = check_manifold(vertices, triangles); !s) return s.error();
  const int n = static_cast<int>(vertices.rows());

  HalfEdgeMesh mesh;
  std::vector<HalfEdgeMesh::VertexHandle> handles;
  handles.reserve(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) handles.push_back(mesh.add_vertex(HalfEdgeMesh::Point(vertices(v, 0), vertices(v, 1), vertices(v, 2))));
  for (Eigen::Index k = 0; k < triangles.rows(); ++k) {
    const HalfEdgeMesh::FaceHandle f =
        mesh.add_face(handles[static_cast<std::size_t>(triangles(k, 0))], handles[static_cast<std::size_t>(triangles(k, 1))],
                      handles[static_cast<std::size_t>(triangles(k, 2))]);
    if (!f.is_valid()) {
      // Not expected after check_manifold; reported rather than trusted.
      return invalid("triangles[" + std::to_string(k) + "]", triangle_text(triangles, k) + ": OpenMesh refused the triangle");
    }
  }

  MeshTopology out;
  out.vertex_count = n;
  out.triangles = triangles;
  out.normals = normals_of(n, triangles, vertices);
  out.neighbours.resize(static_cast<std::size_t>(n));
  out.boundary.resize(static_cast<std::size_t>(n));

  for (int v = 0; v < n; ++v) {
    const HalfEdgeMesh::VertexHandle vh = handles[static_cast<std::size_t>(v)];
    if (mesh.is_isolated(vh)) continue;
    // Start at the outgoing boundary half-edge when there is one (v -> previous along the loop: a
    // boundary half-edge runs against the triangles' edges), so that rotating counter-clockwise
    // gives next, ..., previous.
    HalfEdgeMesh::HalfedgeHandle start = mesh.halfedge_handle(vh);
    for (auto it = mesh.voh_iter(vh); it.is_valid(); ++it) {
      if (mesh.is_boundary(*it)) {
        start = *it;
        break;
      }
    }
    const bool on_boundary = mesh.is_boundary(start);
    std::vector<int>& ring = out.neighbours[static_cast<std::size_t>(v)];
    HalfEdgeMesh::HalfedgeHandle h = start;
    do {
      h = mesh.ccw_rotated_halfedge_handle(h);
      ring.push_back(mesh.to_vertex_handle(h).idx());
    } while (h != start && ring.size() <= static_cast<std::size_t>(n));
    if (on_boundary) {
      out.boundary[static_cast<std::size_t>(v)] = BoundaryNeighbours{ring.back(), ring.front()};
    } else {
      start_at_smallest(ring);
    }
  }

  // Boundary loops: follow the boundary half-edges, then reverse to the triangles' direction.
  std::vector<bool> seen(mesh.n_halfedges(), false);
  for (const auto h0 : mesh.halfedges()) {
    if (!mesh.is_boundary(h0) || seen[static_cast<std::size_t>(h0.idx())]) continue;
    std::vector<int> loop;
    HalfEdgeMesh::HalfedgeHandle h = h0;
    do {
      seen[static_cast<std::size_t>(h.idx())] = true;
      loop.push_back(mesh.from_vertex_handle(h).idx());
      h = mesh.next_halfedge_handle(h);
    } while (h != h0 && loop.size() <= mesh.n_halfedges());
    std::reverse(loop.begin(), loop.end());
    start_at_smallest(loop);
    out.boundary_loops.push_back(std::move(loop));
  }
  std::sort(out.boundary_loops.begin(), out.boundary_loops.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) { return a.front() < b.front(); });
  return out;
}

std::vector<std::vector<int>> vertex_adjacency(int vertex_count, const Eigen::MatrixX3i& triangles) {
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(std::max(vertex_count, 0)));
  for (Eigen::Index k = 0; k < triangles.rows(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const int a = triangles(k, c), b = triangles(k, (c + 1) % 3);
      AVATEER_CHECK(a >= 0 && a < vertex_count && b >= 0 && b < vertex_count)
          << "avateer::face::vertex_adjacency: triangles[" << k << "] " << triangle_text(triangles, k) << " indexes outside 0.." << vertex_count - 1;
      if (a == b) continue;
      adj[static_cast<std::size_t>(a)].push_back(b);
      adj[static_cast<std::size_t>(b)].push_back(a);
    }
  }
  for (auto& list : adj) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return adj;
}

Eigen::MatrixX3d vertex_normals(const MeshTopology& topology, const Eigen::MatrixX3d& vertices) {
  AVATEER_CHECK(vertices.rows() == topology.vertex_count)
      << "avateer::face::vertex_normals: vertices has " << vertices.rows() << " rows, the topology has " << topology.vertex_count << " vertices";
  return normals_of(topology.vertex_count, topology.triangles, vertices);
}

Eigen::MatrixX2d image_normal_directions(const MeshTopology& topology, const Eigen::MatrixX3d& vertices, const schema::Pose& pose,
                                         const schema::Camera& camera) {
  AVATEER_CHECK(vertices.rows() == topology.vertex_count) << "avateer::face::image_normal_directions: vertices has " << vertices.rows()
                                                          << " rows, the topology has " << topology.vertex_count << " vertices";
  const Eigen::MatrixX3d normals = vertex_normals(topology, vertices);
  const Eigen::Matrix3d r = pose.rotation.normalized().toRotationMatrix();
  Eigen::MatrixX2d out(topology.vertex_count, 2);
  for (int v = 0; v < topology.vertex_count; ++v) {
    const Eigen::Vector3d m = r * normals.row(v).transpose();
    if (camera.model == schema::CameraModel::kWeakPerspective) {
      out.row(v) << m.x(), -m.y();
      continue;
    }
    const Eigen::Vector3d c = pose.scale * (r * vertices.row(v).transpose()) + pose.translation;
    const double depth = std::max(std::abs(c.z()), 1e-12);
    out.row(v) << m.x() + m.z() * c.x() / depth, -(m.y() + m.z() * c.y() / depth);
  }
  return out;
}

}  // namespace avateer::face
