// Symmetry and topology over real meshes: MediaPipe's canonical face (OBJ) and the head of
// RobotExpressive (glTF). Needs ../shared/data.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "avateer/blendshapes/symmetry.h"
#include "avateer/blendshapes/topology.h"
#include "avateer/gltf_io/geometry.h"
#include "avateer/gltf_io/io.h"
#include "testing.h"

namespace avateer::face {
namespace {

struct Mesh {
  Eigen::MatrixX3d vertices;
  Eigen::MatrixX3i triangles;
};

// A tiny OBJ reader for this test only: `v x y z` and triangular `f a b c` lines whose corners may
// carry /vt and /vn (1-based, or negative = relative to the end). Fails the test on anything else
// in a v or f line.
Mesh read_obj_for_test(const std::filesystem::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      s >> p.x() >> p.y() >> p.z();
      EXPECT_FALSE(s.fail()) << line;
      v.push_back(p);
    } else if (tag == "f") {
      std::vector<int> corners;
      std::string c;
      while (s >> c) {
        const int i = std::stoi(c.substr(0, c.find('/')));
        corners.push_back(i > 0 ? i - 1 : static_cast<int>(v.size()) + i);
      }
      EXPECT_EQ(corners.size(), 3u) << line;
      if (corners.size() == 3) f.emplace_back(corners[0], corners[1], corners[2]);
    }
  }
  Mesh m;
  m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  m.triangles.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.triangles.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  return m;
}

void report(const std::string& what, const SymmetryResult& s, int n) {
  std::cout << what << ": " << n << " vertices, paired " << s.paired_ratio * 100 << "% (" << s.unmatched.size() << " unmatched), residual "
            << std::scientific << std::setprecision(3) << s.residual << " of the width, plane n = (" << s.plane_normal.transpose()
            << "), d = " << s.plane_offset << std::defaultfloat << std::setprecision(6) << "\n";
  ::testing::Test::RecordProperty(what + ".paired_ratio", std::to_string(s.paired_ratio));
  ::testing::Test::RecordProperty(what + ".residual", std::to_string(s.residual));
}

void expect_involution(const SymmetryResult& s) {
  for (std::size_t i = 0; i < s.map.size(); ++i) {
    if (s.map[i]) {
      EXPECT_EQ(s.map[static_cast<std::size_t>(*s.map[i])], static_cast<int>(i)) << i;
    }
  }
}

// Independent check of a map on a mesh whose mirror is exactly x -> -x: each partner sits at the
// mirrored position (within `eps`), and an unmatched vertex has no vertex there.
void expect_exact_x_mirror(const Eigen::MatrixX3d& v, const SymmetryResult& s, double eps) {
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    const Eigen::RowVector3d mirrored(-v(i, 0), v(i, 1), v(i, 2));
    if (const auto& j = s.map[static_cast<std::size_t>(i)]) {
      EXPECT_LE((v.row(*j) - mirrored).cwiseAbs().maxCoeff(), eps) << i << " -> " << *j;
    } else {
      EXPECT_GT(((-v).rowwise() + mirrored).rowwise().norm().minCoeff(), eps) << i;
    }
  }
}

// Each partner is the vertex nearest to the reflection (brute force), up to the documented tie
// window (1% of the tolerance) within which the one-rings choose among candidates.
void expect_partners_nearest(const Eigen::MatrixX3d& v, const SymmetryResult& s) {
  const Eigen::Vector3d n = s.plane_normal;
  const Eigen::VectorXd along = v * n;
  const double width = along.maxCoeff() - along.minCoeff();
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    const auto& j = s.map[static_cast<std::size_t>(i)];
    if (!j) continue;
    const Eigen::Vector3d p = v.row(i).transpose();
    const Eigen::RowVector3d r = (p - 2 * (n.dot(p) - s.plane_offset) * n).transpose();
    const double nearest = ((-v).rowwise() + r).rowwise().norm().minCoeff();
    EXPECT_LE((v.row(*j) - r).norm(), nearest + 0.01 * 0.01 * width) << i << " -> " << *j;
  }
}

TEST(SymmetryData, MediaPipeCanonicalFace) {
  AVATEER_REQUIRE_DATA(path, "templates/mediapipe_canonical/canonical_face_model.obj");
  const Mesh m = read_obj_for_test(path);
  ASSERT_EQ(m.vertices.rows(), 468);
  ASSERT_EQ(m.triangles.rows(), 898);
  const Result<SymmetryResult> s = compute_symmetry(m.vertices, m.triangles);
  ASSERT_TRUE(s) << s.error().message();
  report("mediapipe", *s, 468);
  EXPECT_GE(s->paired_ratio, 0.99);  // the Must
  EXPECT_LT(s->residual, 0.01);
  expect_involution(*s);
  // The model is in canonical position (its midline vertices have x = 0.000000): the plane is x = 0
  // and every partner sits at the mirrored position, up to the file's 6 decimals.
  EXPECT_LT((s->plane_normal - Eigen::Vector3d::UnitX()).norm(), 1e-6);
  EXPECT_LT(std::abs(s->plane_offset), 1e-6);
  expect_exact_x_mirror(m.vertices, *s, 2e-6);
  expect_partners_nearest(m.vertices, *s);

  // Moved anywhere, the same map and the moved plane.
  const Eigen::Matrix3d r = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -1, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(40, -7, 13);
  const Eigen::MatrixX3d moved = (m.vertices * r.transpose()).rowwise() + t.transpose();
  const SymmetryResult sm = compute_symmetry(moved, m.triangles).value();
  EXPECT_EQ(sm.map, s->map);
  EXPECT_LT(std::min((sm.plane_normal - r * s->plane_normal).norm(), (sm.plane_normal + r * s->plane_normal).norm()), 1e-6);
}

