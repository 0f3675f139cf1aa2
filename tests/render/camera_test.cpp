// Camera matrices against values computed by hand from the GL formulas, and the pixel convention of
// perspective_from_intrinsics().
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "avateer/render/camera.h"

namespace avateer::render {
namespace {

void expect_matrix(const Eigen::Matrix4f& actual, const Eigen::Matrix4f& expected) {
  EXPECT_TRUE(actual.isApprox(expected, 1e-6f) || (actual - expected).norm() < 1e-6f) << "actual:\n" << actual << "\nexpected:\n" << expected;
}

Eigen::Vector3f ndc(const Eigen::Matrix4f& m, const Eigen::Vector3f& p) {
  const Eigen::Vector4f clip = m * p.homogeneous();
  return clip.head<3>() / clip.w();
}

TEST(Camera, PerspectiveMatchesTheGluFormula) {
  // fovy 90 degrees: f = 1 / tan(45 deg) = 1. aspect 2: m00 = f / 2. near 1, far 3:
  // m22 = (3 + 1) / (1 - 3) = -2, m23 = 2 * 3 * 1 / (1 - 3) = -3, m32 = -1.
  Eigen::Matrix4f expected;
  expected << 0.5f, 0, 0, 0, 0, 1, 0, 0, 0, 0, -2, -3, 0, 0, -1, 0;
  const Eigen::Matrix4f p = perspective(std::numbers::pi_v<float> / 2.0f, 2.0f, 1.0f, 3.0f);
  expect_matrix(p, expected);
  // The camera looks down -Z: the near plane maps to NDC z = -1, the far plane to +1, and a
  // point above the axis to NDC y > 0 (the top of the picture).
  EXPECT_NEAR(ndc(p, {0, 0, -1}).z(), -1.0f, 1e-6f);
  EXPECT_NEAR(ndc(p, {0, 0, -3}).z(), 1.0f, 1e-6f);
  EXPECT_NEAR(ndc(p, {0, 1, -2}).y(), 0.5f, 1e-6f);
  EXPECT_NEAR(ndc(p, {2, 0, -2}).x(), 0.5f, 1e-6f);
}

TEST(Camera, PerspectiveIsStoredColumnMajor) {
  const Eigen::Matrix4f p = perspective(1.0f, 1.0f, 1.0f, 10.0f);
  // GL reads element [12 + 2 = 14] as column 3, row 2: the translation of z. Eigen's default
  // storage is column-major, so data()[14] must be m(2, 3).
  EXPECT_EQ(p.data()[14], p(2, 3));
  EXPECT_EQ(p.data()[11], -1.0f);  // column 2, row 3
}

TEST(Camera, OrthographicMatchesTheGlOrthoFormula) {
  // glOrtho(-2, 2, -1, 1, 1, 5): 2/(r-l) = 0.5, 2/(t-b) = 1, -2/(f-n) = -0.5,
  // tz = -(f+n)/(f-n) = -1.5.
  Eigen::Matrix4f expected;
  expected << 0.5f, 0, 0, 0, 0, 1, 0, 0, 0, 0, -0.5f, -1.5f, 0, 0, 0, 1;
  expect_matrix(orthographic(-2, 2, -1, 1, 1, 5), expected);
  // An off-centre box: glOrtho(0, 4, 0, 2, -1, 1): tx = -(4+0)/4 = -1, ty = -(2+0)/2 = -1.
  Eigen::Matrix4f offset;
  offset << 0.5f, 0, 0, -1, 0, 1, 0, -1, 0, 0, -1, 0, 0, 0, 0, 1;
  expect_matrix(orthographic(0, 4, 0, 2, -1, 1), offset);
  EXPECT_NEAR(ndc(offset, {4, 2, 0}).x(), 1.0f, 1e-6f);
  EXPECT_NEAR(ndc(offset, {4, 2, 0}).y(), 1.0f, 1e-6f);
}

TEST(Camera, LookAtFromFrontIsATranslation) {
  Eigen::Matrix4f expected = Eigen::Matrix4f::Identity();
  expected(2, 3) = -5;
  expect_matrix(look_at({0, 0, 5}, {0, 0, 0}, {0, 1, 0}), expected);
}

TEST(Camera, LookAtFromTheSide) {
  // Eye on +X looking at the origin, +Y up: forward f = (-1, 0, 0), side s = f x up = (0, 0, -1),
  // true up u = s x f = (0, 1, 0). Rows s, u, -f; translation (-s.eye, -u.eye, f.eye) = (0, 0, -1).
  Eigen::Matrix4f expected;
  expected << 0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  const Eigen::Matrix4f v = look_at({1, 0, 0}, {0, 0, 0}, {0, 1, 0});
  expect_matrix(v, expected);
  const Eigen::Vector4f target = v * Eigen::Vector4f(0, 0, 0, 1);
  EXPECT_NEAR(target.z(), -1.0f, 1e-6f);  // straight ahead, down -Z
  const Eigen::Vector4f above = v * Eigen::Vector4f(0, 1, 0, 1);
  EXPECT_GT(above.y(), 0.0f);  // world up stays up
}

TEST(Camera, IntrinsicsMatchHandComputedValues) {
  // W x H = 64 x 48, fx = 100, fy = 200, principal point at the image centre (31.5, 23.5):
  // m00 = 2 fx / W = 3.125, m11 = 2 fy / H = 8.3333, m02 = 1 - (2 cx + 1) / W = 0, m12 = 0.
  Eigen::Matrix4f centred = perspective_from_intrinsics(100, 200, 31.5f, 23.5f, 64, 48, 1, 3);
  Eigen::Matrix4f expected;
  expected << 3.125f, 0, 0, 0, 0, 400.0f / 48.0f, 0, 0, 0, 0, -2, -3, 0, 0, -1, 0;
  expect_matrix(centred, expected);
  // Off centre, cx = 10, cy = 5: m02 = 1 - 21/64 = 43/64, m12 = 11/48 - 1 = -37/48.
  const Eigen::Matrix4f off = perspective_from_intrinsics(100, 200, 10, 5, 64, 48, 1, 3);
  EXPECT_FLOAT_EQ(off(0, 2), 43.0f / 64.0f);
  EXPECT_FLOAT_EQ(off(1, 2), -37.0f / 48.0f);
}

TEST(Camera, IntrinsicsWithACentredPrincipalPointEqualPerspective) {
  const int w = 640, h = 480;
  const float f = 500;
  const float fovy = 2.0f * std::atan(h / (2.0f * f));
  expect_matrix(perspective_from_intrinsics(f, f, (w - 1) / 2.0f, (h - 1) / 2.0f, w, h, 0.1f, 50),
                perspective(fovy, static_cast<float>(w) / h, 0.1f, 50));
}

TEST(Camera, IntrinsicsProjectToPixelCentresLikeAPinhole) {
  // Through GL's viewport transform (window x = (ndc.x + 1) / 2 * W from the left edge, window y
  // from the bottom) and our image convention (pixel centres at integers, row 0 at the top):
  // u = window_x - 0.5, v = H - window_y - 0.5, which must equal the pinhole projection.
  const int w = 320, h = 200;
  const float fx = 260, fy = 250, cx = 150.25f, cy = 90.5f;
  const Eigen::Matrix4f p = perspective_from_intrinsics(fx, fy, cx, cy, w, h, 0.1f, 100);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> xy(-1.0f, 1.0f), depth(0.5f, 20.0f);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3f eye(xy(rng), xy(rng), -depth(rng));
    const Eigen::Vector3f n = ndc(p, eye);
    const float u = (n.x() + 1.0f) / 2.0f * w - 0.5f;
    const float v = h - (n.y() + 1.0f) / 2.0f * h - 0.5f;
    EXPECT_NEAR(u, cx + fx * eye.x() / -eye.z(), 2e-3f);
    EXPECT_NEAR(v, cy - fy * eye.y() / -eye.z(), 2e-3f);
    EXPECT_GT(n.z(), -1.0f);
    EXPECT_LT(n.z(), 1.0f);
  }
}

TEST(CameraDeathTest, BadArgumentsAbortWithTheValues) {
  EXPECT_DEATH(perspective(0.0f, 1.0f, 0.1f, 10.0f), "fovy = 0");
  EXPECT_DEATH(perspective(1.0f, 1.0f, 2.0f, 1.0f), "z_near = 2");
  EXPECT_DEATH(look_at({0, 0, 1}, {0, 0, 1}, {0, 1, 0}), "eye != target");
  EXPECT_DEATH(look_at({0, 0, 1}, {0, 0, 0}, {0, 0, 2}), "not parallel");
  EXPECT_DEATH(orthographic(1, 1, 0, 1, 0, 1), "left != right");
}

}  // namespace
}  // namespace avateer::render
