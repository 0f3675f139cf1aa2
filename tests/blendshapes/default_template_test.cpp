// The generated default template (default_template.h): size, symmetry, orientation, texture
// coordinates, groups, the 68-point correspondence and the chin anchor.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/semantic_groups.h"

namespace avateer::face {
namespace {

// iBUG 300-W mirror partners (0-based): point k of a face is point kIbugMirror[k] of its mirror image.
constexpr std::array<int, 68> kIbugMirror = {16, 15, 14, 13, 12, 11, 10, 9,  8,  7,  6,  5,  4, 3, 2, 1, 0,  // jaw
                                             26, 25, 24, 23, 22, 21, 20, 19, 18, 17,                         // brows
                                             27, 28, 29, 30,                                                 // nose bridge
                                             35, 34, 33, 32, 31,                                             // nostril base
                                             45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40,                 // eyes
                                             54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55,                 // outer lip
                                             64, 63, 62, 61, 60, 67, 66, 65};                                // inner lip
constexpr int kIbugMidline[] = {8, 27, 28, 29, 30, 33, 51, 57, 62, 66};

const FaceTemplate& default_template() {
  static const FaceTemplate t = generate_default_template();
  return t;
}

Eigen::Vector3d at(const FaceTemplate& t, int v) { return t.neutral.row(v).transpose(); }
Eigen::Vector3d ib(const FaceTemplate& t, int k) { return at(t, t.manifest.ibug68[k]); }

TEST(DefaultTemplate, IsValidWithEnoughVertices) {
  const FaceTemplate& t = default_template();
  ASSERT_TRUE(validate(t)) << validate(t).error().message();
  EXPECT_GE(t.vertex_count(), 500);
  EXPECT_LE(t.vertex_count(), 1500);
  EXPECT_EQ(t.manifest.id, "avateer-default");
  EXPECT_EQ(t.manifest.units, "m");
  EXPECT_EQ(t.manifest.mesh_file, "avateer-default.glb");
  EXPECT_GT(t.triangles.rows(), t.vertex_count());
  // Every vertex is on a triangle (every vertex is a landmark on the surface).
  std::vector<int> used(t.vertex_count(), 0);
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) used[t.triangles(f, c)] = 1;
  }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
}

TEST(DefaultTemplate, HasTheSizeOfAnAdultFace) {
  const FaceTemplate& t = default_template();
  const double width = t.neutral.col(0).maxCoeff() - t.neutral.col(0).minCoeff();
  const double height = t.neutral.col(1).maxCoeff() - t.neutral.col(1).minCoeff();
  EXPECT_GE(width, 0.14);  // ear to ear at the cheekbones
  EXPECT_LE(width, 0.16);
  EXPECT_GE(height, 0.18);  // forehead top to chin
  EXPECT_LE(height, 0.21);
  const double brow_to_chin = (ib(t, 19).y() + ib(t, 24).y()) / 2 - ib(t, 8).y();
  EXPECT_GT(brow_to_chin, 0.12);
  EXPECT_LT(brow_to_chin, 0.16);
  const double outer_eyes = (ib(t, 45) - ib(t, 36)).norm(), inner_eyes = (ib(t, 42) - ib(t, 39)).norm();
  EXPECT_NEAR(outer_eyes, 0.092, 0.005);
  EXPECT_NEAR(inner_eyes, 0.032, 0.003);
  EXPECT_NEAR((ib(t, 54) - ib(t, 48)).norm(), 0.050, 0.004);
  EXPECT_NEAR((ib(t, 35) - ib(t, 31)).norm(), 0.033, 0.005);
  // The nose tip is the most forward point; the ears are at z = 0.
  Eigen::Index front = 0;
  t.neutral.col(2).maxCoeff(&front);
  EXPECT_EQ(static_cast<int>(front), t.manifest.ibug68[30]);
  EXPECT_NEAR(t.neutral.col(2).minCoeff(), 0.0, 0.002);
}

