// AvatarScene (scene.h) through render's null backend: users added and removed, the layout, the
// default camera, one draw per part with the user's bones (GPU skinning) or CPU-skinned meshes,
// meshes uploaded once per asset, morph targets driven by FaceFrame weights; the capsule man; the
// HUD's counters, text and image; the contact sheet. No GPU, no data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "avateer/avatar_runtime/hud.h"
#include "avateer/avatar_runtime/scene.h"
#include "avateer/avatar_runtime/skinning.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/render/device.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonJoint;

render::Device null_device() {
  auto d = render::Device::create({.backend = render::Backend::kNull, .width = 320, .height = 240});
  EXPECT_TRUE(d) << d.error().message();
  return std::move(d.value());
}

std::shared_ptr<const Avatar> capsule() {
  static const std::shared_ptr<const Avatar> a = std::make_shared<const Avatar>(capsule_man_avatar());
  return a;
}

// The capsule man's bind joints as a tracked person facing the sensor would give them: avatar
// space turned back by 180 degrees about +Y (RetargetOptions::face_viewer turns it forward).
schema::SkeletonFrame bind_skeleton(const Avatar& a, std::uint64_t sequence = 0) {
  schema::SkeletonFrame f;
  f.user = "u";
  f.sequence = sequence;
  const RetargetRig rig = retarget_rig(a);
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3f p = rig.bind_positions[j].value();
    f.joints[j].position = Eigen::Vector3f(-p.x(), p.y(), -p.z());
    f.joints[j].confidence = 1;
  }
  return f;
}

std::vector<render::RecordedCall> calls_of(const render::Device& d, render::CallKind kind) {
  std::vector<render::RecordedCall> out;
  for (const auto& c : d.recorded_calls()) {
    if (c.kind == kind) out.push_back(c);
  }
  return out;
}

bool near_identity(const Eigen::Matrix4f& m, float tol = 1e-4f) { return (m - Eigen::Matrix4f::Identity()).cwiseAbs().maxCoeff() < tol; }

TEST(CapsuleMan, IsAHumanSizedSkinnedAvatarWithEveryJoint) {
  const Avatar& a = *capsule();
  EXPECT_EQ(a.source, "capsule-man");
  ASSERT_EQ(a.parts.size(), 1u);
  EXPECT_TRUE(a.unmapped.empty());
  for (int j = 0; j < kJointCount; ++j) EXPECT_TRUE(a.joint_nodes[j].has_value()) << j;
  const SkinnedPart& p = a.parts[0];
  ASSERT_TRUE(p.skin.has_value());
  EXPECT_GT(p.positions.rows(), 1000);
  for (Eigen::Index i = 0; i < p.weights.rows(); ++i) {
    ASSERT_NEAR(p.weights.row(i).sum(), 1.0f, 1e-6f) << i;
    ASSERT_LT(p.joints.row(i).maxCoeff(), kJointCount) << i;
  }
  EXPECT_NEAR(a.bind_bounds.max().y() - a.bind_bounds.min().y(), 1.75f, 0.05f);
  EXPECT_GT(a.bind_bounds.max().x(), 0.7f);  // T-pose arms along +-X
  // The bind pose skins to the bind vertices: every joint matrix is the identity.
  const AvatarPose bind = bind_pose(a);
  ASSERT_EQ(bind.joint_matrices.size(), 1u);
  for (const auto& m : bind.joint_matrices[0]) EXPECT_TRUE(near_identity(m));
  EXPECT_TRUE(prepare_retarget(retarget_rig(a)));
  // Its chin sits at the bottom front of the head, below the top of the avatar.
  EXPECT_GT(a.chin_anchor_bind(2, 3), 0.05f);
  EXPECT_GT(a.bind_bounds.max().y() - a.chin_anchor_bind(1, 3), 0.15f);
}

TEST(AvatarScene, AddsAndRemovesUsers) {
  AvatarScene scene;
  EXPECT_TRUE(scene.add_user("bob", capsule()));
  EXPECT_TRUE(scene.add_user("alice", capsule()));
  EXPECT_EQ(scene.user_count(), 2u);
  EXPECT_EQ(scene.user_names(), (std::vector<std::string>{"alice", "bob"}));
  Status dup = scene.add_user("bob", capsule());
  ASSERT_FALSE(dup);
  EXPECT_EQ(dup.error().field(), "user");
  EXPECT_FALSE(scene.add_user("", capsule()));
  EXPECT_FALSE(scene.add_user("carol", nullptr));
  Status unknown = scene.set_skeleton("nobody", schema::SkeletonFrame{});
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().what().find("nobody"), std::string::npos);
  EXPECT_TRUE(scene.remove_user("bob"));
  EXPECT_FALSE(scene.remove_user("bob"));
  EXPECT_FALSE(scene.has_user("bob"));
  EXPECT_EQ(scene.user_count(), 1u);
}

