// GPU skinning on a real GL (EGL surfaceless, llvmpipe): skin_positions() through transform
// feedback against the test's double-precision CPU reference, skinned draws against the
// CPU-skinned mesh drawn with the unskinned programs, and the checks of skinned draws. Skips when
// no OpenGL context can be made (see gl_fixture.h).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "avateer/render/camera.h"
#include "gl_fixture.h"
#include "skinning_test_support.h"

namespace avateer::render {
namespace {

using render::testing::bgra;
using render::testing::bgra_at;
using render::testing::EglDeviceTest;
using render::testing::expect_rows;
using render::testing::max_abs_diff;
using render::testing::random_rigid_bones;
using render::testing::rect;
using render::testing::rgba8;
using render::testing::skin_normals_reference;
using render::testing::skin_reference;
using render::testing::skinned_grid;
using render::testing::translation;

constexpr int kW = EglDeviceTest::kWidth;
constexpr int kH = EglDeviceTest::kHeight;

std::vector<Eigen::Matrix4f> identities(std::size_t n) { return std::vector<Eigen::Matrix4f>(n, Eigen::Matrix4f::Identity()); }

// An NDC rectangle with every vertex bound to `joint` with weight 1 (the other slots joint 0, weight 0).
MeshData skinned_rect(float x0, float y0, float x1, float y1, std::uint16_t joint) {
  MeshData m = rect(x0, y0, x1, y1);
  m.joints = VertexJoints::Zero(4, 4);
  m.joints.col(0).setConstant(joint);
  m.weights = VertexWeights::Zero(4, 4);
  m.weights.col(0).setOnes();
  return m;
}

// The number of pixels where some channel of two CV_8UC4 images differs by more than `tolerance`.
int pixels_differing(const cv::Mat& a, const cv::Mat& b, int tolerance) {
  int count = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      const cv::Vec4b p = a.at<cv::Vec4b>(y, x), q = b.at<cv::Vec4b>(y, x);
      for (int c = 0; c < 4; ++c) {
        if (std::abs(p[c] - q[c]) > tolerance) {
          ++count;
          break;
        }
      }
    }
  }
  return count;
}

int pixels_not(const cv::Mat& image, const cv::Vec4b& background) {
  int count = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) count += image.at<cv::Vec4b>(y, x) != background;
  }
  return count;
}

// --- (a), (b): skin_positions() on the GPU ---

TEST_F(EglDeviceTest, SkinPositionsWithIdentityBonesGiveTheBindPose) {
  const MeshData one_joint = skinned_rect(-0.5f, -0.25f, 0.75f, 0.5f, 2);
  auto exact = device().skin_positions(mesh(one_joint), identities(3));
  ASSERT_TRUE(exact) << exact.error().message();
  EXPECT_EQ(*exact, one_joint.positions);  // weights (1, 0, 0, 0): no rounding at all

  std::mt19937 rng(3);
  const MeshData grid = skinned_grid(12, 9, rng);
  auto skinned = device().skin_positions(mesh(grid), identities(9));
  ASSERT_TRUE(skinned) << skinned.error().message();
  ASSERT_EQ(skinned->rows(), grid.positions.rows());
  EXPECT_LT(max_abs_diff(*skinned, grid.positions), 1e-6f);  // weights sum to 1 up to rounding
}

TEST_F(EglDeviceTest, SkinPositionsMatchTheCpuReferenceForRandomRigidBones) {
  std::mt19937 rng(2024);
  auto null = Device::create({.backend = Backend::kNull});
  ASSERT_TRUE(null) << null.error().message();
  for (int trial = 0; trial < 8; ++trial) {
    const MeshData grid = skinned_grid(20, 16, rng);  // 441 vertices
    const std::vector<Eigen::Matrix4f> bones = random_rigid_bones(16, rng);
    auto gpu = device().skin_positions(mesh(grid), bones);
    ASSERT_TRUE(gpu) << gpu.error().message();
    const VertexPositions reference = skin_reference(grid, bones);
    EXPECT_LT(max_abs_diff(*gpu, reference), 1e-5f) << "trial " << trial;
    // The null backend's CPU skinning agrees with the GPU too.
    auto cpu = null->skin_positions(null->create_mesh(grid).value(), bones);
    ASSERT_TRUE(cpu) << cpu.error().message();
    EXPECT_LT(max_abs_diff(*gpu, *cpu), 1e-5f) << "trial " << trial;
  }
}

