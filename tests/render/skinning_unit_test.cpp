// Skinning without a GPU: the skin's mesh checks, the skinned built-in programs' interface, the
// checks of skinned draws and skin_positions() on the null backend, the call log, and the null
// backend's CPU skinning against the test's own double-precision reference.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <string>

#include "avateer/render/device.h"
#include "render_test_support.h"
#include "skinning_test_support.h"

namespace avateer::render {
namespace {

using render::testing::max_abs_diff;
using render::testing::random_rigid_bones;
using render::testing::rect;
using render::testing::skin_reference;
using render::testing::skinned_grid;
using render::testing::translation;

Device null_device() {
  auto d = Device::create({.backend = Backend::kNull, .width = 64, .height = 48});
  EXPECT_TRUE(d) << d.error().message();
  return std::move(d.value());
}

// rect() with every vertex bound to `joint` with weight 1.
MeshData skinned_rect(std::uint16_t joint) {
  MeshData m = rect(-0.5f, -0.5f, 0.5f, 0.5f);
  m.joints = VertexJoints::Zero(4, 4);
  m.joints.col(0).setConstant(joint);
  m.weights = VertexWeights::Zero(4, 4);
  m.weights.col(0).setOnes();
  return m;
}

std::vector<Eigen::Matrix4f> identities(std::size_t n) { return std::vector<Eigen::Matrix4f>(n, Eigen::Matrix4f::Identity()); }

// --- MeshData ---

TEST(SkinnedMesh, AValidSkinPasses) {
  const Status s = validate_mesh(skinned_rect(3));
  EXPECT_TRUE(s) << s.error().message();
  std::mt19937 rng(1);
  const Status g = validate_mesh(skinned_grid(4, 6, rng));
  EXPECT_TRUE(g) << g.error().message();
}

TEST(SkinnedMesh, JointsAndWeightsComeTogether) {
  MeshData no_weights = skinned_rect(0);
  no_weights.weights.resize(0, 4);
  const Status a = validate_mesh(no_weights, "avatar.glb");
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(a.error().source(), "avatar.glb");
  EXPECT_EQ(a.error().field(), "weights");
  EXPECT_NE(a.error().what().find("both or neither"), std::string::npos) << a.error().message();

  MeshData no_joints = skinned_rect(0);
  no_joints.joints.resize(0, 4);
  const Status b = validate_mesh(no_joints);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().field(), "joints");
  EXPECT_NE(b.error().what().find("expected 4 rows"), std::string::npos) << b.error().message();
}

TEST(SkinnedMesh, WrongRowCountsAreNamed) {
  MeshData m = skinned_rect(0);
  m.joints = VertexJoints::Zero(3, 4);
  m.weights = VertexWeights::Zero(3, 4);
  const Status s = validate_mesh(m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "joints");
  EXPECT_NE(s.error().what().find("found 3"), std::string::npos) << s.error().message();
  m.joints = VertexJoints::Zero(4, 4);
  const Status w = validate_mesh(m);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().field(), "weights");
}

TEST(SkinnedMesh, WeightsMustBeFiniteAndNonNegative) {
  MeshData nan = skinned_rect(0);
  nan.weights(2, 1) = std::numeric_limits<float>::quiet_NaN();
  const Status a = validate_mesh(nan);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().field(), "weights[2][1]");
  EXPECT_NE(a.error().what().find("finite"), std::string::npos) << a.error().message();

  MeshData negative = skinned_rect(0);
  negative.weights(3, 2) = -0.25f;
  const Status b = validate_mesh(negative);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().field(), "weights[3][2]");
  EXPECT_NE(b.error().what().find(">= 0"), std::string::npos) << b.error().message();
  EXPECT_NE(b.error().what().find("-0.25"), std::string::npos) << b.error().message();

  MeshData zero = skinned_rect(0);  // all-zero weights are valid data (the vertex collapses)
  zero.weights.setZero();
  EXPECT_TRUE(validate_mesh(zero));
}

TEST(SkinnedMesh, MeshInfoKeepsTheLargestJointIndex) {
  Device d = null_device();
  MeshData m = skinned_rect(2);
  m.joints(1, 3) = 41;  // a weight-0 slot still counts: the shader reads it
  const MeshInfo info = d.mesh_info(d.create_mesh(m).value()).value();
  EXPECT_TRUE(info.has_skin);
  EXPECT_EQ(info.max_joint, 41);
  const MeshInfo plain = d.mesh_info(d.create_mesh(rect(-1, -1, 1, 1)).value()).value();
  EXPECT_FALSE(plain.has_skin);
  EXPECT_EQ(plain.max_joint, 0);
}

