// Drawing on a real GL (EGL surfaceless, llvmpipe): textures, depth, blending, lighting, points,
// wireframe, lines, culling and dynamic meshes. Colours are checked exactly at pixel centres away
// from primitive edges, except where GL itself rounds (blending, lighting: +-1).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "avateer/render/camera.h"
#include "gl_fixture.h"

namespace avateer::render {
namespace {

using render::testing::bgra;
using render::testing::bgra_at;
using render::testing::EglDeviceTest;
using render::testing::expect_rows;
using render::testing::rect;
using render::testing::rgba8;
using render::testing::top_half_triangle;

constexpr int kW = EglDeviceTest::kWidth;
constexpr int kH = EglDeviceTest::kHeight;

void expect_near_gray(const cv::Mat& image, int x, int y, int expected) {
  const cv::Vec4b p = image.at<cv::Vec4b>(y, x);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], expected, 1) << "channel " << c << " at (" << x << ", " << y << ")";
}

TEST_F(EglDeviceTest, ATexturedQuadSamplesEachTexelInPlace) {
  // 2 x 2 BGR texture: row 0 (top) red, green; row 1 blue, white. uv (0, 0) is the top-left.
  cv::Mat texels(2, 2, CV_8UC3);
  texels.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  texels.at<cv::Vec3b>(0, 1) = {0, 255, 0};
  texels.at<cv::Vec3b>(1, 0) = {255, 0, 0};
  texels.at<cv::Vec3b>(1, 1) = {255, 255, 255};
  const TextureHandle t = device().create_texture(texels, {.filter = TextureFilter::kNearest}).value();
  ASSERT_TRUE(device().clear());
  draw(mesh(rect(-1, -1, 1, 1)), BuiltinProgram::kTextured, {.texture = t});
  const cv::Mat image = read();
  EXPECT_EQ(bgra_at(image, kW / 4, kH / 4), bgra(0, 0, 255));
  EXPECT_EQ(bgra_at(image, 3 * kW / 4, kH / 4), bgra(0, 255, 0));
  EXPECT_EQ(bgra_at(image, kW / 4, 3 * kH / 4), bgra(255, 0, 0));
  EXPECT_EQ(bgra_at(image, 3 * kW / 4, 3 * kH / 4), bgra(255, 255, 255));
}

TEST_F(EglDeviceTest, GrayAndBgraTexturesAndUpdates) {
  const MeshHandle quad = mesh(rect(-1, -1, 1, 1));
  const TextureHandle t = device().create_texture(cv::Mat(3, 5, CV_8UC1, cv::Scalar(77))).value();
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kTextured, {.texture = t});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 2), bgra(77, 77, 77, 255));  // gray is (g, g, g, 1)

  ASSERT_TRUE(device().update_texture(t, cv::Mat(4, 4, CV_8UC4, cv::Scalar(1, 2, 3, 99))));
  ASSERT_TRUE(device().clear());  // the previous draw filled the depth buffer
  draw(quad, BuiltinProgram::kTextured, {.texture = t});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 2), bgra(1, 2, 3, 99));  // alpha written as sampled

  // A region of a larger image (rows not contiguous) uploads the region only.
  cv::Mat big(10, 10, CV_8UC3, cv::Scalar(0, 0, 0));
  big(cv::Rect(3, 2, 4, 4)).setTo(cv::Scalar(40, 50, 60));
  ASSERT_TRUE(device().update_texture(t, big(cv::Rect(3, 2, 4, 4))));
  EXPECT_EQ(device().texture_info(t).value().width, 4);
  ASSERT_TRUE(device().clear());  // the previous draw filled the depth buffer
  draw(quad, BuiltinProgram::kTextured, {.texture = t});
  const cv::Mat image = read();
  EXPECT_EQ(bgra_at(image, 2, 2), bgra(40, 50, 60));
  EXPECT_EQ(bgra_at(image, kW - 3, kH - 3), bgra(40, 50, 60));
}

TEST_F(EglDeviceTest, RepeatWrapTilesTheTexture) {
  cv::Mat texels(1, 2, CV_8UC3);
  texels.at<cv::Vec3b>(0, 0) = {0, 0, 200};
  texels.at<cv::Vec3b>(0, 1) = {0, 200, 0};
  const TextureHandle t = device().create_texture(texels, {.filter = TextureFilter::kNearest, .wrap = TextureWrap::kRepeat}).value();
  MeshData quad = rect(-1, -1, 1, 1);
  quad.uvs *= 2.0f;  // u from 0 to 2: the two texels twice across
  ASSERT_TRUE(device().clear());
  draw(mesh(quad), BuiltinProgram::kTextured, {.texture = t});
  const cv::Mat image = read();
  const int y = kH / 2;
  EXPECT_EQ(bgra_at(image, kW / 8, y), bgra(0, 0, 200));
  EXPECT_EQ(bgra_at(image, 3 * kW / 8, y), bgra(0, 200, 0));
  EXPECT_EQ(bgra_at(image, 5 * kW / 8, y), bgra(0, 0, 200));
  EXPECT_EQ(bgra_at(image, 7 * kW / 8, y), bgra(0, 200, 0));
}

