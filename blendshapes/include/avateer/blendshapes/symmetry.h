// avateer/blendshapes/symmetry.h — the left-right mirror plane of a mesh and the map that pairs
// each vertex with its mirror image (the manifest's `symmetry`, and what flip.h flips through).
//
// compute_symmetry finds the plane of ANY mesh, not only x = 0 (a symmetric template in canonical
// position has its plane at x = 0: +X is the viewer's right, the face's own left, +Y up, +Z toward
// the viewer). It is an ICP for reflections:
// 1. Initial planes through the centroid, normal to each principal axis of the vertices (PCA) and
//    to +X; where two principal variances are within 5% of each other (their axes are then
//    arbitrary) also every 10 degrees in their plane, and where all three are, 64 directions over
//    the half sphere. Directions along which the mesh is flat (extent below 1e-6 of its bounding
//    box diagonal) are skipped: a flat mesh is trivially "symmetric" about its own plane.
// 2. From each: reflect every vertex, match it with the nearest vertex (a k-d tree), keep the
//    matches within max(2.5 x their median distance, the tolerance), and re-fit the plane to them
//    in closed form (below); repeat until the plane stops moving (at most 100 times). The plane
//    that matches the most vertices within the tolerance wins, then the smaller RMS distance when
//    the two differ by more than 1e-5 of the width (below that they are rounding noise, e.g. of
//    float32 glTF positions), then the normal closer to +X. A mesh symmetric about two planes
//    (RobotExpressive's Head_2 part is, left-right and top-bottom) thus gets the one nearer +X.
// 3. Pairing: every vertex j within the tolerance of the reflection of i is a candidate for i.
//    With check_topology, a candidate "passes" when more than half of i's neighbours have a
//    candidate among j's neighbours; i chooses the passing candidate nearest to its reflection
//    (candidates within 1% of the tolerance of each other count as equally near, and the
//    one-ring score then decides: this separates coincident vertices such as the two sides of a
//    UV seam). Without check_topology, the nearest candidate (ties: smaller index). Only mutual
//    choices are kept (i chooses j and j chooses i; i == j is a midline vertex).
// 4. With check_topology, a kept pair (i, j) is accepted only if the mirrored one-ring of i maps
//    onto the one-ring of j: more than half of i's neighbours a have map[a] among j's neighbours,
//    and the same from j to i. A vertex in no triangle has no one-ring: it pairs by distance
//    alone, with itself or another such vertex.
// 5. The plane is re-fitted to the accepted pairs and steps 3-4 repeat (at most 5 times) until the
//    map stops changing. The map is an involution: map[map[i]] == i.
//
// The closed-form fit: for pairs (p_k, q_k) taken both ways round, with centroid m, the reflection
// x -> x - 2 (n.x - d) n that best maps p_k to q_k in least squares has n = the eigenvector of the
// smallest eigenvalue of sum_k (p_k - m)(q_k - m)^T + (q_k - m)(p_k - m)^T, and d = n.m.
//
//   Result<SymmetryResult> s = compute_symmetry(t.neutral, t.triangles);
//   if (!s) return s.error();
//   if (s->paired_ratio < 0.99) warn(s->unmatched);
//   manifest.symmetry = s->map;
//
// Cost: O(N log N) per ICP step; a few milliseconds for the 468-vertex MediaPipe face.
// Thread safety: a pure function; concurrent calls are safe.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::face {

struct SymmetryOptions {
  // Fraction of the face width (the mesh's extent along the plane normal) within which a mirrored
  // vertex must land on its partner. In (0, 1].
  double match_tolerance = 0.01;
  // Accept a pair only when the one-rings agree (steps 3-4 above); off: distance and mutuality only.
  bool check_topology = true;
};

struct SymmetryResult {
  // The mirror plane n.p = d: n a unit normal whose largest-magnitude component is positive (so a
  // face in canonical position gets n = (1, 0, 0)), d in the mesh's units.
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitX();
  double plane_offset = 0;
  // N entries: map[i] is the partner of vertex i, i itself on the midline, nullopt when none.
  std::vector<std::optional<int>> map;
  std::vector<int> unmatched;  // the vertices whose map entry is nullopt, ascending
  double paired_ratio = 0;     // share of vertices with a partner (midline self-pairs count), 0..1
  // RMS over paired vertices of |reflect(p_i) - p_map[i]|, as a fraction of the face width (the
  // extent of the vertices along plane_normal). 0 when nothing is paired.
  double residual = 0;
};

// The mirror plane of an N x 3 vertex array (any units, any position) and its vertex pairing.
// `triangles`: F x 3 vertex indices (any orientation; non-manifold meshes and triangle soups are
// accepted: only neighbour sets are used, see vertex_adjacency in topology.h); may be empty, and
// then every vertex pairs by distance alone.
// Fails (kInvalid, source "symmetry") on: fewer than 2 vertices ("vertices"), a non-finite
// coordinate ("vertices[i]"), an index outside 0..N-1 ("triangles[t]"), match_tolerance not in
// (0, 1] ("options.match_tolerance"), or vertices that are flat in every direction (all
// coincident: "vertices"). A mesh without a good plane is not an error: the result says how much
// paired (paired_ratio, residual) and what did not (unmatched).
Result<SymmetryResult> compute_symmetry(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles, const SymmetryOptions& options = {});

}  // namespace avateer::face