TEST(AvatarScene, LaysUsersOutSideBySideCentredOnTheOrigin) {
  SceneOptions o;
  o.user_gap = 0.5f;
  AvatarScene scene(o);
  for (const char* n : {"a", "b", "c"}) ASSERT_TRUE(scene.add_user(n, capsule()));
  const float width = capsule()->bind_bounds.sizes().x();
  const float xa = scene.user("a")->offset.x(), xb = scene.user("b")->offset.x(), xc = scene.user("c")->offset.x();
  EXPECT_NEAR(xb - xa, width + 0.5f, 1e-4f);
  EXPECT_NEAR(xc - xb, width + 0.5f, 1e-4f);
  EXPECT_NEAR(xb + capsule()->bind_bounds.center().x(), 0.0f, 1e-4f);  // the middle one in the middle
  // Removing the middle user closes the gap.
  ASSERT_TRUE(scene.remove_user("b"));
  EXPECT_NEAR(scene.user("c")->offset.x() - scene.user("a")->offset.x(), width + 0.5f, 1e-4f);
}

TEST(AvatarScene, TheDefaultCameraFramesEveryUser) {
  AvatarScene scene;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(scene.add_user("u" + std::to_string(i), capsule()));
  for (float aspect : {16.0f / 9.0f, 1.0f, 0.5f}) {
    const SceneCamera cam = scene.default_camera(aspect);
    const Eigen::AlignedBox3f box = scene.bounds();
    float widest = 0;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3f corner = box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c));
      const Eigen::Vector4f clip = cam.projection * cam.view * corner.homogeneous();
      ASSERT_GT(clip.w(), 0);
      const Eigen::Vector3f ndc = clip.head<3>() / clip.w();
      EXPECT_LE(std::abs(ndc.x()), 1.0f) << aspect;
      EXPECT_LE(std::abs(ndc.y()), 1.0f) << aspect;
      EXPECT_LE(std::abs(ndc.z()), 1.0f) << aspect;
      widest = std::max({widest, std::abs(ndc.x()), std::abs(ndc.y())});
    }
    EXPECT_GT(widest, 0.6f) << "the box should fill the picture, aspect " << aspect;
    EXPECT_GT(cam.eye.z(), box.max().z());  // from the front, the side avatars face
  }
}

TEST(AvatarScene, DrawsEveryPartWithItsBonesAndUploadsEachAssetOnce) {
  render::Device device = null_device();
  AvatarScene scene;
  for (const char* n : {"a", "b", "c"}) ASSERT_TRUE(scene.add_user(n, capsule()));
  scene.update(0);
  device.clear_recorded_calls();
  ASSERT_TRUE(scene.draw(device, scene.default_camera(4.0f / 3.0f)));
  const SceneDrawStats& s = scene.last_draw();
  EXPECT_EQ(s.users, 3u);
  EXPECT_EQ(s.part_draws, 3u);
  EXPECT_EQ(s.gpu_skinned, 3u);
  EXPECT_EQ(s.cpu_skinned, 0u);
  EXPECT_EQ(s.max_bones, static_cast<std::size_t>(kJointCount));
  EXPECT_EQ(s.meshes_created, 1u);  // one asset, one part: one mesh for all three users
  const auto draws = calls_of(device, render::CallKind::kDraw);
  ASSERT_EQ(draws.size(), 3u);
  for (const auto& d : draws) {
    EXPECT_EQ(d.program, device.builtin_program(render::BuiltinProgram::kSkinnedLambert));
    EXPECT_EQ(d.bones, static_cast<std::size_t>(kJointCount));
    EXPECT_EQ(d.draw.bones.size(), static_cast<std::size_t>(kJointCount));
  }
  EXPECT_EQ(calls_of(device, render::CallKind::kCreateMesh).size(), 1u);
  // Drawing again makes nothing new.
  ASSERT_TRUE(scene.draw(device, scene.default_camera(4.0f / 3.0f)));
  EXPECT_EQ(scene.last_draw().meshes_created, 0u);
  EXPECT_EQ(device.stats().meshes, 1u);
  // Fewer users, fewer draws; none left, the asset's mesh is freed at the next draw.
  ASSERT_TRUE(scene.remove_user("a"));
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_EQ(scene.last_draw().part_draws, 2u);
  ASSERT_TRUE(scene.remove_user("b"));
  ASSERT_TRUE(scene.remove_user("c"));
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_EQ(scene.last_draw().part_draws, 0u);
  EXPECT_EQ(device.stats().meshes, 0u);
}