TEST(DefaultTemplate, IsExactlyMirrorSymmetric) {
  const FaceTemplate& t = default_template();
  const int n = t.vertex_count();
  ASSERT_EQ(static_cast<int>(t.manifest.symmetry.size()), n);
  int midline = 0;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(t.manifest.symmetry[i].has_value()) << "vertex " << i << " has no partner";
    const int j = *t.manifest.symmetry[i];
    EXPECT_EQ(*t.manifest.symmetry[j], i) << "not an involution at " << i;
    EXPECT_EQ(t.neutral(j, 0), -t.neutral(i, 0)) << i;
    EXPECT_EQ(t.neutral(j, 1), t.neutral(i, 1)) << i;
    EXPECT_EQ(t.neutral(j, 2), t.neutral(i, 2)) << i;
    if (j == i) {
      EXPECT_EQ(t.neutral(i, 0), 0.0) << i;
      ++midline;
    } else {
      EXPECT_NE(t.neutral(i, 0), 0.0) << i;
    }
  }
  EXPECT_GT(midline, 30);
  // The triangles mirror onto triangles (with their order reversed, to stay counter-clockwise).
  auto key = [](int a, int b, int c) {
    const int m = std::min({a, b, c});  // rotate so the smallest index comes first
    if (m == b) return std::array<int, 3>{b, c, a};
    if (m == c) return std::array<int, 3>{c, a, b};
    return std::array<int, 3>{a, b, c};
  };
  std::set<std::array<int, 3>> tris;
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) tris.insert(key(t.triangles(f, 0), t.triangles(f, 1), t.triangles(f, 2)));
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    const int a = *t.manifest.symmetry[t.triangles(f, 0)], b = *t.manifest.symmetry[t.triangles(f, 1)], c = *t.manifest.symmetry[t.triangles(f, 2)];
    EXPECT_TRUE(tris.count(key(a, c, b))) << "triangle " << f << " has no mirror";
  }
}