TEST_F(EglDeviceTest, SkinPositionsReadEveryOneOfTheMaxBones) {
  // 256 distinct bones, joints spread over all of them: the whole std140 array lines up.
  std::mt19937 rng(99);
  const MeshData grid = skinned_grid(40, static_cast<int>(kMaxBones), rng);  // 1681 vertices
  ASSERT_EQ(grid.joints.maxCoeff(), kMaxBones - 1);
  const std::vector<Eigen::Matrix4f> bones = random_rigid_bones(kMaxBones, rng);
  auto gpu = device().skin_positions(mesh(grid), bones);
  ASSERT_TRUE(gpu) << gpu.error().message();
  EXPECT_LT(max_abs_diff(*gpu, skin_reference(grid, bones)), 1e-5f);
}

TEST_F(EglDeviceTest, SkinPositionsFollowUpdatesAndLeaveTheFramebufferAlone) {
  ASSERT_TRUE(device().clear({.color = rgba8(10, 20, 30)}));
  const MeshHandle m = mesh(skinned_rect(-1, -1, 1, 1, 1));
  VertexPositions moved(4, 3);
  moved << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5f;
  ASSERT_TRUE(device().update_positions(m, moved));
  const VertexPositions skinned = device().skin_positions(m, {Eigen::Matrix4f::Identity(), translation(2, -1, 4)}).value();
  VertexPositions expected = moved;
  expected.rowwise() += Eigen::RowVector3f(2, -1, 4);
  EXPECT_EQ(skinned, expected);
  expect_rows(read(), 0, kH, bgra(30, 20, 10));  // rasterizer discarded: nothing drawn
  // Ordinary drawing goes on afterwards.
  draw(mesh(rect(-1, -1, 1, 1)), BuiltinProgram::kUnlitColor, {.color = rgba8(0, 200, 0)});
  expect_rows(read(), 0, kH, bgra(0, 200, 0));
}

// --- (c): skinned draws put pixels where the CPU-skinned mesh would be ---

TEST_F(EglDeviceTest, ABoneTranslatesAQuadsPixels) {
  // The quad sits left of centre (columns 8..23 of 64); bone 1 moves it right by 1 NDC unit (32
  // columns) to columns 40..55. Rows 18..29 of 48 in both cases.
  const MeshHandle m = mesh(skinned_rect(-0.75f, -0.25f, -0.25f, 0.25f, 1));
  const std::vector<Eigen::Matrix4f> bones = {Eigen::Matrix4f::Identity(), translation(1, 0, 0)};
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(m, BuiltinProgram::kSkinnedLambert, {.bones = bones});
  const cv::Mat moved = read();
  // Lambert on a normal facing the camera: 255 * (0.25 + 0.75 * 0.64) = 186.15.
  EXPECT_EQ(bgra_at(moved, 48, 24), bgra(186, 186, 186));
  EXPECT_EQ(bgra_at(moved, 40, 18), bgra(186, 186, 186));
  EXPECT_EQ(bgra_at(moved, 55, 29), bgra(186, 186, 186));
  EXPECT_EQ(bgra_at(moved, 16, 24), bgra(0, 0, 0));  // where the bind pose would be
  EXPECT_EQ(bgra_at(moved, 39, 24), bgra(0, 0, 0));
  EXPECT_EQ(bgra_at(moved, 56, 24), bgra(0, 0, 0));
  EXPECT_EQ(pixels_not(moved, cv::Vec4b(0, 0, 0, 255)), 16 * 12);

  // With identity bones it draws in the bind pose, exactly as kLambert draws the unskinned quad.
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(m, BuiltinProgram::kSkinnedLambert, {.bones = identities(2)});
  const cv::Mat bind = read();
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(mesh(rect(-0.75f, -0.25f, -0.25f, 0.25f)), BuiltinProgram::kLambert, {});
  EXPECT_EQ(pixels_differing(bind, read(), 0), 0);
  EXPECT_EQ(bgra_at(bind, 16, 24), bgra(186, 186, 186));
}