TEST(AvatarScene, RetargetsEachUsersSkeletonAndDrawsWithItsJointMatrices) {
  render::Device device = null_device();
  AvatarScene scene;
  ASSERT_TRUE(scene.add_user("still", capsule()));
  ASSERT_TRUE(scene.add_user("waving", capsule()));
  const schema::SkeletonFrame bind = bind_skeleton(*capsule());
  schema::SkeletonFrame wave = bind;
  // The left forearm raised: the wrist straight above the elbow (camera space: the person's left
  // is at the smaller x, which is where bind_skeleton put the avatar's +X).
  const int elbow = static_cast<int>(SkeletonJoint::kLeftElbow), wrist = static_cast<int>(SkeletonJoint::kLeftWrist);
  const float forearm = (bind.joints[wrist].position - bind.joints[elbow].position).norm();
  wave.joints[wrist].position = bind.joints[elbow].position + Eigen::Vector3f(0, forearm, 0);
  ASSERT_TRUE(scene.set_skeleton("still", bind, 0.0));
  ASSERT_TRUE(scene.set_skeleton("waving", wave, 0.0));
  scene.update(0.0);
  const SceneUser still = *scene.user("still"), waving = *scene.user("waving");
  ASSERT_TRUE(still.retargeted.has_value());
  // The bind skeleton gives the bind pose back (Algorithm 1: identity rotations).
  for (const auto& m : still.pose.joint_matrices[0]) EXPECT_TRUE(near_identity(m, 1e-3f));
  // The raised forearm: the hand's vertices now lie above the elbow.
  const SkinnedPart& part = capsule()->parts[0];
  const gltf::Vectors3 skinned = skin_positions(part, part_joint_matrices(waving.pose, part));
  const float elbow_y = retarget_rig(*capsule()).bind_positions[elbow]->y();
  float hand_top = -1e9f;
  for (Eigen::Index i = 0; i < part.positions.rows(); ++i) {
    if (part.joints(i, 0) == wrist && part.weights(i, 0) == 1.0f) hand_top = std::max(hand_top, skinned(i, 1));
  }
  EXPECT_GT(hand_top, elbow_y + 0.8f * forearm);
  // Each user's draw carries its own joint matrices.
  device.clear_recorded_calls();
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  const auto draws = calls_of(device, render::CallKind::kDraw);
  ASSERT_EQ(draws.size(), 2u);
  EXPECT_TRUE(draws[0].draw.bones == still.pose.joint_matrices[0]);
  EXPECT_TRUE(draws[1].draw.bones == waving.pose.joint_matrices[0]);
  EXPECT_FALSE(draws[0].draw.bones == draws[1].draw.bones);
  // Each is placed at its own offset: the model-view matrices differ by the users' spacing.
  const Eigen::Vector3f shift = waving.offset - still.offset;
  const SceneCamera cam = scene.default_camera(1.0f);
  EXPECT_TRUE(draws[1].draw.model_view.isApprox(cam.view * Eigen::Affine3f(Eigen::Translation3f(waving.offset)).matrix(), 1e-5f));
  EXPECT_GT(shift.x(), 0.5f);
}

TEST(AvatarScene, CpuSkinningFallbackUploadsSkinnedVertices) {
  render::Device device = null_device();
  SceneOptions o;
  o.gpu_skinning = false;
  AvatarScene scene(o);
  ASSERT_TRUE(scene.add_user("a", capsule()));
  schema::SkeletonFrame f = bind_skeleton(*capsule());
  const int wrist = static_cast<int>(SkeletonJoint::kRightWrist), elbow = static_cast<int>(SkeletonJoint::kRightElbow);
  f.joints[wrist].position = f.joints[elbow].position + Eigen::Vector3f(0, -0.24f, 0);  // forearm down
  ASSERT_TRUE(scene.set_skeleton("a", f, 0));
  scene.update(0);
  device.clear_recorded_calls();
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  const SceneDrawStats& s = scene.last_draw();
  EXPECT_EQ(s.cpu_skinned, 1u);
  EXPECT_EQ(s.gpu_skinned, 0u);
  const auto draws = calls_of(device, render::CallKind::kDraw);
  ASSERT_EQ(draws.size(), 1u);
  EXPECT_EQ(draws[0].program, device.builtin_program(render::BuiltinProgram::kLambert));
  EXPECT_EQ(draws[0].bones, 0u);
  EXPECT_GE(calls_of(device, render::CallKind::kUpdateMesh).size(), 1u);
  // The same pose again uploads nothing; a new pose uploads again.
  device.clear_recorded_calls();
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_EQ(calls_of(device, render::CallKind::kUpdateMesh).size(), 0u);
  f.sequence = 1;
  f.joints[wrist].position = f.joints[elbow].position + Eigen::Vector3f(0, 0.24f, 0);
  ASSERT_TRUE(scene.set_skeleton("a", f, 0.1));
  scene.update(0.1);
  device.clear_recorded_calls();
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_GE(calls_of(device, render::CallKind::kUpdateMesh).size(), 1u);
}