// --- The built-in programs ---

TEST(SkinnedPrograms, AreBuiltInAndShareOneSkinningSnippet) {
  Device d = null_device();
  EXPECT_EQ(d.stats().programs, 5u);
  EXPECT_TRUE(d.alive(d.builtin_program(BuiltinProgram::kSkinnedLambert)));
  EXPECT_TRUE(d.alive(d.builtin_program(BuiltinProgram::kSkinnedTextured)));
  EXPECT_STREQ(to_string(BuiltinProgram::kSkinnedLambert), "skinned_lambert");
  EXPECT_STREQ(to_string(BuiltinProgram::kSkinnedTextured), "skinned_textured");
  const std::string lambert = builtin_program_source(BuiltinProgram::kSkinnedLambert).vertex;
  const std::string textured = builtin_program_source(BuiltinProgram::kSkinnedTextured).vertex;
  // The snippet: from the a_joints declaration to the end of skin_normal(), identical in both.
  auto snippet = [](const std::string& s) {
    const std::size_t begin = s.find("layout(location = 4) in uvec4 a_joints;");
    const std::size_t end = s.find("}\n", s.find("vec3 skin_normal("));
    return begin == std::string::npos || end == std::string::npos ? std::string() : s.substr(begin, end - begin);
  };
  ASSERT_FALSE(snippet(lambert).empty()) << lambert;
  EXPECT_EQ(snippet(lambert), snippet(textured));
  EXPECT_NE(lambert.find("mat4 u_bones[" + std::to_string(kMaxBones) + "]"), std::string::npos) << lambert;
  EXPECT_NE(lambert.find("layout(std140) uniform Bones"), std::string::npos) << lambert;
  // The unskinned programs do not change.
  EXPECT_EQ(builtin_program_source(BuiltinProgram::kLambert).fragment, builtin_program_source(BuiltinProgram::kSkinnedLambert).fragment);
  EXPECT_EQ(builtin_program_source(BuiltinProgram::kLambert).vertex.find("u_bones"), std::string::npos);
}

// --- Skinned draws on the null backend ---

TEST(SkinnedDraw, NeedsAMeshWithASkin) {
  Device d = null_device();
  const MeshHandle plain = d.create_mesh(rect(-1, -1, 1, 1)).value();
  for (BuiltinProgram p : {BuiltinProgram::kSkinnedLambert, BuiltinProgram::kSkinnedTextured}) {
    const TextureHandle t = d.create_texture(cv::Mat(2, 2, CV_8UC4, cv::Scalar::all(255))).value();
    const Status s = d.draw(plain, d.builtin_program(p), {.texture = t, .bones = identities(1)});
    ASSERT_FALSE(s) << to_string(p);
    EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(s.error().field(), "mesh.joints");
    EXPECT_NE(s.error().what().find(to_string(p)), std::string::npos) << s.error().message();
  }
  EXPECT_EQ(d.stats().draws, 0u);
}

TEST(SkinnedDraw, NeedsOneToMaxBonesBones) {
  Device d = null_device();
  const MeshHandle m = d.create_mesh(skinned_rect(0)).value();
  const ProgramHandle skinned = d.builtin_program(BuiltinProgram::kSkinnedLambert);

  const Status none = d.draw(m, skinned, {});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().field(), "params.bones");
  EXPECT_NE(none.error().what().find("expected 1 to 256 bone matrices, found 0"), std::string::npos) << none.error().message();

  const Status too_many = d.draw(m, skinned, {.bones = identities(kMaxBones + 1)});
  ASSERT_FALSE(too_many);
  EXPECT_EQ(too_many.error().field(), "params.bones");
  EXPECT_NE(too_many.error().what().find("found 257"), std::string::npos) << too_many.error().message();

  std::vector<Eigen::Matrix4f> bad = identities(3);
  bad[1](2, 3) = std::numeric_limits<float>::infinity();
  const Status non_finite = d.draw(m, skinned, {.bones = bad});
  ASSERT_FALSE(non_finite);
  EXPECT_EQ(non_finite.error().field(), "params.bones[1]");

  EXPECT_TRUE(d.draw(m, skinned, {.bones = identities(1)}));
  EXPECT_TRUE(d.draw(m, skinned, {.bones = identities(kMaxBones)}));
  EXPECT_EQ(d.stats().draws, 2u);
}