TEST(SymmetryData, MediaPipeTopology) {
  AVATEER_REQUIRE_DATA(path, "templates/mediapipe_canonical/canonical_face_model.obj");
  const Mesh m = read_obj_for_test(path);
  const Result<MeshTopology> t = build_topology(m.vertices, m.triangles);
  ASSERT_TRUE(t) << t.error().message();
  // Boundary edges counted independently (edges of exactly one triangle) are the loops' edges.
  std::map<std::pair<int, int>, int> uses;
  for (Eigen::Index k = 0; k < m.triangles.rows(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const int a = m.triangles(k, c), b = m.triangles(k, (c + 1) % 3);
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::size_t boundary_edges = 0;
  for (const auto& [e, count] : uses) boundary_edges += count == 1;
  std::size_t loop_edges = 0;
  for (const auto& loop : t->boundary_loops) loop_edges += loop.size();
  EXPECT_EQ(loop_edges, boundary_edges);
  // Euler: V - E + F = 2 - b for a sphere with b holes (the face's rim, eyes, mouth, ...).
  const long euler = 468 - static_cast<long>(uses.size()) + 898;
  EXPECT_EQ(static_cast<long>(t->boundary_loops.size()), 2 - euler);
  std::cout << "mediapipe topology: " << uses.size() << " edges, " << t->boundary_loops.size() << " boundary loops of";
  for (const auto& loop : t->boundary_loops) std::cout << " " << loop.size();
  std::cout << " vertices\n";
  // Outward normals: the face looks down +Z, so the normals of the front (the nose tip, vertex 1)
  // point toward +Z.
  EXPECT_GT(t->normals(1, 2), 0.9);
}

struct HeadPart {
  std::string node;
  Mesh local;  // the mesh's own coordinates
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
};

// Every primitive of the node's mesh, merged (vertices appended, indices shifted).
HeadPart load_part(const gltf::Document& doc, const std::vector<Eigen::Matrix4f>& world, const std::string& name) {
  HeadPart part;
  part.node = name;
  for (std::size_t i = 0; i < doc.nodes.size(); ++i) {
    if (doc.nodes[i].name != name || !doc.nodes[i].mesh) continue;
    const gltf::Mesh& mesh = doc.meshes[*doc.nodes[i].mesh];
    EXPECT_EQ(mesh.target_names, (std::vector<std::string>{"Angry", "Surprised", "Sad"})) << name;
    part.world = gltf::mesh_matrix(doc, world, i).cast<double>();
    for (const gltf::Primitive& p : mesh.primitives) {
      const Eigen::Index base = part.local.vertices.rows();
      part.local.vertices.conservativeResize(base + p.positions.rows(), 3);
      part.local.vertices.bottomRows(p.positions.rows()) = p.positions.cast<double>();
      const Eigen::Index t0 = part.local.triangles.rows();
      part.local.triangles.conservativeResize(t0 + static_cast<Eigen::Index>(p.indices.size() / 3), 3);
      for (std::size_t k = 0; k < p.indices.size(); ++k) {
        part.local.triangles(t0 + static_cast<Eigen::Index>(k / 3), static_cast<Eigen::Index>(k % 3)) = static_cast<int>(base + p.indices[k]);
      }
    }
  }
  EXPECT_GT(part.local.vertices.rows(), 0) << "no mesh on node " << name;
  return part;
}

Eigen::MatrixX3d to_world(const HeadPart& p) {
  return (p.local.vertices * p.world.topLeftCorner<3, 3>().transpose()).rowwise() + p.world.topRightCorner<3, 1>().transpose();
}

TEST(SymmetryData, RobotExpressiveHead) {
  AVATEER_REQUIRE_DATA(path, "avatars/RobotExpressive.glb");
  const Result<gltf::Document> doc = gltf::read_gltf(path);
  ASSERT_TRUE(doc) << doc.error().message();
  const std::vector<Eigen::Matrix4f> world = gltf::world_matrices(*doc).value();

  // Head_4, the part the issue names: in its own coordinates an exact mirror about x = 0.
  const HeadPart head4 = load_part(*doc, world, "Head_4");
  const SymmetryResult local = compute_symmetry(head4.local.vertices, head4.local.triangles).value();
  report("robot Head_4 (mesh coordinates)", local, static_cast<int>(head4.local.vertices.rows()));
  EXPECT_EQ(local.paired_ratio, 1.0);
  EXPECT_LT(local.residual, 1e-6);
  EXPECT_LT((local.plane_normal - Eigen::Vector3d::UnitX()).norm(), 1e-6);
  expect_exact_x_mirror(head4.local.vertices, local, 1e-7);
  expect_involution(local);
  // Its vertices are split per face (flat shading): coincident copies that only the one-rings tell
  // apart. Without the topology check they cannot all pair.
  SymmetryOptions distance_only;
  distance_only.check_topology = false;
  const SymmetryResult plain = compute_symmetry(head4.local.vertices, head4.local.triangles, distance_only).value();
  report("robot Head_4 (no topology check)", plain, static_cast<int>(head4.local.vertices.rows()));
  EXPECT_LT(plain.paired_ratio, local.paired_ratio);

  // Placed in the scene (scale 100, the bind pose's rotation): the same map, the rotated plane.
  const Eigen::Matrix3d rot = head4.world.topLeftCorner<3, 3>() / head4.world.topLeftCorner<3, 3>().col(0).norm();
  const SymmetryResult placed = compute_symmetry(to_world(head4), head4.local.triangles).value();
  report("robot Head_4 (scene)", placed, static_cast<int>(head4.local.vertices.rows()));
  EXPECT_EQ(placed.map, local.map);
  EXPECT_LT(std::min((placed.plane_normal - rot * local.plane_normal).norm(), (placed.plane_normal + rot * local.plane_normal).norm()), 1e-5);

  // The whole head: Head_2, Head_3 and Head_4 (one material each) merged in scene coordinates.
  Mesh head;
  for (const std::string name : {"Head_2", "Head_3", "Head_4"}) {
    const HeadPart p = load_part(*doc, world, name);
    const Eigen::Index base = head.vertices.rows(), t0 = head.triangles.rows();
    head.vertices.conservativeResize(base + p.local.vertices.rows(), 3);
    head.vertices.bottomRows(p.local.vertices.rows()) = to_world(p);
    head.triangles.conservativeResize(t0 + p.local.triangles.rows(), 3);
    head.triangles.bottomRows(p.local.triangles.rows()) = p.local.triangles.array() + static_cast<int>(base);
    const SymmetryResult part = compute_symmetry(p.local.vertices, p.local.triangles).value();
    report("robot " + name + " (mesh coordinates)", part, static_cast<int>(p.local.vertices.rows()));
    EXPECT_LT((part.plane_normal - Eigen::Vector3d::UnitX()).norm(), 1e-3) << name;
    // In the scene too. Head_2 alone is also symmetric top to bottom (a second plane, equally
    // exact up to float32 rounding): the tie goes to the normal nearer +X, the left-right one.
    const SymmetryResult scene = compute_symmetry(to_world(p), p.local.triangles).value();
    report("robot " + name + " (scene)", scene, static_cast<int>(p.local.vertices.rows()));
    EXPECT_LT(std::min((scene.plane_normal - rot.col(0)).norm(), (scene.plane_normal + rot.col(0)).norm()), 1e-3) << name;
    EXPECT_EQ(scene.map, part.map) << name;
    expect_partners_nearest(p.local.vertices, part);
    if (name == "Head_3") {
      // Not exactly symmetric: some vertices have no vertex at their exact mirror (-x, y, z), yet
      // all pair within the 1% tolerance (parts of it are shifted by about 0.6% of its width).
      int inexact = 0;
      const double width = p.local.vertices.col(0).maxCoeff() - p.local.vertices.col(0).minCoeff();
      for (Eigen::Index i = 0; i < p.local.vertices.rows(); ++i) {
        const Eigen::RowVector3d m(-p.local.vertices(i, 0), p.local.vertices(i, 1), p.local.vertices(i, 2));
        inexact += ((-p.local.vertices).rowwise() + m).rowwise().norm().minCoeff() > 1e-6 * width;
      }
      std::cout << "robot Head_3: " << inexact << " vertices without an exact mirror\n";
      EXPECT_GT(inexact, 0);
      EXPECT_GT(part.residual, 1e-3);
    }
  }
  const SymmetryResult whole = compute_symmetry(head.vertices, head.triangles).value();
  report("robot head Head_2+3+4 (scene)", whole, static_cast<int>(head.vertices.rows()));
  EXPECT_GE(whole.paired_ratio, 0.99);
  EXPECT_LT(whole.residual, 0.01);
  EXPECT_LT(std::min((whole.plane_normal - rot.col(0)).norm(), (whole.plane_normal + rot.col(0)).norm()), 1e-3);
  expect_involution(whole);
}

}  // namespace
}  // namespace avateer::face
