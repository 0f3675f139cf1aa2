// avateer/blendshapes/topology.h — the connectivity of a triangle mesh (one-rings, boundary loops,
// vertex normals), and the image direction along which an Active Shape Model samples the
// intensity profile of each vertex.
//
// A MeshTopology is built once per template (the connectivity of a FaceTemplate never changes:
// blendshapes, offsets and poses move vertices, not edges) and then read by the ASM trainer and
// search, the fitter and the symmetry check. It is a plain value; it holds no OpenMesh type
// (OpenMesh builds the half-edge structure inside build_topology and is gone when it returns).
//
// Conventions (tests: tests/blendshapes/topology_test.cpp):
// - Template space: right-handed, +X the viewer's right (the face's own left), +Y up, +Z out of
//   the face toward the viewer.
// - Triangles are counter-clockwise seen from outside (from +Z for the front of a face), so the
//   outward normal of triangle (a, b, c) is (b - a) x (c - a).
// - Image: x right, y DOWN, pixels, 0-based pixel centres (projection.h).
//
//   MeshTopology topo = build_topology(t.neutral, t.triangles).value();   // once per template
//   Eigen::MatrixX3d shape = evaluate_shape(t, weights).value();            // face_template.h
//   Eigen::MatrixX2d px = project(shape, pose, camera).pixels;               // projection.h
//   Eigen::MatrixX2d n2 = image_normal_directions(topo, shape, pose, camera);
//   Eigen::MatrixX2d dirs = profile_directions(topo, px, n2);               // N x 2 unit vectors
//
// Thread safety: values and pure functions; concurrent calls are safe.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"

namespace avateer::face {

// The two neighbours of a boundary vertex along its boundary loop.
struct BoundaryNeighbours {
  int previous = 0;
  int next = 0;
  bool operator==(const BoundaryNeighbours&) const = default;
};

// The connectivity of an oriented 2-manifold triangle mesh (with or without boundary) over N
// vertices and F triangles. Every index is a 0-based vertex index.
struct MeshTopology {
  int vertex_count = 0;        // N
  Eigen::MatrixX3i triangles;  // F x 3, exactly as given to build_topology
  // N x 3 unit outward normals of the vertices given to build_topology: the area-weighted mean of
  // the normals of the triangles around each vertex (the sum of (b - a) x (c - a) over them,
  // normalised). A zero row for a vertex in no triangle, or whose triangle normals cancel out.
  Eigen::MatrixX3d normals;
  // neighbours[v]: the one-ring of v, each neighbour once, in COUNTER-CLOCKWISE order seen from
  // outside (around the outward normal). An interior vertex's ring is a cycle listed from its
  // smallest vertex index. A boundary vertex's ring is open: it starts at boundary->next and ends
  // at boundary->previous, passing through the surface. Empty for a vertex in no triangle.
  std::vector<std::vector<int>> neighbours;
  // Each boundary loop as an ordered vertex list, in the direction of the triangles' own edges
  // (consecutive vertices a, b are an edge a -> b of a triangle; walking along the loop seen from
  // outside, the surface lies on the left, so a disc's rim runs counter-clockwise). Each loop
  // starts at its smallest vertex index; loops are sorted by that index. Closed meshes have none.
  std::vector<std::vector<int>> boundary_loops;
  // boundary[v]: v's neighbours along its loop, or nullopt for an interior or isolated vertex.
  // (A manifold vertex lies on at most one loop.)
  std::vector<std::optional<BoundaryNeighbours>> boundary;