TEST(AvatarScene, FaceWeightsDriveTheAvatarsMorphTargetsByName) {
  Avatar a = capsule_man_avatar();
  SkinnedPart& part = a.parts[0];
  part.target_names = {"Smile", "Frown"};
  part.target_deltas = {gltf::Vectors3::Constant(part.positions.rows(), 3, 0.01f), gltf::Vectors3::Zero(part.positions.rows(), 3)};
  part.default_weights = {0, 0};
  auto shared = std::make_shared<const Avatar>(std::move(a));
  render::Device device = null_device();
  AvatarScene scene;
  ASSERT_TRUE(scene.add_user("a", shared));
  ASSERT_TRUE(scene.add_user("b", shared));
  schema::FaceFrame face;
  face.user = "a";
  face.weights = {{"smile", 0.5f}, {"AU12_L", 1.0f}};
  ASSERT_TRUE(scene.set_face("a", face, 0));
  scene.update(0);
  EXPECT_EQ(scene.user("a")->morph_weights[0], (std::vector<float>{0.5f, 0.0f}));
  EXPECT_EQ(scene.user("b")->morph_weights[0], (std::vector<float>{0.0f, 0.0f}));
  device.clear_recorded_calls();
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_EQ(scene.last_draw().morphed, 1u);  // a's own morphed copy, skinned on the GPU
  EXPECT_EQ(scene.last_draw().gpu_skinned, 2u);
  EXPECT_EQ(scene.last_draw().meshes_created, 2u);  // the shared bind mesh (b) and a's copy
  EXPECT_GE(calls_of(device, render::CallKind::kUpdateMesh).size(), 1u);
  // Weights back to zero: a draws from the shared mesh again and its copy is freed.
  face.weights = {{"smile", 0.0f}};
  face.sequence = 1;
  ASSERT_TRUE(scene.set_face("a", face, 0.1));
  scene.update(0.1);
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_EQ(scene.last_draw().morphed, 0u);
  EXPECT_EQ(device.stats().meshes, 1u);
}

TEST(AvatarScene, DrawsAFaceForAUserWithATemplateAndLandmarks) {
  auto tmpl = std::make_shared<const face::FaceTemplate>(face::generate_default_template({.blendshapes = false}));
  render::Device device = null_device();
  AvatarScene scene;
  ASSERT_TRUE(scene.add_user("a", capsule()));
  ASSERT_TRUE(scene.set_face_template("a", tmpl));
  schema::FaceFrame f;
  f.user = "a";
  f.image_width = 640;
  f.image_height = 480;
  f.landmarks.resize(tmpl->vertex_count(), 2);
  for (int i = 0; i < tmpl->vertex_count(); ++i) {
    f.landmarks(i, 0) = 320 + 1000 * tmpl->neutral(i, 0);
    f.landmarks(i, 1) = 240 - 1000 * tmpl->neutral(i, 1);
  }
  ASSERT_TRUE(scene.set_face("a", f, 0));
  scene.update(0);
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_EQ(scene.last_draw().faces, 1u);
  // A frame without a face hides it.
  f.landmarks.resize(0, 2);
  f.sequence = 1;
  ASSERT_TRUE(scene.set_face("a", f, 0.1));
  scene.update(0.1);
  ASSERT_TRUE(scene.draw(device, scene.default_camera(1.0f)));
  EXPECT_EQ(scene.last_draw().faces, 0u);
}