// A gently bent sheet seen in perspective: bone 1 turns the right half about +Y around x = 0 and
// lifts it; the weights fade from bone 0 to bone 1 across the middle.
struct BentSheet {
  MeshData mesh;
  std::vector<Eigen::Matrix4f> bones;
  DrawParams params;
};

BentSheet bent_sheet() {
  std::mt19937 rng(5);
  BentSheet s;
  s.mesh = skinned_grid(16, 2, rng);
  for (Eigen::Index i = 0; i < s.mesh.positions.rows(); ++i) {
    const float x = s.mesh.positions(i, 0);
    const float w1 = 1.0f / (1.0f + std::exp(-6.0f * x));
    s.mesh.joints.row(i) << 0, 1, 0, 0;
    s.mesh.weights.row(i) << 1.0f - w1, w1, 0, 0;
  }
  Eigen::Matrix4f turn = Eigen::Matrix4f::Identity();
  turn.topLeftCorner<3, 3>() = Eigen::AngleAxisf(0.7f, Eigen::Vector3f::UnitY()).toRotationMatrix();
  s.bones = {Eigen::Matrix4f::Identity(), translation(0, 0.2f, 0) * turn};
  const Eigen::Matrix4f view = look_at({0.3f, 0.4f, 3.2f}, {0, 0, 0}, {0, 1, 0});
  s.params.model_view = view;
  s.params.mvp = perspective(0.9f, static_cast<float>(kW) / kH, 0.1f, 10.0f) * view;
  s.params.color = rgba8(255, 220, 180);
  s.params.bones = s.bones;
  return s;
}

TEST_F(EglDeviceTest, ASkinnedDrawMatchesTheCpuSkinnedMeshDrawnUnskinned) {
  const BentSheet s = bent_sheet();
  MeshData cpu = s.mesh;
  cpu.positions = skin_reference(s.mesh, s.bones);
  cpu.normals = skin_normals_reference(s.mesh, s.bones);
  cpu.joints.resize(0, 4);
  cpu.weights.resize(0, 4);

  const cv::Vec4b background(0, 0, 0, 255);
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(mesh(s.mesh), BuiltinProgram::kSkinnedLambert, s.params);
  const cv::Mat gpu = read();
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  DrawParams unskinned = s.params;
  unskinned.bones.clear();
  draw(mesh(cpu), BuiltinProgram::kLambert, unskinned);
  const cv::Mat reference = read();

  const int covered = pixels_not(reference, background);
  EXPECT_GT(covered, kW * kH / 5) << "the sheet should fill a good part of the picture";
  // Same pixels covered, the same shade within GL's rounding (the positions agree to ~1e-7, so a
  // pixel centre on an edge could in principle flip; none does here).
  EXPECT_EQ(pixels_not(gpu, background), covered);
  EXPECT_EQ(pixels_differing(gpu, reference, 1), 0);
  // And the bend shows: the unskinned sheet covers different pixels.
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(mesh(s.mesh), BuiltinProgram::kLambert, unskinned);
  EXPECT_GT(pixels_differing(read(), reference, 1), kW * kH / 20);
}

TEST_F(EglDeviceTest, TheSkinnedTexturedProgramIsLambertTimesTheTexture) {
  const BentSheet s = bent_sheet();
  const MeshHandle m = mesh(s.mesh);
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(m, BuiltinProgram::kSkinnedLambert, s.params);
  const cv::Mat lambert = read();

  DrawParams white = s.params;
  white.texture = device().create_texture(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(255))).value();
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(m, BuiltinProgram::kSkinnedTextured, white);
  EXPECT_EQ(pixels_differing(read(), lambert, 0), 0);

  DrawParams red = s.params;
  red.texture = device().create_texture(cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 255))).value();  // BGR
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(m, BuiltinProgram::kSkinnedTextured, red);
  cv::Mat expected = lambert.clone();
  for (int y = 0; y < expected.rows; ++y) {
    for (int x = 0; x < expected.cols; ++x) {
      cv::Vec4b& p = expected.at<cv::Vec4b>(y, x);
      p[0] = p[1] = 0;  // blue and green gone, red and alpha kept
    }
  }
  EXPECT_EQ(pixels_differing(read(), expected, 0), 0);
}