TEST_F(EglDeviceTest, MipmappedTexturesSampleWhenMinified) {
  const TextureHandle t = device().create_texture(cv::Mat(256, 256, CV_8UC3, cv::Scalar(12, 34, 56)), {.mipmaps = true}).value();
  ASSERT_TRUE(device().clear());
  draw(mesh(rect(-0.5f, -0.5f, 0.5f, 0.5f)), BuiltinProgram::kTextured, {.texture = t});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 2), bgra(12, 34, 56));
}

TEST_F(EglDeviceTest, DepthTestKeepsTheNearerSurface) {
  // With the identity mvp, NDC z = -0.5 is nearer than z = +0.5.
  const MeshHandle near_quad = mesh(rect(-1, -1, 1, 1, -0.5f));
  const MeshHandle far_quad = mesh(rect(-1, -1, 1, 1, 0.5f));
  const int x = kW / 2, y = kH / 2;

  ASSERT_TRUE(device().clear());
  draw(near_quad, BuiltinProgram::kUnlitColor, {.color = rgba8(255, 0, 0)});
  draw(far_quad, BuiltinProgram::kUnlitColor, {.color = rgba8(0, 255, 0)});
  EXPECT_EQ(bgra_at(read(), x, y), bgra(0, 0, 255)) << "the far quad was drawn over the near one";

  ASSERT_TRUE(device().clear());
  draw(near_quad, BuiltinProgram::kUnlitColor, {.color = rgba8(255, 0, 0)});
  draw(far_quad, BuiltinProgram::kUnlitColor, {.color = rgba8(0, 255, 0), .depth_test = false});
  EXPECT_EQ(bgra_at(read(), x, y), bgra(0, 255, 0)) << "depth_test = false must draw regardless";

  ASSERT_TRUE(device().clear());
  draw(near_quad, BuiltinProgram::kUnlitColor, {.color = rgba8(255, 0, 0), .depth_write = false});
  draw(far_quad, BuiltinProgram::kUnlitColor, {.color = rgba8(0, 255, 0)});
  EXPECT_EQ(bgra_at(read(), x, y), bgra(0, 255, 0)) << "depth_write = false must leave the depth buffer";

  ASSERT_TRUE(device().clear({.color = rgba8(9, 9, 9), .depth = 0.0f}));  // everything is behind
  draw(near_quad, BuiltinProgram::kUnlitColor, {.color = rgba8(255, 0, 0)});
  EXPECT_EQ(bgra_at(read(), x, y), bgra(9, 9, 9));
}

TEST_F(EglDeviceTest, BlendingMixesByAlpha) {
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  const MeshHandle quad = mesh(rect(-1, -1, 1, 1));
  draw(quad, BuiltinProgram::kUnlitColor, {.color = Eigen::Vector4f(1, 1, 1, 0.2f), .blend = true});
  cv::Mat image = read();
  expect_near_gray(image, kW / 2, kH / 2, 51);             // 0.2 * 255 + 0.8 * 0
  EXPECT_EQ(image.at<cv::Vec4b>(kH / 2, kW / 2)[3], 255);  // alpha: 0.2 + 1 * (1 - 0.2)
  ASSERT_TRUE(device().clear({.clear_color = false}));     // depth only: the blended grey stays
  draw(quad, BuiltinProgram::kUnlitColor, {.color = Eigen::Vector4f(1, 1, 1, 0.2f)});
  image = read();
  EXPECT_EQ(bgra_at(image, kW / 2, kH / 2), bgra(255, 255, 255, 51));  // no blending: replaced
}