TEST(SkinnedDraw, EveryJointIndexNeedsABone) {
  Device d = null_device();
  const MeshHandle m = d.create_mesh(skinned_rect(3)).value();
  const ProgramHandle skinned = d.builtin_program(BuiltinProgram::kSkinnedLambert);
  const Status s = d.draw(m, skinned, {.bones = identities(3)});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "params.bones");
  EXPECT_NE(s.error().what().find("joint index 3"), std::string::npos) << s.error().message();
  EXPECT_NE(s.error().what().find("at least 4 bone matrices, found 3"), std::string::npos) << s.error().message();
  EXPECT_TRUE(d.draw(m, skinned, {.bones = identities(4)}));

  MeshData top = skinned_rect(0);  // the largest joint index the format allows
  top.joints(0, 0) = kMaxBones - 1;
  EXPECT_TRUE(d.draw(d.create_mesh(top).value(), skinned, {.bones = identities(kMaxBones)}));
  top.joints(0, 0) = kMaxBones;  // valid data, but never drawable with skinning
  const MeshHandle beyond = d.create_mesh(top).value();
  EXPECT_FALSE(d.draw(beyond, skinned, {.bones = identities(kMaxBones)}));
  EXPECT_TRUE(d.draw(beyond, d.builtin_program(BuiltinProgram::kLambert), {}));  // unskinned: fine
}

TEST(SkinnedDraw, TheTexturedProgramAlsoNeedsUvsAndATexture) {
  Device d = null_device();
  MeshData no_uvs = skinned_rect(0);
  no_uvs.uvs.resize(0, 2);
  const ProgramHandle textured = d.builtin_program(BuiltinProgram::kSkinnedTextured);
  const TextureHandle t = d.create_texture(cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(255))).value();
  const Status uvs = d.draw(d.create_mesh(no_uvs).value(), textured, {.texture = t, .bones = identities(1)});
  ASSERT_FALSE(uvs);
  EXPECT_EQ(uvs.error().field(), "mesh.uvs");
  const MeshHandle m = d.create_mesh(skinned_rect(0)).value();
  const Status tex = d.draw(m, textured, {.bones = identities(1)});
  ASSERT_FALSE(tex);
  EXPECT_EQ(tex.error().field(), "params.texture");
  EXPECT_TRUE(d.draw(m, textured, {.texture = t, .bones = identities(1)}));
}

TEST(SkinnedDraw, UnskinnedProgramsIgnoreBonesAndSkins) {
  Device d = null_device();
  const MeshHandle m = d.create_mesh(skinned_rect(9)).value();
  EXPECT_TRUE(d.draw(m, d.builtin_program(BuiltinProgram::kLambert), {}));
  EXPECT_TRUE(d.draw(m, d.builtin_program(BuiltinProgram::kUnlitColor), {.bones = identities(kMaxBones + 5)}));
}

TEST(SkinnedDraw, ACustomProgramIsCheckedByWhatItReads) {
  Device d = null_device();
  // Uses the Bones block but reads no joints: it needs bones, not a skin.
  const ProgramSource first_bone{"first_bone",
                                 "#version 330 core\nin vec3 a_position;\n"
                                 "layout(std140) uniform Bones { mat4 u_bones[256]; };\n"
                                 "void main() { gl_Position = u_bones[0] * vec4(a_position, 1.0); }\n",
                                 "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"};
  const ProgramHandle p = d.create_program(first_bone).value();
  const MeshHandle plain = d.create_mesh(rect(-1, -1, 1, 1)).value();
  EXPECT_FALSE(d.draw(plain, p, {}));
  EXPECT_TRUE(d.draw(plain, p, {.bones = identities(1)}));
  const MeshHandle skinned = d.create_mesh(skinned_rect(7)).value();
  EXPECT_TRUE(d.draw(skinned, p, {.bones = identities(1)}));  // its joints are not read
}

TEST(SkinnedDraw, IsRecordedWithItsBones) {
  Device d = null_device();
  const MeshHandle m = d.create_mesh(skinned_rect(2)).value();
  std::vector<Eigen::Matrix4f> bones = identities(3);
  bones[2] = translation(0.5f, 0, 0);
  ASSERT_TRUE(d.draw(m, d.builtin_program(BuiltinProgram::kSkinnedLambert), {.bones = bones}));
  ASSERT_TRUE(d.draw(m, d.builtin_program(BuiltinProgram::kLambert), {}));
  const std::vector<RecordedCall>& calls = d.recorded_calls();
  ASSERT_EQ(calls.size(), 3u);
  EXPECT_EQ(calls[1].kind, CallKind::kDraw);
  EXPECT_EQ(calls[1].bones, 3u);
  ASSERT_EQ(calls[1].draw.bones.size(), 3u);
  EXPECT_EQ(calls[1].draw.bones[2], bones[2]);
  EXPECT_EQ(calls[1].count, 6);
  EXPECT_EQ(calls[2].bones, 0u);
  // A refused skinned draw is not recorded.
  EXPECT_FALSE(d.draw(m, d.builtin_program(BuiltinProgram::kSkinnedLambert), {}));
  EXPECT_EQ(d.recorded_calls().size(), 3u);
}