TEST(DefaultTemplate, TrianglesAreCounterClockwiseFromOutside) {
  const FaceTemplate& t = default_template();
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    const Eigen::Vector3d a = at(t, t.triangles(f, 0)), b = at(t, t.triangles(f, 1)), c = at(t, t.triangles(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    ASSERT_GT(n.norm(), 1e-10) << "degenerate triangle " << f;
    // Outside is away from the head's vertical axis (x = 0, z = 0: the ears are at z = 0).
    const Eigen::Vector3d centre = (a + b + c) / 3, out(centre.x(), 0, centre.z());
    EXPECT_GT(n.normalized().dot(out.normalized()), 0.0) << "triangle " << f << " faces inward";
  }
}

TEST(DefaultTemplate, TextureCoordinatesAreAFrontalProjectionWithVUp) {
  const FaceTemplate& t = default_template();
  ASSERT_EQ(t.uvs.rows(), t.vertex_count());
  EXPECT_EQ(t.uv_triangles, t.triangles);
  EXPECT_GE(t.uvs.minCoeff(), 0.0);
  EXPECT_LE(t.uvs.maxCoeff(), 1.0);
  // u grows with x (the viewer's right), v with y (up): the forehead has a larger v than the chin.
  EXPECT_GT(t.uvs(t.manifest.ibug68[16], 0), t.uvs(t.manifest.ibug68[0], 0));
  EXPECT_GT(t.uvs(t.manifest.ibug68[27], 1), t.uvs(t.manifest.ibug68[8], 1));
  EXPECT_NEAR(t.uvs(t.manifest.ibug68[30], 0), 0.5, 1e-12);
}

TEST(DefaultTemplate, HasEveryRequiredGroupWithMirroredSides) {
  const FaceTemplate& t = default_template();
  for (std::string_view name : groups::kRequired) {
    const auto it = t.manifest.groups.find(std::string(name));
    ASSERT_NE(it, t.manifest.groups.end()) << name;
    EXPECT_FALSE(it->second.empty()) << name;
  }
  EXPECT_EQ(static_cast<int>(t.manifest.groups.at("face").size()), t.vertex_count());
  const std::pair<const char*, const char*> sides[] = {{"left_brow", "right_brow"},
                                                       {"left_eye", "right_eye"},
                                                       {"left_upper_lid", "right_upper_lid"},
                                                       {"left_lower_lid", "right_lower_lid"},
                                                       {"left_cheek", "right_cheek"}};
  for (const auto& [l, r] : sides) {
    std::set<int> mirrored;
    for (int v : t.manifest.groups.at(l)) {
      EXPECT_GT(t.neutral(v, 0), 0.0) << l << " vertex " << v << " is not on the face's left (+X)";
      mirrored.insert(*t.manifest.symmetry[v]);
    }
    const auto& right = t.manifest.groups.at(r);
    EXPECT_EQ(mirrored, std::set<int>(right.begin(), right.end())) << r << " is not the mirror of " << l;
  }
  for (const char* g : {"forehead", "nose", "upper_lip", "lower_lip", "mouth", "jaw", "chin"}) {
    const auto& idx = t.manifest.groups.at(g);
    const std::set<int> s(idx.begin(), idx.end());
    for (int v : idx) EXPECT_TRUE(s.count(*t.manifest.symmetry[v])) << g << " is not symmetric at vertex " << v;
  }
  // The lips are separate at the mouth: no vertex is in the upper lip's margin and the jaw.
  const auto& jaw = t.manifest.groups.at("jaw");
  EXPECT_TRUE(std::find(jaw.begin(), jaw.end(), t.manifest.ibug68[66]) != jaw.end());
  EXPECT_TRUE(std::find(jaw.begin(), jaw.end(), t.manifest.ibug68[62]) == jaw.end());
}

TEST(DefaultTemplate, Ibug68MirroredPointsAreSymmetryPartners) {
  const FaceTemplate& t = default_template();
  ASSERT_EQ(t.manifest.ibug68.size(), 68u);
  EXPECT_EQ(std::set<int>(t.manifest.ibug68.begin(), t.manifest.ibug68.end()).size(), 68u) << "two iBUG points share a vertex";
  for (int k = 0; k < 68; ++k) {
    EXPECT_EQ(*t.manifest.symmetry[t.manifest.ibug68[k]], t.manifest.ibug68[kIbugMirror[k]]) << "iBUG point " << k;
  }
  for (int k : kIbugMidline) EXPECT_EQ(ib(t, k).x(), 0.0) << "iBUG point " << k << " is off the midline";
  // iBUG "right" is the subject's right: template -X.
  for (int k : {0, 4, 17, 21, 31, 36, 39, 48, 60}) EXPECT_LT(ib(t, k).x(), 0.0) << k;
}

TEST(DefaultTemplate, Ibug68ProjectsToAFrontalFaceLayout) {
  const FaceTemplate& t = default_template();
  schema::Pose pose;
  pose.translation = Eigen::Vector3d(0, 0, -0.7);
  const schema::Camera camera{schema::CameraModel::kPinhole, 1000.0, Eigen::Vector2d(320, 240)};
  Eigen::MatrixX3d pts(68, 3);
  for (int k = 0; k < 68; ++k) pts.row(k) = ib(t, k).transpose();
  const Eigen::MatrixX2d px = project(pts, pose, camera).pixels;
  auto mean_y = [&](int from, int to) { return px.block(from, 1, to - from + 1, 1).mean(); };
  // Image y grows downward: brows above eyes above the nose tip above the mouth above the chin.
  EXPECT_LT(mean_y(17, 26), mean_y(36, 47));
  EXPECT_LT(mean_y(36, 47), px(30, 1));
  EXPECT_LT(px(30, 1), px(33, 1));
  EXPECT_LT(px(33, 1), mean_y(48, 67));
  EXPECT_LT(mean_y(48, 67), px(8, 1));
  EXPECT_LT(px(51, 1), px(62, 1));
  EXPECT_LE(px(62, 1), px(66, 1));
  EXPECT_LT(px(66, 1), px(57, 1));
  for (int k : {37, 38, 43, 44}) EXPECT_LT(px(k, 1), px(k < 42 ? 36 : 45, 1) + 1) << "upper lid point " << k;
  for (int k : {40, 41, 46, 47}) EXPECT_GT(px(k, 1), px(k < 42 ? 39 : 42, 1)) << "lower lid point " << k;
  // Image-left points are the subject's right.
  const std::pair<int, int> left_right[] = {{0, 16}, {17, 26}, {36, 45}, {39, 42}, {31, 35}, {48, 54}, {60, 64}};
  for (const auto& [a, b] : left_right) EXPECT_LT(px(a, 0), px(b, 0)) << a << " vs " << b;
  EXPECT_LT(px(36, 0), px(39, 0));  // outer corner of the subject's right eye is image-left of its inner corner
  // The jaw contour runs from the face's right ear down to the chin and up to the left ear.
  for (int k = 1; k <= 8; ++k) EXPECT_GT(px(k, 1), px(k - 1, 1)) << "jaw point " << k;
  for (int k = 9; k <= 16; ++k) EXPECT_LT(px(k, 1), px(k - 1, 1)) << "jaw point " << k;
}

TEST(DefaultTemplate, ChinAnchorIsTheBottomOfTheChinOnTheMidline) {
  const FaceTemplate& t = default_template();
  ASSERT_TRUE(t.manifest.chin_anchor.has_value());
  const int c = *t.manifest.chin_anchor;
  EXPECT_EQ(c, t.manifest.ibug68[8]);
  EXPECT_EQ(t.neutral(c, 0), 0.0);
  EXPECT_EQ(t.neutral(c, 1), t.neutral.col(1).minCoeff());
}

TEST(DefaultTemplate, EyesAndMouthAreOpenings) {
  const FaceTemplate& t = default_template();
  // Lid margins stand apart (the eye opening); the lips touch but are separate vertices.
  EXPECT_GT(ib(t, 43).y() - ib(t, 47).y(), 0.007);
  EXPECT_GT(ib(t, 38).y() - ib(t, 40).y(), 0.007);
  EXPECT_NE(t.manifest.ibug68[62], t.manifest.ibug68[66]);
  EXPECT_GT(ib(t, 62).y(), ib(t, 66).y());
  EXPECT_LT((ib(t, 62) - ib(t, 66)).norm(), 0.001);
  // No triangle joins the two lip margins.
  const int up = t.manifest.ibug68[62], low = t.manifest.ibug68[66];
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    const bool has_up = (t.triangles.row(f).array() == up).any(), has_low = (t.triangles.row(f).array() == low).any();
    EXPECT_FALSE(has_up && has_low) << "triangle " << f << " closes the mouth";
  }
}