TEST(StreamCounter, MeasuresRateAndLossFromSequences) {
  StreamCounter c;
  // 30 Hz for 2 s, frames 10..19 lost.
  for (int i = 0; i < 60; ++i) {
    if (i >= 10 && i < 20) continue;
    c.on_frame(static_cast<std::uint64_t>(i), i / 30.0, 12.0);
  }
  const StreamStatsView v = c.view(59 / 30.0);
  EXPECT_EQ(v.frames, 50u);
  EXPECT_EQ(c.lost(), 10u);
  EXPECT_NEAR(v.loss_percent, 100.0 * 10 / 60, 1e-9);
  EXPECT_NEAR(v.rate_hz, 25.0, 2.5);  // 50 frames over the last 2 s
  ASSERT_TRUE(v.latency_ms.has_value());
  EXPECT_NEAR(*v.latency_ms, 12.0, 1e-9);
  // A restarted publisher (sequence back to 0) is not a loss.
  c.on_frame(0, 2.0);
  EXPECT_EQ(c.lost(), 10u);
  // No latency known: none reported.
  StreamCounter d;
  d.on_frame(0, 0);
  d.on_frame(1, 0.1);
  EXPECT_FALSE(d.view(0.1).latency_ms.has_value());
}

TEST(Hud, LinesNameEachUserAndTheirStreams) {
  HudEntry a{"alice", "CesiumMan.glb", {}};
  a.stats.body = {300, 30.0, 12.5, 1.25};
  a.stats.face = {100, 29.9, std::nullopt, 0.0};
  HudEntry b{"bob", "capsule-man", {}};
  const auto lines = hud_lines({a, b});
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "alice (CesiumMan.glb)  body 30.0 Hz 12.5 ms 1.2%  face 29.9 Hz - 0.0%");
  EXPECT_EQ(lines[1], "bob (capsule-man)  waiting");
  const cv::Mat image = render_hud_image(lines, 2000);
  ASSERT_EQ(image.type(), CV_8UC4);
  EXPECT_GT(image.cols, 100);
  EXPECT_GT(image.rows, 20);
  // Text pixels are brighter than the band.
  std::vector<cv::Mat> ch;
  cv::split(image, ch);
  double lo = 0, hi = 0;
  cv::minMaxLoc(ch[1], &lo, &hi);
  EXPECT_GT(hi, 200);
  EXPECT_LT(lo, 40);
  EXPECT_LE(render_hud_image(lines, 50).cols, 50);
  EXPECT_EQ(hud_image_size(lines, 2000), image.size());
  EXPECT_EQ(render_hud_image({}, 100).size(), cv::Size(1, 1));
}

TEST(Hud, DrawsOneBlendedTexturedQuadAndReusesItsTexture) {
  render::Device device = null_device();
  Hud hud;
  ASSERT_TRUE(hud.draw(device, {"alice  body 30.0 Hz"}));
  ASSERT_TRUE(hud.draw(device, {"alice  body 30.0 Hz"}));
  const auto draws = calls_of(device, render::CallKind::kDraw);
  ASSERT_EQ(draws.size(), 2u);
  EXPECT_EQ(draws[0].program, device.builtin_program(render::BuiltinProgram::kTextured));
  EXPECT_TRUE(draws[0].draw.blend);
  EXPECT_FALSE(draws[0].draw.depth_test);
  EXPECT_EQ(calls_of(device, render::CallKind::kCreateTexture).size(), 1u);
  EXPECT_EQ(calls_of(device, render::CallKind::kUpdateTexture).size(), 0u);  // same text, same texture
  ASSERT_TRUE(hud.draw(device, {"alice  body 29.0 Hz"}));
  EXPECT_EQ(calls_of(device, render::CallKind::kUpdateTexture).size(), 1u);
}

TEST(ContactSheet, PlacesThumbnailsInAGridAndRefusesBadInput) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 6; ++i) frames.emplace_back(90, 160, CV_8UC3, cv::Scalar(40 * i, 0, 0));
  auto sheet = contact_sheet(frames, 4, 80, {"0", "1", "2", "3", "4", "5"});
  ASSERT_TRUE(sheet) << sheet.error().message();
  EXPECT_EQ(sheet->type(), CV_8UC3);
  EXPECT_EQ(sheet->cols, 4 * (80 + 4) + 4);
  EXPECT_EQ(sheet->rows, 2 * (45 + 4) + 4);
  // The fifth thumbnail (row 1, column 0) has the fifth frame's colour.
  EXPECT_NEAR((*sheet).at<cv::Vec3b>(4 + 49 + 40, 4 + 40)[0], 160, 2);
  EXPECT_FALSE(contact_sheet({}, 4, 80));
  EXPECT_FALSE(contact_sheet(frames, 0, 80));
  EXPECT_FALSE(contact_sheet(frames, 4, 80, {"only one"}));
  frames[2] = cv::Mat(10, 10, CV_32FC1);
  auto bad = contact_sheet(frames, 4, 80);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "frames[2]");
}

}  // namespace
}  // namespace avateer::avatar