TEST_F(EglDeviceTest, LambertFollowsTheDocumentedLight) {
  const MeshHandle quad = mesh(rect(-1, -1, 1, 1));  // normals (0, 0, 1): facing the camera
  const auto& l = kLambertLightDirectionEye;
  auto expected = [&](float n_dot_l) {
    return static_cast<int>(std::lround(255.0f * (kLambertAmbient + (1.0f - kLambertAmbient) * std::max(n_dot_l, 0.0f))));
  };
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kLambert, {});
  expect_near_gray(read(), kW / 2, kH / 2, expected(l[2]));

  // The normal is taken to eye space by model_view: a uniform scale changes nothing...
  DrawParams scaled;
  scaled.model_view = Eigen::Matrix4f::Identity() * 3.0f;
  scaled.model_view(3, 3) = 1.0f;
  ASSERT_TRUE(device().clear());  // the previous draw filled the depth buffer
  draw(quad, BuiltinProgram::kLambert, scaled);
  expect_near_gray(read(), kW / 2, kH / 2, expected(l[2]));
  // ...a quarter turn about +Y sends the normal to +X...
  DrawParams turned;
  const float half_pi = std::numbers::pi_v<float> / 2.0f;
  turned.model_view.topLeftCorner<3, 3>() = Eigen::AngleAxisf(half_pi, Eigen::Vector3f::UnitY()).toRotationMatrix();
  ASSERT_TRUE(device().clear());  // the previous draw filled the depth buffer
  draw(quad, BuiltinProgram::kLambert, turned);
  expect_near_gray(read(), kW / 2, kH / 2, expected(l[0]));
  // ...and a half turn away from the light leaves the ambient term, tinted by u_color.
  DrawParams away;
  away.model_view.topLeftCorner<3, 3>() = Eigen::AngleAxisf(2 * half_pi, Eigen::Vector3f::UnitY()).toRotationMatrix();
  away.color = Eigen::Vector4f(1, 1, 1, 1);
  ASSERT_TRUE(device().clear());  // the previous draw filled the depth buffer
  draw(quad, BuiltinProgram::kLambert, away);
  expect_near_gray(read(), kW / 2, kH / 2, expected(-l[2]));
}

TEST_F(EglDeviceTest, VertexColoursMultiplyTheDrawColour) {
  MeshData quad = rect(-1, -1, 1, 1);
  quad.colors.resize(4, 4);
  quad.colors.rowwise() = Eigen::RowVector4f(1, 0, 1, 1);
  const MeshHandle m = mesh(quad);
  ASSERT_TRUE(device().clear());
  draw(m, BuiltinProgram::kUnlitColor, {.color = Eigen::Vector4f(0.2f, 1, 1, 1)});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 2), bgra(255, 0, 51));
  VertexColors green(4, 4);
  green.rowwise() = Eigen::RowVector4f(0, 1, 0, 1);
  ASSERT_TRUE(device().update_colors(m, green));
  ASSERT_TRUE(device().clear());  // the previous draw filled the depth buffer
  draw(m, BuiltinProgram::kUnlitColor, {});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 2), bgra(0, 255, 0));
}

TEST_F(EglDeviceTest, UpdatedUvsResampleTheTexture) {
  // The 2 x 2 texture of ATexturedQuadSamplesEachTexelInPlace: red, green over blue, white.
  cv::Mat texels(2, 2, CV_8UC3);
  texels.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  texels.at<cv::Vec3b>(0, 1) = {0, 255, 0};
  texels.at<cv::Vec3b>(1, 0) = {255, 0, 0};
  texels.at<cv::Vec3b>(1, 1) = {255, 255, 255};
  const TextureHandle t = device().create_texture(texels, {.filter = TextureFilter::kNearest}).value();
  const MeshHandle quad = mesh(rect(-1, -1, 1, 1));
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kTextured, {.texture = t});
  EXPECT_EQ(bgra_at(read(), kW / 4, kH / 4), bgra(0, 0, 255));  // as created: red at the top left
  // Every corner at the centre of the green texel: the whole quad turns green.
  VertexUvs green(4, 2);
  green.rowwise() = Eigen::RowVector2f(0.75f, 0.25f);
  ASSERT_TRUE(device().update_uvs(quad, green));
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kTextured, {.texture = t});
  cv::Mat image = read();
  for (const auto& [x, y] : {std::pair{kW / 4, kH / 4}, {3 * kW / 4, kH / 4}, {kW / 4, 3 * kH / 4}, {3 * kW / 4, 3 * kH / 4}}) {
    EXPECT_EQ(bgra_at(image, x, y), bgra(0, 255, 0)) << "at (" << x << ", " << y << ")";
  }
  // Mirrored and upside down (u -> 1 - u, v -> 1 - v): white now at the top left, red at the bottom right.
  VertexUvs turned(4, 2);
  turned << 1, 0, 0, 0, 0, 1, 1, 1;
  ASSERT_TRUE(device().update_uvs(quad, turned));
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kTextured, {.texture = t});
  image = read();
  EXPECT_EQ(bgra_at(image, kW / 4, kH / 4), bgra(255, 255, 255));
  EXPECT_EQ(bgra_at(image, 3 * kW / 4, kH / 4), bgra(255, 0, 0));
  EXPECT_EQ(bgra_at(image, kW / 4, 3 * kH / 4), bgra(0, 255, 0));
  EXPECT_EQ(bgra_at(image, 3 * kW / 4, 3 * kH / 4), bgra(0, 0, 255));
  // The positions and the other attributes are untouched: the quad still covers the whole target.
  EXPECT_EQ(bgra_at(image, 0, 0), bgra(255, 255, 255));
  EXPECT_EQ(bgra_at(image, kW - 1, kH - 1), bgra(0, 0, 255));
}

