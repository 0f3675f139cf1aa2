#include <gtest/gtest.h>

#include "avateer/blendshapes/posing.h"
#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

// A template from raw geometry, with a manifest just big enough to validate.
FaceTemplate raw(const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& f) {
  FaceTemplate t;
  t.manifest.id = "raw";
  t.manifest.mesh_file = "raw.glb";
  t.manifest.vertex_count = static_cast<int>(v.rows());
  t.neutral = v;
  t.triangles = f;
  return t;
}

// A UV sphere of radius 1 at the origin, outward-facing triangles.
FaceTemplate sphere(int rings, int segments) {
  std::vector<Eigen::RowVector3d> v;
  std::vector<Eigen::RowVector3i> f;
  v.push_back({0, 1, 0});
  for (int r = 1; r < rings; ++r) {
    const double th = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double ph = 2 * M_PI * s / segments;
      v.push_back({std::sin(th) * std::sin(ph), std::cos(th), std::sin(th) * std::cos(ph)});
    }
  }
  v.push_back({0, -1, 0});
  const int last = static_cast<int>(v.size()) - 1;
  auto at = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) f.push_back({0, at(1, s), at(1, s + 1)});
  for (int r = 1; r < rings - 1; ++r) {
    for (int s = 0; s < segments; ++s) {
      f.push_back({at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      f.push_back({at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
  }
  for (int s = 0; s < segments; ++s) f.push_back({last, at(rings - 1, s + 1), at(rings - 1, s)});
  Eigen::MatrixX3d vm(v.size(), 3);
  Eigen::MatrixX3i fm(f.size(), 3);
  for (std::size_t i = 0; i < v.size(); ++i) vm.row(i) = v[i];
  for (std::size_t i = 0; i < f.size(); ++i) fm.row(i) = f[i];
  return raw(vm, fm);
}

FaceState frontal(double distance) {
  FaceState s;
  s.pose.translation = {0, 0, -distance};
  s.camera.focal_px = 500;
  s.camera.principal_px = {320, 240};
  return s;
}

TEST(Posing, LandmarksAreTheProjection) {
  const FaceTemplate t = sphere(8, 12);
  FaceState s = frontal(5);
  s.pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  const PosedFace p = pose_face(t, s).value();
  EXPECT_EQ(p.landmarks, project(t.neutral, s.pose, s.camera).pixels);
}

TEST(Posing, OutwardNormalsOfASphere) {
  const FaceTemplate t = sphere(10, 16);
  const Eigen::MatrixX3d n = vertex_normals(t.neutral, t.triangles);
  for (Eigen::Index i = 0; i < n.rows(); ++i) EXPECT_GT(n.row(i).dot(t.neutral.row(i)), 0.95) << i;
}

TEST(Posing, TheFarSideOfASphereIsHidden) {
  const FaceTemplate t = sphere(12, 24);
  const PosedFace p = pose_face(t, frontal(10)).value();
  for (Eigen::Index i = 0; i < t.neutral.rows(); ++i) {
    // The camera is on +Z: the near hemisphere (z > 0.2, away from the silhouette) is seen, the far one not.
    if (t.neutral(i, 2) > 0.2) {
      EXPECT_TRUE(p.visible[i]) << i;
    }
    if (t.neutral(i, 2) < -0.2) {
      EXPECT_FALSE(p.visible[i]) << i;
    }
  }
}

TEST(Posing, DepthTestHidesWhatIsBehindAnotherSurface) {
  // A big quad at z = 0 facing the camera, and a small one at z = 0.5 in front of its centre.
  Eigen::MatrixX3d v(9, 3);
  v << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0,                         // back quad
      -0.3, -0.3, 0.5, 0.3, -0.3, 0.5, 0.3, 0.3, 0.5, -0.3, 0.3, 0.5,  // front quad
      0, 0, 0;                                                         // a back vertex behind the front quad's centre
  Eigen::MatrixX3i f(6, 3);
  f << 0, 1, 8, 1, 2, 8, 2, 3, 8, 3, 0, 8,  // the back quad as a fan around vertex 8
      4, 5, 6, 4, 6, 7;
  const FaceTemplate t = raw(v, f);
  const PosedFace p = pose_face(t, frontal(4)).value();
  EXPECT_FALSE(p.visible[8]) << "covered by the front quad";
  for (int i : {0, 1, 2, 3, 4, 5, 6, 7}) EXPECT_TRUE(p.visible[i]) << i;
  VisibilityOptions no_depth;
  no_depth.depth_test = false;
  EXPECT_TRUE(pose_face(t, frontal(4), no_depth).value().visible[8]);
  // Seen from behind (turned 180 degrees about Y), the back faces face away: all hidden.
  FaceState back = frontal(4);
  back.pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()));
  const PosedFace pb = pose_face(t, back).value();
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(pb.visible[i]) << i;
}

TEST(Posing, WeakPerspectiveVisibility) {
  const FaceTemplate t = sphere(12, 24);
  FaceState s;
  s.camera.model = schema::CameraModel::kWeakPerspective;
  s.camera.focal_px = 100;
  s.camera.principal_px = {50, 50};
  const PosedFace p = pose_face(t, s).value();
  for (Eigen::Index i = 0; i < t.neutral.rows(); ++i) {
    if (t.neutral(i, 2) > 0.2) {
      EXPECT_TRUE(p.visible[i]) << i;
    }
    if (t.neutral(i, 2) < -0.2) {
      EXPECT_FALSE(p.visible[i]) << i;
    }
  }
}

TEST(Posing, BehindTheCameraIsHidden) {
  const FaceTemplate t = sphere(6, 8);
  FaceState s = frontal(-5);  // the sphere is behind the camera
  const PosedFace p = pose_face(t, s).value();
  for (bool v : p.visible) EXPECT_FALSE(v);
}

}  // namespace
}  // namespace avateer::face
