// MeshTopology: one-rings, boundary loops, normals, manifold refusals, and ASM profile directions.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/topology.h"
#include "symmetry_test_meshes.h"

namespace avateer::face {
namespace {

using testmesh::disc;
using testmesh::disc_index;
using testmesh::Mesh;

Eigen::Vector3d row3(const Eigen::MatrixX3d& m, int i) { return m.row(i).transpose(); }

// z of the cross product of (a - v) and (b - v), seen from +Z.
double turn_z(const Eigen::MatrixX3d& m, int v, int a, int b) { return (row3(m, a) - row3(m, v)).cross(row3(m, b) - row3(m, v)).z(); }

TEST(Topology, DiscRingsLoopsAndNormals) {
  const int rings = 3, sectors = 12;
  const Mesh m = disc(rings, sectors);
  const Result<MeshTopology> t = build_topology(m.vertices, m.triangles);
  ASSERT_TRUE(t) << t.error().message();
  EXPECT_EQ(t->vertex_count, m.vertices.rows());
  EXPECT_EQ(t->triangles, m.triangles);
  for (int v = 0; v < t->vertex_count; ++v) {
    EXPECT_NEAR((t->normals.row(v) - Eigen::RowVector3d(0, 0, 1)).norm(), 0, 1e-12) << v;  // faces +Z
  }
  // The centre's ring: the first ring in counter-clockwise order seen from +Z, from index 1.
  std::vector<int> first_ring;
  for (int s = 0; s < sectors; ++s) first_ring.push_back(disc_index(1, s, sectors));
  EXPECT_EQ(t->neighbours[0], first_ring);
  // Every interior ring turns counter-clockwise seen from +Z and starts at its smallest index.
  for (int v = 0; v < t->vertex_count; ++v) {
    const auto& ring = t->neighbours[static_cast<std::size_t>(v)];
    ASSERT_GE(ring.size(), 3u) << v;
    const bool boundary = t->is_boundary(v);
    const std::size_t pairs = boundary ? ring.size() - 1 : ring.size();
    for (std::size_t k = 0; k < pairs; ++k) EXPECT_GT(turn_z(m.vertices, v, ring[k], ring[(k + 1) % ring.size()]), 0) << v;
    if (!boundary) {
      EXPECT_EQ(ring.front(), *std::min_element(ring.begin(), ring.end())) << v;
    }
  }
  // One loop: the outer ring, counter-clockwise seen from +Z (the triangles' own edge direction).
  std::vector<int> rim;
  for (int s = 0; s < sectors; ++s) rim.push_back(disc_index(rings, s, sectors));
  ASSERT_EQ(t->boundary_loops.size(), 1u);
  EXPECT_EQ(t->boundary_loops[0], rim);
  for (int v = 0; v < t->vertex_count; ++v) {
    const bool on_rim = std::find(rim.begin(), rim.end(), v) != rim.end();
    ASSERT_EQ(t->is_boundary(v), on_rim) << v;
    if (!on_rim) continue;
    const int s = v - disc_index(rings, 0, sectors);
    const BoundaryNeighbours b = *t->boundary[static_cast<std::size_t>(v)];
    EXPECT_EQ(b.next, disc_index(rings, s + 1, sectors));
    EXPECT_EQ(b.previous, disc_index(rings, s + sectors - 1, sectors));
    // An open ring: from next, through the surface, to previous.
    EXPECT_EQ(t->neighbours[static_cast<std::size_t>(v)].front(), b.next);
    EXPECT_EQ(t->neighbours[static_cast<std::size_t>(v)].back(), b.previous);
  }
}

TEST(Topology, ReversedWindingFlipsNormalsAndLoops) {
  Mesh m = disc(2, 8);
  m.triangles.col(1).swap(m.triangles.col(2));
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  for (int v = 0; v < t.vertex_count; ++v) EXPECT_NEAR((t.normals.row(v) - Eigen::RowVector3d(0, 0, -1)).norm(), 0, 1e-12);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  const std::vector<int>& loop = t.boundary_loops[0];
  // Now clockwise seen from +Z: counter-clockwise seen from the new outside (-Z).
  EXPECT_EQ(loop.front(), disc_index(2, 0, 8));
  EXPECT_EQ(loop[1], disc_index(2, 7, 8));
}

TEST(Topology, ClosedSphereHasNoLoopsAndOutwardRings) {
  const Mesh m = testmesh::uv_sphere(8, 12);
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  EXPECT_TRUE(t.boundary_loops.empty());
  for (int v = 0; v < t.vertex_count; ++v) {
    const Eigen::Vector3d n = t.normals.row(v).transpose();
    EXPECT_NEAR(n.norm(), 1, 1e-12);
    EXPECT_GT(n.dot(row3(m.vertices, v)), 0.99) << v;  // outward, about radial
    EXPECT_FALSE(t.is_boundary(v));
    const auto& ring = t.neighbours[static_cast<std::size_t>(v)];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Eigen::Vector3d a = row3(m.vertices, ring[k]) - row3(m.vertices, v);
      const Eigen::Vector3d b = row3(m.vertices, ring[(k + 1) % ring.size()]) - row3(m.vertices, v);
      EXPECT_GT(a.cross(b).dot(n), 0) << v;  // counter-clockwise about the outward normal
    }
  }
}

TEST(Topology, NormalsAreAreaWeighted) {
  // Two triangles share edge 0-1. (1,0,0) x (0,2,0) = (0,0,2) and (-1,0,0) x (-1,-1,1) = (0,1,1):
  // the area-weighted normal at vertex 0 is (0,1,3)/sqrt(10) (an unweighted mean would differ).
  Eigen::MatrixX3d v(4, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, -1, 1;
  Eigen::MatrixX3i f(2, 3);
  f << 0, 1, 2, 1, 0, 3;
  const MeshTopology t = build_topology(v, f).value();
  EXPECT_NEAR((t.normals.row(0) - Eigen::RowVector3d(0, 1, 3) / std::sqrt(10.0)).norm(), 0, 1e-15);
  EXPECT_NEAR((t.normals.row(2) - Eigen::RowVector3d(0, 0, 1)).norm(), 0, 1e-15);
  // The same connectivity over another shape: vertex_normals recomputes them. With vertex 3 at
  // (0,-1,-1): (-1,0,0) x (-1,-1,-1) = (0,-1,1), plus (0,0,2): (0,-1,3)/sqrt(10).
  Eigen::MatrixX3d moved = v;
  moved.col(2) *= -1;
  const Eigen::MatrixX3d n2 = vertex_normals(t, moved);
  EXPECT_NEAR((n2.row(0) - Eigen::RowVector3d(0, -1, 3) / std::sqrt(10.0)).norm(), 0, 1e-15);
}

TEST(Topology, IsolatedVertexIsAllowed) {
  Eigen::MatrixX3d v(4, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5;
  Eigen::MatrixX3i f(1, 3);
  f << 0, 1, 2;
  const MeshTopology t = build_topology(v, f).value();
  EXPECT_TRUE(t.neighbours[3].empty());
  EXPECT_EQ(t.normals.row(3), Eigen::RowVector3d::Zero());
  EXPECT_FALSE(t.is_boundary(3));
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.boundary_loops[0], (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(build_topology(Eigen::MatrixX3d(0, 3), Eigen::MatrixX3i(0, 3)));
}

TEST(Topology, TriangleOrderDoesNotMatter) {
  const testmesh::Grid g = testmesh::symmetric_grid(6, 7, true, 5);
  const MeshTopology a = build_topology(g.mesh.vertices, g.mesh.triangles).value();
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<int> order(static_cast<std::size_t>(g.mesh.triangles.rows()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    Eigen::MatrixX3i shuffled(g.mesh.triangles.rows(), 3);
    for (std::size_t k = 0; k < order.size(); ++k) {
      Eigen::RowVector3i tri = g.mesh.triangles.row(order[k]);
      const int rot = static_cast<int>(k % 3);  // rotate corners too: same triangle, same winding
      shuffled.row(static_cast<Eigen::Index>(k)) << tri((0 + rot) % 3), tri((1 + rot) % 3), tri((2 + rot) % 3);
    }
    const Result<MeshTopology> b = build_topology(g.mesh.vertices, shuffled);
    ASSERT_TRUE(b) << b.error().message();
    EXPECT_EQ(b->neighbours, a.neighbours);
    EXPECT_EQ(b->boundary_loops, a.boundary_loops);
    EXPECT_EQ(b->boundary, a.boundary);
    EXPECT_LT((b->normals - a.normals).cwiseAbs().maxCoeff(), 1e-14);
  }
}

Error topology_error(const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& f) {
  const Result<MeshTopology> t = build_topology(v, f);
  EXPECT_FALSE(t);
  return t ? Error(ErrorKind::kIo, "", "", "unexpected success") : t.error();
}

TEST(Topology, RefusesNonManifoldInput) {
  Eigen::MatrixX3d v(6, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, -1, 0, -1, 0, 1;
  Eigen::MatrixX3i f(1, 3);

  f << 0, 1, 7;
  Error e = topology_error(v, f);
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "triangles[0]");
  EXPECT_NE(e.what().find("outside 0..5"), std::string::npos) << e.message();

  f << 0, 1, 1;
  e = topology_error(v, f);
  EXPECT_EQ(e.field(), "triangles[0]");
  EXPECT_NE(e.what().find("repeats a vertex"), std::string::npos);

  Eigen::MatrixX3i two(2, 3);
  two << 0, 1, 2, 1, 2, 0;  // the same triangle twice
  e = topology_error(v, two);
  EXPECT_EQ(e.field(), "triangles[1]");
  EXPECT_NE(e.what().find("directed edge"), std::string::npos) << e.message();

  two << 0, 1, 2, 2, 1, 3;  // neighbours across edge 1-2, consistently wound (1 -> 2, then 2 -> 1)
  EXPECT_TRUE(build_topology(v, two));
  two << 0, 1, 2, 1, 2, 3;  // opposite windings: both use 1 -> 2
  e = topology_error(v, two);
  EXPECT_EQ(e.field(), "triangles[1]");
  EXPECT_NE(e.what().find("1 -> 2"), std::string::npos) << e.message();

  Eigen::MatrixX3i three(3, 3);
  three << 0, 1, 2, 1, 0, 4, 0, 1, 5;  // edge 0-1 in three triangles
  e = topology_error(v, three);
  EXPECT_EQ(e.field(), "triangles[2]");

  // A bow-tie: two triangles touching at vertex 0 only.
  Eigen::MatrixX3d bv(5, 3);
  bv << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  two << 0, 1, 2, 0, 3, 4;
  e = topology_error(bv, two);
  EXPECT_EQ(e.field(), "vertices[0]");
  EXPECT_NE(e.what().find("bow-tie"), std::string::npos) << e.message();

  Eigen::MatrixX3d nan = v;
  nan(2, 1) = std::numeric_limits<double>::quiet_NaN();
  f << 0, 1, 2;
  e = topology_error(nan, f);
  EXPECT_EQ(e.field(), "vertices[2]");
}

TEST(Topology, AdjacencyOfANonManifoldSoup) {
  Eigen::MatrixX3i f(3, 3);
  f << 0, 1, 2, 0, 3, 4, 0, 1, 4;  // a bow-tie at 0, closed by a third triangle; 1-4 doubly used
  const auto adj = vertex_adjacency(6, f);
  EXPECT_EQ(adj[0], (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(adj[1], (std::vector<int>{0, 2, 4}));
  EXPECT_EQ(adj[4], (std::vector<int>{0, 1, 3}));
  EXPECT_TRUE(adj[5].empty());
}

// Frontal disc under either camera: every boundary direction points radially outward in the image.
TEST(ProfileDirections, DiscBoundaryPointsRadially) {
  const int rings = 3, sectors = 16;
  const Mesh m = disc(rings, sectors);
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  for (const auto model : {schema::CameraModel::kWeakPerspective, schema::CameraModel::kPinhole}) {
    for (const double spin : {0.0, 0.4}) {
      for (const bool from_behind : {false, true}) {
        schema::Pose pose;
        // Turned about Z (in the image plane) and optionally half a turn about Y (seen from behind).
        pose.rotation =
            Eigen::AngleAxisd(from_behind ? std::numbers::pi : 0.0, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ());
        pose.translation = {0.1, -0.05, -4};
        schema::Camera cam;
        cam.model = model;
        cam.focal_px = model == schema::CameraModel::kPinhole ? 800 : 200;
        cam.principal_px = {320, 240};
        const Eigen::MatrixX2d px = project(m.vertices, pose, cam).pixels;
        const Eigen::MatrixX2d dirs = profile_directions(t, px, image_normal_directions(t, m.vertices, pose, cam));
        const Eigen::Vector2d centre = px.row(0).transpose();
        for (int s = 0; s < sectors; ++s) {
          const int v = disc_index(rings, s, sectors);
          const Eigen::Vector2d radial = (px.row(v).transpose() - centre).normalized();
          EXPECT_NEAR((dirs.row(v).transpose() - radial).norm(), 0, 1e-9) << "vertex " << v << " spin " << spin << " behind " << from_behind;
        }
      }
    }
  }
}

// Weak perspective, frontal: the interior normals are along the line of sight, so the fallback
// (radially out from the projected centroid, (1, 0) at the centroid itself) applies.
TEST(ProfileDirections, FrontalInteriorFallsBackToRadial) {
  const int rings = 2, sectors = 8;
  const Mesh m = disc(rings, sectors);
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  schema::Camera cam;
  cam.model = schema::CameraModel::kWeakPerspective;
  cam.focal_px = 100;
  cam.principal_px = {50, 50};
  const Eigen::MatrixX2d px = project(m.vertices, schema::Pose{}, cam).pixels;
  const Eigen::MatrixX2d normals = image_normal_directions(t, m.vertices, schema::Pose{}, cam);
  EXPECT_LT(normals.cwiseAbs().maxCoeff(), 1e-15);  // normals along the line of sight
  const Eigen::MatrixX2d dirs = profile_directions(t, px, normals);
  const Eigen::Vector2d centroid = px.colwise().mean().transpose();
  for (int s = 0; s < sectors; ++s) {
    const int v = disc_index(1, s, sectors);
    EXPECT_NEAR((dirs.row(v).transpose() - (px.row(v).transpose() - centroid).normalized()).norm(), 0, 1e-9) << v;
  }
  // The centre projects onto the centroid up to rounding; a point exactly at it gets (1, 0).
  Eigen::MatrixX2d same = Eigen::MatrixX2d::Constant(t.vertex_count, 2, 7.0);
  const Eigen::MatrixX2d flat = profile_directions(t, same);
  for (int v = 0; v < t.vertex_count; ++v) EXPECT_EQ(flat.row(v), Eigen::RowVector2d(1, 0)) << v;
}

// Pinhole off-axis view of a frontal disc: the interior normals have an image direction, radially
// away from the principal point (image_normal_directions' formula with m = (0, 0, 1)).
TEST(ProfileDirections, ImageNormalsFollowThePinholeFormula) {
  const Mesh m = disc(2, 8);
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  schema::Pose pose;
  pose.translation = {0.5, 0.2, -2};
  schema::Camera cam;
  cam.focal_px = 600;
  cam.principal_px = {320, 240};
  const Eigen::MatrixX2d n = image_normal_directions(t, m.vertices, pose, cam);
  const Eigen::MatrixX3d c = to_camera(m.vertices, pose);
  for (int v = 0; v < t.vertex_count; ++v) {
    EXPECT_NEAR(n(v, 0), c(v, 0) / -c(v, 2), 1e-15);
    EXPECT_NEAR(n(v, 1), -c(v, 1) / -c(v, 2), 1e-15);
  }
  const Eigen::MatrixX2d px = project(m.vertices, pose, cam).pixels;
  const Eigen::MatrixX2d dirs = profile_directions(t, px, n);
  const Eigen::Vector2d pp = cam.principal_px;
  for (int s = 0; s < 8; ++s) {
    const int v = disc_index(1, s, 8);  // interior
    EXPECT_NEAR((dirs.row(v).transpose() - (px.row(v).transpose() - pp).normalized()).norm(), 0, 1e-9) << v;
  }
}

// A closed sphere seen along -Z: the meridian in z = 0 is the outline; its vertices' directions
// are radial in the image, and the front vertices follow their (about radial) normals.
TEST(ProfileDirections, SphereSilhouetteIsRadial) {
  const int stacks = 8, slices = 16;
  const Mesh m = testmesh::uv_sphere(stacks, slices);
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  schema::Camera cam;
  cam.model = schema::CameraModel::kWeakPerspective;
  cam.focal_px = 100;
  cam.principal_px = {200, 150};
  schema::Pose pose;
  const Eigen::MatrixX2d px = project(m.vertices, pose, cam).pixels;
  const Eigen::MatrixX2d dirs = profile_directions(t, px, image_normal_directions(t, m.vertices, pose, cam));
  for (int v = 0; v < t.vertex_count; ++v) {
    const Eigen::Vector3d p = row3(m.vertices, v);
    const Eigen::Vector2d radial = Eigen::Vector2d(p.x(), -p.y()).normalized();
    EXPECT_NEAR(dirs.row(v).norm(), 1, 1e-12);
    if (std::abs(p.z()) < 1e-12) {
      EXPECT_NEAR((dirs.row(v).transpose() - radial).norm(), 0, 1e-9) << "outline vertex " << v;
    } else if (p.z() > 0 && Eigen::Vector2d(p.x(), p.y()).norm() > 0.2) {
      EXPECT_GT(dirs.row(v).dot(radial), 0.98) << "front vertex " << v;
    }
  }
}

TEST(ProfileDirections, DegenerateTangentUsesTheLongerEdge) {
  const Mesh m = disc(1, 4);  // centre 0 and a square rim 1..4
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  ASSERT_EQ(t.boundary[1]->previous, 4);
  ASSERT_EQ(t.boundary[1]->next, 2);
  Eigen::MatrixX2d px(5, 2);
  px << 0, 0, 10, 0, 0, 0, 3, 3, 0, 0;  // rim vertex 1: previous and next both at (0, 0)
  const Eigen::MatrixX2d dirs = profile_directions(t, px);
  // next - previous = 0, so the longer of next - p = (-10, 0) and p - previous = (10, 0) (equal:
  // the first) is the tangent; its perpendicular (t.y, -t.x) = (0, 10). The ring (2, 0, 4) has its
  // centroid at (0, 0), exactly level with p, so the orientation test is zero: (0, 1) is kept.
  EXPECT_EQ(dirs.row(1), Eigen::RowVector2d(0, 1));
}

TEST(ProfileDirections, AlwaysUnitLength) {
  const testmesh::Grid g = testmesh::symmetric_grid(5, 6, false, 9);
  const MeshTopology t = build_topology(g.mesh.vertices, g.mesh.triangles).value();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 640);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::MatrixX2d px(t.vertex_count, 2);
    for (int v = 0; v < t.vertex_count; ++v) px.row(v) << u(rng), u(rng);
    if (trial == 0) px.row(3) = px.row(4);  // coincident projections
    const Eigen::MatrixX2d dirs = profile_directions(t, px);
    for (int v = 0; v < t.vertex_count; ++v) ASSERT_NEAR(dirs.row(v).norm(), 1, 1e-12) << v;
  }
}

TEST(ProfileDirectionsDeathTest, SizeMismatchAborts) {
  const Mesh m = disc(1, 4);
  const MeshTopology t = build_topology(m.vertices, m.triangles).value();
  EXPECT_DEATH((void)profile_directions(t, Eigen::MatrixX2d::Zero(3, 2)), "profile_directions");
}

}  // namespace
}  // namespace avateer::face