// --- skin_positions() on the null backend: the CPU ---

TEST(NullSkinPositions, IdentityBonesGiveTheBindPose) {
  Device d = null_device();
  std::mt19937 rng(7);
  const MeshData grid = skinned_grid(6, 5, rng);
  const MeshHandle m = d.create_mesh(grid).value();
  auto skinned = d.skin_positions(m, identities(5));
  ASSERT_TRUE(skinned) << skinned.error().message();
  ASSERT_EQ(skinned->rows(), grid.positions.rows());
  EXPECT_LT(max_abs_diff(*skinned, grid.positions), 1e-6f);  // weights sum to 1 up to rounding
}

TEST(NullSkinPositions, MatchTheReferenceForRandomRigidBones) {
  Device d = null_device();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const MeshData grid = skinned_grid(8, 12, rng);
    const std::vector<Eigen::Matrix4f> bones = random_rigid_bones(12, rng);
    const MeshHandle m = d.create_mesh(grid).value();
    auto skinned = d.skin_positions(m, bones);
    ASSERT_TRUE(skinned) << skinned.error().message();
    EXPECT_LT(max_abs_diff(*skinned, skin_reference(grid, bones)), 1e-5f) << "trial " << trial;
  }
}

TEST(NullSkinPositions, FollowUpdatedPositions) {
  Device d = null_device();
  const MeshHandle m = d.create_mesh(skinned_rect(1)).value();
  const std::vector<Eigen::Matrix4f> bones = {Eigen::Matrix4f::Identity(), translation(1, 2, 3)};
  VertexPositions moved = VertexPositions::Zero(4, 3);
  moved(2, 0) = 10.0f;
  ASSERT_TRUE(d.update_positions(m, moved));
  const VertexPositions skinned = d.skin_positions(m, bones).value();
  VertexPositions expected = moved;
  expected.rowwise() += Eigen::RowVector3f(1, 2, 3);
  EXPECT_EQ(skinned, expected);
}

TEST(NullSkinPositions, AreCheckedAndRecorded) {
  Device d = null_device();
  const MeshHandle plain = d.create_mesh(rect(-1, -1, 1, 1)).value();
  auto no_skin = d.skin_positions(plain, identities(1));
  ASSERT_FALSE(no_skin);
  EXPECT_EQ(no_skin.error().source(), "render::Device::skin_positions");
  EXPECT_EQ(no_skin.error().field(), "mesh.joints");

  const MeshHandle m = d.create_mesh(skinned_rect(4)).value();
  auto none = d.skin_positions(m, {});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().field(), "bones");
  auto too_many = d.skin_positions(m, identities(kMaxBones + 1));
  ASSERT_FALSE(too_many);
  EXPECT_EQ(too_many.error().field(), "bones");
  auto out_of_range = d.skin_positions(m, identities(4));
  ASSERT_FALSE(out_of_range);
  EXPECT_EQ(out_of_range.error().field(), "bones");
  EXPECT_NE(out_of_range.error().what().find("joint index 4"), std::string::npos) << out_of_range.error().message();
  std::vector<Eigen::Matrix4f> nan = identities(5);
  nan[4](0, 0) = std::numeric_limits<float>::quiet_NaN();
  auto non_finite = d.skin_positions(m, nan);
  ASSERT_FALSE(non_finite);
  EXPECT_EQ(non_finite.error().field(), "bones[4]");

  d.clear_recorded_calls();
  ASSERT_TRUE(d.skin_positions(m, identities(5)));
  ASSERT_EQ(d.recorded_calls().size(), 1u);
  const RecordedCall& c = d.recorded_calls()[0];
  EXPECT_EQ(c.kind, CallKind::kSkinPositions);
  EXPECT_STREQ(to_string(c.kind), "skin_positions");
  EXPECT_EQ(c.id, m.id);
  EXPECT_EQ(c.count, 4);
  EXPECT_EQ(c.bones, 5u);
  EXPECT_EQ(d.stats().draws, 0u);  // not a draw

  ASSERT_TRUE(d.destroy(m));
  auto stale = d.skin_positions(m, identities(5));
  ASSERT_FALSE(stale);
  EXPECT_EQ(stale.error().field(), "mesh");
}

}  // namespace
}  // namespace avateer::render