// --- (d): refused draws and programs ---

TEST_F(EglDeviceTest, RefusedSkinnedDrawsLeaveTheFrameUntouched) {
  ASSERT_TRUE(device().clear({.color = rgba8(1, 2, 3)}));
  const ProgramHandle skinned = device().builtin_program(BuiltinProgram::kSkinnedLambert);
  const MeshHandle m = mesh(skinned_rect(-1, -1, 1, 1, 3));

  const Status missing = device().draw(m, skinned, {});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().field(), "params.bones");
  const Status too_many = device().draw(m, skinned, {.bones = identities(kMaxBones + 1)});
  ASSERT_FALSE(too_many);
  EXPECT_EQ(too_many.error().field(), "params.bones");
  const Status out_of_range = device().draw(m, skinned, {.bones = identities(3)});
  ASSERT_FALSE(out_of_range);
  EXPECT_EQ(out_of_range.error().field(), "params.bones");
  EXPECT_NE(out_of_range.error().what().find("joint index 3"), std::string::npos) << out_of_range.error().message();
  const Status no_skin = device().draw(mesh(rect(-1, -1, 1, 1)), skinned, {.bones = identities(4)});
  ASSERT_FALSE(no_skin);
  EXPECT_EQ(no_skin.error().field(), "mesh.joints");
  auto readback = device().skin_positions(mesh(rect(-1, -1, 1, 1)), identities(4));
  ASSERT_FALSE(readback);
  EXPECT_EQ(readback.error().field(), "mesh.joints");
  EXPECT_FALSE(device().skin_positions(m, identities(3)));

  expect_rows(read(), 0, kH, bgra(3, 2, 1));
  EXPECT_EQ(device().stats().draws, 0u);
}

TEST_F(EglDeviceTest, AllFiveBuiltInProgramsCompile) { EXPECT_EQ(device().stats().programs, 5u); }

TEST_F(EglDeviceTest, ACustomBonesBlockMustBeTheSharedOne) {
  const std::string fragment = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
  const ProgramSource small{"small_bones",
                            "#version 330 core\nin vec3 a_position;\n"
                            "layout(std140) uniform Bones { mat4 u_bones[64]; };\n"
                            "void main() { gl_Position = u_bones[0] * vec4(a_position, 1.0); }\n",
                            fragment};
  auto p = device().create_program(small);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().field(), "Bones");
  EXPECT_NE(p.error().what().find("16384 bytes, found 4096"), std::string::npos) << p.error().message();

  const ProgramSource float_joints{"float_joints",
                                   "#version 330 core\nin vec3 a_position;\nin vec4 a_joints;\n"
                                   "void main() { gl_Position = vec4(a_position + a_joints.xyz, 1.0); }\n",
                                   fragment};
  auto f = device().create_program(float_joints);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().field(), "a_joints");

  // ivec4 joints work too: this one moves each vertex by its first joint's translation only.
  const ProgramSource first_joint{"first_joint",
                                  "#version 330 core\nin vec3 a_position;\nin ivec4 a_joints;\n"
                                  "layout(std140) uniform Bones { mat4 u_bones[256]; };\n"
                                  "void main() { gl_Position = u_bones[a_joints.x] * vec4(a_position, 1.0); }\n",
                                  fragment};
  auto j = device().create_program(first_joint);
  ASSERT_TRUE(j) << j.error().message();
  const MeshHandle m = mesh(skinned_rect(-1, -1, 1, 0, 1));  // the bottom half...
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  ASSERT_TRUE(device().draw(m, *j, {.bones = {Eigen::Matrix4f::Identity(), translation(0, 1, 0)}}));
  const cv::Mat image = read();
  expect_rows(image, 0, kH / 2, bgra(255, 255, 255));  // ...moved to the top half
  expect_rows(image, kH / 2, kH, bgra(0, 0, 0));
}

}  // namespace
}  // namespace avateer::render