TEST_F(EglDeviceTest, TheUnitQuadShowsATextureUprightInAPixelRectangle) {
  cv::Mat texels(2, 2, CV_8UC3);  // red, green over blue, white
  texels.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  texels.at<cv::Vec3b>(0, 1) = {0, 255, 0};
  texels.at<cv::Vec3b>(1, 0) = {255, 0, 0};
  texels.at<cv::Vec3b>(1, 1) = {255, 255, 255};
  const TextureHandle t = device().create_texture(texels, {.filter = TextureFilter::kNearest}).value();
  // Pixels (x right, y down) onto the rectangle of columns [8, 40) and rows [4, 28).
  const Eigen::Matrix4f pixels = orthographic(0, kW, kH, 0, -1, 1);
  ASSERT_TRUE(device().clear());
  draw(mesh(unit_quad()), BuiltinProgram::kTextured, {.mvp = pixels * quad_to_rect(8, 4, 32, 24), .texture = t});
  const cv::Mat image = read();
  EXPECT_EQ(bgra_at(image, 8, 4), bgra(0, 0, 255));  // the top-left texel at the top left
  EXPECT_EQ(bgra_at(image, 39, 4), bgra(0, 255, 0));
  EXPECT_EQ(bgra_at(image, 8, 27), bgra(255, 0, 0));
  EXPECT_EQ(bgra_at(image, 39, 27), bgra(255, 255, 255));
  EXPECT_EQ(bgra_at(image, 7, 10), bgra(0, 0, 0));  // nothing outside the rectangle
  EXPECT_EQ(bgra_at(image, 40, 10), bgra(0, 0, 0));
  EXPECT_EQ(bgra_at(image, 20, 3), bgra(0, 0, 0));
  EXPECT_EQ(bgra_at(image, 20, 28), bgra(0, 0, 0));
}

TEST_F(EglDeviceTest, PointsLandOnThePixelsTheIntrinsicsPredict) {
  // Eye-space points placed so that a pinhole camera sees them at chosen pixel centres; drawn as
  // 3-pixel points they must light exactly that pixel and its 8 neighbours. This pins the pixel
  // centre and y-down conventions of perspective_from_intrinsics() and read_pixels() together.
  const float fx = 50, fy = 40, cx = 30.25f, cy = 20.5f, depth = 2.0f;
  const int targets[3][2] = {{10, 7}, {50, 40}, {33, 4}};  // (column u, row v)
  MeshData pts;
  pts.primitive = Primitive::kPoints;
  pts.positions.resize(3, 3);
  for (int i = 0; i < 3; ++i) {
    const float u = static_cast<float>(targets[i][0]), v = static_cast<float>(targets[i][1]);
    pts.positions.row(i) << (u - cx) * depth / fx, -(v - cy) * depth / fy, -depth;
  }
  ASSERT_TRUE(device().clear());
  draw(mesh(pts), BuiltinProgram::kUnlitColor, {.mvp = perspective_from_intrinsics(fx, fy, cx, cy, kW, kH, 0.1f, 10.0f), .point_size = 3.0f});
  const cv::Mat image = read();
  for (const auto& t : targets) {
    const int u = t[0], v = t[1];
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        EXPECT_EQ(bgra_at(image, u + dx, v + dy), bgra(255, 255, 255)) << "near target (" << u << ", " << v << ")";
      }
    }
    EXPECT_EQ(bgra_at(image, u + 2, v), bgra(0, 0, 0, 255)) << "right of (" << u << ", " << v << ")";
    EXPECT_EQ(bgra_at(image, u, v - 2), bgra(0, 0, 0, 255)) << "above (" << u << ", " << v << ")";
  }
}