  bool is_boundary(int v) const { return boundary[static_cast<std::size_t>(v)].has_value(); }
  bool operator==(const MeshTopology& o) const;
};

// Builds the topology of an N x 3 vertex array (template units) and F x 3 counter-clockwise
// triangles. Vertices in no triangle are allowed (isolated: no neighbours, zero normal).
// Fails (kInvalid, source "mesh topology") when the input is not an oriented 2-manifold, naming the
// triangle and the vertices involved:
// - field "vertices": a non-finite coordinate;
// - field "triangles[t]": an index outside 0..N-1, a triangle that repeats a vertex, a directed
//   edge a -> b used by two triangles (a duplicated triangle, an edge shared by more than two
//   triangles, or two neighbours wound in opposite directions);
// - field "vertices[v]": a non-manifold vertex whose triangles form two or more separate fans (a
//   "bow-tie", e.g. two cones touching at their tips).
// N = 0 with F = 0 gives an empty topology.
Result<MeshTopology> build_topology(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles);

// Neighbour lists of any triangle soup, manifold or not: adjacency[v] holds every vertex sharing a
// triangle edge with v, each once, sorted ascending. Triangles must index 0..vertex_count-1 and
// may repeat a vertex (a repeated corner adds no self-neighbour). Used where non-manifold input
// must still be read (compute_symmetry in symmetry.h). Aborts on an index out of range (a
// programmer error: validate first).
std::vector<std::vector<int>> vertex_adjacency(int vertex_count, const Eigen::MatrixX3i& triangles);

// The area-weighted unit normals (as MeshTopology::normals) of another shape over the same
// connectivity, e.g. the neutral mesh with blendshapes applied. `vertices`: N x 3, the topology's
// N (aborts otherwise: a programmer error).
Eigen::MatrixX3d vertex_normals(const MeshTopology& topology, const Eigen::MatrixX3d& vertices);

// The image-plane direction of each vertex normal of `vertices` (N x 3 template points, the same
// connectivity) posed by `pose` and seen by `camera`: the direction in which the projection of
// p + h n moves for a small h > 0, in image axes (x right, y down). With c the camera-space point
// and m = R n the camera-space normal:
//   pinhole:          ( m.x + m.z c.x / (-c.z),  -(m.y + m.z c.y / (-c.z)) )
//   weak perspective: ( m.x, -m.y )
// N x 2, NOT normalised: the length is the in-plane part of the unit normal (about the sine of
// the angle between the normal and the line of sight; 0 for a normal along it, or a zero normal).
// A pinhole point at or behind the camera plane uses |c.z| (finite, meaningless).
Eigen::MatrixX2d image_normal_directions(const MeshTopology& topology, const Eigen::MatrixX3d& vertices, const schema::Pose& pose,
                                         const schema::Camera& camera);

struct ProfileOptions {
  // An image normal shorter than this (see image_normal_directions: the normal is within about
  // asin(0.05) = 3 degrees of the line of sight) gives no reliable direction; the fallback is used.
  double min_image_normal = 0.05;
};

// For each vertex, the unit image direction (x right, y down) along which an Active Shape Model
// samples its intensity profile: the direction across the edge the landmark should sit on, as in
// Cootes et al. (profiles normal to the shape boundary; stasm takes the normal to the line through
// the previous and next landmarks). The direction points off the surface: outward across a
// boundary or the silhouette, along the normal's image direction elsewhere.
// Rules, in order (p is the vertex's projection, ring its projected one-ring neighbours):
// 1. Boundary vertex (on a boundary loop): the normal to the projected loop at p, i.e. the
//    perpendicular of p[next] - p[previous]; when that is zero, of the longer of p[next] - p and
//    p - p[previous]. Oriented away from the centroid of the ring (off the surface). When every
//    candidate tangent is zero, rule 3 applies.
// 2. Silhouette vertex (an interior vertex on exactly two outline edges of the projection: edges
//    whose two triangles have opposite signed areas in the image, one facing the camera and one
//    facing away): the perpendicular of p[w2] - p[w1] for its outline neighbours w1, w2, oriented
//    away from the ring's centroid. With one or more than two outline edges: p minus the ring's
//    centroid, when not zero.
// 3. Any other vertex: image_normals[v] normalised, when `image_normals` is given (N x 2) and
//    |image_normals[v]| >= options.min_image_normal.
// 4. Fallback: p minus the centroid of all N projected vertices (radially outward from the middle
//    of the shape); when that is zero, (1, 0).
// "Zero" means shorter than 1e-12 times max(1 px, the larger side of the projection's bounding
// box). Where an orientation test is exactly zero (a ring symmetric about the tangent), the
// perpendicular (t.y, -t.x) of the tangent t is kept as it is.
// `projected`: N x 2 pixels (project(shape, pose, camera).pixels); `image_normals`: empty or N x 2
// from image_normal_directions. Aborts when a size differs from the topology's N (a programmer
// error). Returns N x 2 unit rows.
Eigen::MatrixX2d profile_directions(const MeshTopology& topology, const Eigen::MatrixX2d& projected,
                                    const Eigen::MatrixX2d& image_normals = Eigen::MatrixX2d(), const ProfileOptions& options = {});

}  // namespace avateer::face