TEST(DefaultTemplate, IsDeterministicAndScalesWithDensity) {
  EXPECT_EQ(generate_default_template(), default_template());
  const FaceTemplate coarse = generate_default_template({.density = 0.5, .blendshapes = false});
  const FaceTemplate fine = generate_default_template({.density = 2.0, .blendshapes = false});
  EXPECT_LT(coarse.vertex_count(), default_template().vertex_count());
  EXPECT_GT(fine.vertex_count(), 2 * default_template().vertex_count());
  for (const FaceTemplate* t : {&coarse, &fine}) {
    ASSERT_TRUE(validate(*t)) << validate(*t).error().message();
    EXPECT_TRUE(t->morphs.empty());
    EXPECT_TRUE(t->manifest.blendshapes.empty());
    for (int i = 0; i < t->vertex_count(); ++i) {
      const int j = *t->manifest.symmetry[i];
      ASSERT_EQ(t->neutral(j, 0), -t->neutral(i, 0));
      ASSERT_EQ(t->neutral(j, 2), t->neutral(i, 2));
    }
    for (int k = 0; k < 68; ++k) EXPECT_EQ(*t->manifest.symmetry[t->manifest.ibug68[k]], t->manifest.ibug68[kIbugMirror[k]]);
  }
}

}  // namespace
}  // namespace avateer::face