TEST_F(EglDeviceTest, WireframeDrawsEdgesOnly) {
  const MeshHandle quad = mesh(rect(-0.5f, -0.5f, 0.5f, 0.5f));
  // NDC (0.25, -0.2) lies inside the lower-right triangle, about 10 pixels from each edge.
  const int x = static_cast<int>((0.25f + 1) / 2 * kW), y = static_cast<int>((1 - -0.2f) / 2 * kH);
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kUnlitColor, {.fill = FillMode::kWireframe});
  const cv::Mat image = read();
  EXPECT_EQ(bgra_at(image, x, y), bgra(0, 0, 0, 255));
  // The bottom edge, NDC y = -0.5, falls on the boundary between rows 35 and 36.
  const bool edge = bgra_at(image, kW / 2, 35) == bgra(255, 255, 255) || bgra_at(image, kW / 2, 36) == bgra(255, 255, 255);
  EXPECT_TRUE(edge) << "no edge pixel in column " << kW / 2 << " near row 36";
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kUnlitColor, {});
  EXPECT_EQ(bgra_at(read(), x, y), bgra(255, 255, 255));  // solid fill covers it
}

TEST_F(EglDeviceTest, LineMeshesDrawThroughPixelCentres) {
  // A horizontal segment through the centres of row 10: NDC y = 1 - 2 * (10 + 0.5) / H.
  const float y = 1.0f - 2.0f * 10.5f / kH;
  MeshData line;
  line.primitive = Primitive::kLines;
  line.positions.resize(2, 3);
  line.positions << -1, y, 0, 1, y, 0;
  ASSERT_TRUE(device().clear());
  draw(mesh(line), BuiltinProgram::kUnlitColor, {});
  const cv::Mat image = read();
  for (int x = 4; x < kW - 4; ++x) EXPECT_EQ(bgra_at(image, x, 10), bgra(255, 255, 255)) << "column " << x;
  expect_rows(image, 0, 9, bgra(0, 0, 0));
  expect_rows(image, 12, kH, bgra(0, 0, 0));
}

TEST_F(EglDeviceTest, BackFacesAreCulledOnRequest) {
  MeshData clockwise = rect(-1, -1, 1, 1);
  clockwise.indices = {0, 2, 1, 0, 3, 2};
  const MeshHandle m = mesh(clockwise);
  ASSERT_TRUE(device().clear());
  draw(m, BuiltinProgram::kUnlitColor, {.cull_back_faces = true});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 3), bgra(0, 0, 0));
  draw(m, BuiltinProgram::kUnlitColor, {.cull_back_faces = false});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 3), bgra(255, 255, 255));
}

TEST_F(EglDeviceTest, UpdatedPositionsMoveTheMesh) {
  MeshData tri = top_half_triangle();
  const MeshHandle m = mesh(tri);
  ASSERT_TRUE(device().clear());
  draw(m, BuiltinProgram::kUnlitColor, {.color = rgba8(0, 0, 200)});
  expect_rows(read(), 0, kH / 2, bgra(200, 0, 0));
  VertexPositions flipped = tri.positions;
  flipped.col(1) *= -1.0f;  // now the bottom half
  ASSERT_TRUE(device().update_positions(m, flipped));
  ASSERT_TRUE(device().clear());
  draw(m, BuiltinProgram::kUnlitColor, {.color = rgba8(0, 0, 200)});
  const cv::Mat image = read();
  expect_rows(image, 0, kH / 2, bgra(0, 0, 0));
  expect_rows(image, kH / 2, kH, bgra(200, 0, 0));
}

TEST_F(EglDeviceTest, ACameraLooksDownMinusZ) {
  // A unit quad at the world origin, a camera on +Z looking at it: it is centred and visible; the
  // same camera turned around (looking toward +Z) sees nothing.
  const MeshHandle quad = mesh(rect(-0.5f, -0.5f, 0.5f, 0.5f));
  const Eigen::Matrix4f proj = perspective(1.0f, static_cast<float>(kW) / kH, 0.1f, 10.0f);
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kUnlitColor, {.mvp = proj * look_at({0, 0, 3}, {0, 0, 0}, {0, 1, 0})});
  cv::Mat image = read();
  EXPECT_EQ(bgra_at(image, kW / 2, kH / 2), bgra(255, 255, 255));
  EXPECT_EQ(bgra_at(image, 1, 1), bgra(0, 0, 0));
  ASSERT_TRUE(device().clear());
  draw(quad, BuiltinProgram::kUnlitColor, {.mvp = proj * look_at({0, 0, 3}, {0, 0, 6}, {0, 1, 0})});
  EXPECT_EQ(bgra_at(read(), kW / 2, kH / 2), bgra(0, 0, 0));
}

}  // namespace
}  // namespace avateer::render
