// Avatars built here, written as GLB and loaded back: VRM 1.0 and 0.x humanoids (0.x faces -Z and
// must come out facing +Z), bone-map files and their errors, the name rules of common rigs, weight
// normalisation, computed normals, rigid parts, posing, the retarget rig and expressions.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <random>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/avatar_runtime/skinning.h"
#include "avateer/gltf_io/geometry.h"
#include "avateer/gltf_io/io.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

using nlohmann::json;

// A 19-bone humanoid (VRM bone names), facing +Z, left at +X. Node i is bone i; node 19 the
// armature root; node 20 a rigid "hat" mesh under the head; node 21 the skinned mesh.
struct BoneSpec {
  const char* vrm;
  int parent;
  Eigen::Vector3f offset;
};
const std::array<BoneSpec, 19> kBones = {{
    {"hips", -1, {0, 1.0f, 0}},
    {"spine", 0, {0, 0.15f, 0}},
    {"chest", 1, {0, 0.2f, 0}},
    {"neck", 2, {0, 0.2f, 0}},
    {"head", 3, {0, 0.1f, 0}},
    {"leftShoulder", 2, {0.05f, 0.15f, 0}},
    {"leftUpperArm", 5, {0.1f, 0, 0}},
    {"leftLowerArm", 6, {0.25f, 0, 0}},
    {"leftHand", 7, {0.25f, 0, 0}},
    {"rightShoulder", 2, {-0.05f, 0.15f, 0}},
    {"rightUpperArm", 9, {-0.1f, 0, 0}},
    {"rightLowerArm", 10, {-0.25f, 0, 0}},
    {"rightHand", 11, {-0.25f, 0, 0}},
    {"leftUpperLeg", 0, {0.1f, -0.05f, 0}},
    {"leftLowerLeg", 13, {0, -0.45f, 0}},
    {"leftFoot", 14, {0, -0.45f, 0}},
    {"rightUpperLeg", 0, {-0.1f, -0.05f, 0}},
    {"rightLowerLeg", 16, {0, -0.45f, 0}},
    {"rightFoot", 17, {0, -0.45f, 0}},
}};
// The joint each bone is (-1: spine and chest are none of the 17).
const std::array<int, 19> kBoneJoint = {0, -1, -1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
constexpr std::size_t kHat = 20;

using Names = std::array<const char*, 19>;
const Names kVrmNames = {"Hips",         "Spine",    "Chest",         "Neck",          "Head",          "LeftShoulder", "LeftUpperArm",
                         "LeftLowerArm", "LeftHand", "RightShoulder", "RightUpperArm", "RightLowerArm", "RightHand",    "LeftUpperLeg",
                         "LeftLowerLeg", "LeftFoot", "RightUpperLeg", "RightLowerLeg", "RightFoot"};

struct Options {
  Names names = kVrmNames;
  bool facing_minus_z = false;  // the file's avatar faces -Z (VRM 0.x)
};

gltf::Document humanoid(const Options& o) {
  gltf::Document d;
  for (std::size_t i = 0; i < kBones.size(); ++i) {
    gltf::Node n;
    n.name = o.names[i];
    n.translation = kBones[i].offset;
    d.nodes.push_back(n);
  }
  // Some rotations and a scale, so that bone frames are not the world's.
  d.nodes[6].rotation = Eigen::Quaternionf(Eigen::AngleAxisf(-0.6f, Eigen::Vector3f::UnitZ()));
  d.nodes[7].rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitY()));
  d.nodes[4].scale = Eigen::Vector3f::Constant(1.5f);
  for (std::size_t i = 0; i < kBones.size(); ++i) {
    if (kBones[i].parent >= 0) d.nodes[static_cast<std::size_t>(kBones[i].parent)].children.push_back(i);
  }
  gltf::Node armature;
  armature.name = "Armature";
  armature.translation = {0, 0, 0.05f};
  if (o.facing_minus_z) armature.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(3.14159265f, Eigen::Vector3f::UnitY()));
  armature.children = {0};
  d.nodes.push_back(armature);  // 19
  gltf::Node hat;
  hat.name = "Hat";
  hat.translation = {0, 0.2f, 0};
  hat.mesh = 1;
  d.nodes.push_back(hat);  // 20
  d.nodes[4].children.push_back(kHat);
  gltf::Node body;
  body.name = "Body";
  body.mesh = 0;
  body.skin = 0;
  body.translation = {5, 5, 5};  // ignored: the node is skinned
  d.nodes.push_back(body);       // 21
  d = gltf::link_parents(std::move(d));
  const auto world = gltf::world_matrices(d).value();

  // Three vertices per bone around the middle of the bone (or past a tip), weighted to it alone;
  // three blended half and half between the left upper and lower arm; three nose vertices in
  // front of the head (a morph target "Surprised" lifts them).
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector4f> w;
  std::vector<std::array<std::uint16_t, 4>> j;
  auto add = [&](const Eigen::Vector3f& c, std::array<std::uint16_t, 4> joints, Eigen::Vector4f weights) {
    for (const Eigen::Vector3f& e : {Eigen::Vector3f(0.01f, 0, 0), Eigen::Vector3f(0, 0.01f, 0), Eigen::Vector3f(0, 0, 0.01f)}) {
      v.push_back(c + e);
      j.push_back(joints);
      w.push_back(weights);
    }
  };
  auto pos = [&](std::size_t n) { return Eigen::Vector3f(world[n].topRightCorner<3, 1>()); };
  for (std::size_t i = 0; i < kBones.size(); ++i) {
    Eigen::Vector3f c;
    if (!d.nodes[i].children.empty() && d.nodes[i].children[0] < kBones.size()) {
      c = 0.5f * (pos(i) + pos(d.nodes[i].children[0]));
    } else {
      c = pos(i) + 0.5f * (pos(i) - pos(static_cast<std::size_t>(kBones[i].parent)));
    }
    add(c, {static_cast<std::uint16_t>(i), 0, 0, 0}, {1, 0, 0, 0});
  }
  add(0.5f * (pos(6) + pos(7)), {6, 7, 0, 0}, {0.5f, 0.5f, 0, 0});
  const Eigen::Vector3f forward(0, 0, o.facing_minus_z ? -1.0f : 1.0f);
  add(pos(4) + Eigen::Vector3f(0, 0.08f, 0) + 0.1f * forward, {4, 0, 0, 0}, {1, 0, 0, 0});
  gltf::Primitive p;
  const auto n = static_cast<Eigen::Index>(v.size());
  p.positions.resize(n, 3);
  p.normals = gltf::Vectors3(n, 3);
  p.joints0 = gltf::Joints4(n, 4);
  p.weights0 = gltf::Vectors4(n, 4);
  for (Eigen::Index k = 0; k < n; ++k) {
    p.positions.row(k) = v[static_cast<std::size_t>(k)].transpose();
    p.normals->row(k) << 0, 0, 1;
    for (int c = 0; c < 4; ++c) (*p.joints0)(k, c) = j[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)];
    p.weights0->row(k) = w[static_cast<std::size_t>(k)].transpose();
  }
  for (std::uint32_t k = 0; k < static_cast<std::uint32_t>(n); ++k) p.indices.push_back(k);
  gltf::MorphTarget surprised;
  surprised.position_deltas = gltf::Vectors3::Zero(n, 3);
  surprised.position_deltas.bottomRows(3).col(1).setConstant(0.02f);
  p.targets = {surprised};
  gltf::Mesh mesh;
  mesh.name = "body";
  mesh.primitives = {p};
  mesh.weights = {0.0f};
  mesh.target_names = {"Surprised"};
  gltf::Primitive hat_p;  // no normals: the loader computes them
  hat_p.positions.resize(3, 3);
  hat_p.positions << 0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0;
  hat_p.indices = {0, 1, 2};
  hat_p.material = 0;
  gltf::Mesh hat_mesh;
  hat_mesh.primitives = {hat_p};
  d.meshes = {mesh, hat_mesh};
  d.materials = {gltf::Material{"red", Eigen::Vector4f(1, 0, 0, 1)}};
  gltf::Skin skin;
  for (std::size_t i = 0; i < kBones.size(); ++i) {
    skin.joints.push_back(i);
    skin.inverse_bind_matrices.push_back(world[i].inverse());
  }
  d.skins = {skin};
  d.scenes = {gltf::Scene{"scene", {19, 21}}};
  d.scene = 0;
  return d;
}

json vrm1_humanoid() {
  json bones = json::object();
  for (std::size_t i = 0; i < kBones.size(); ++i) bones[kBones[i].vrm] = {{"node", i}};
  return {{"specVersion", "1.0"}, {"humanoid", {{"humanBones", bones}}}};
}

json vrm0_humanoid() {
  json bones = json::array();
  for (std::size_t i = 0; i < kBones.size(); ++i) bones.push_back({{"bone", kBones[i].vrm}, {"node", i}});
  return {{"specVersion", "0.0"}, {"humanoid", {{"humanBones", bones}}}};
}

std::filesystem::path write(const testing::ScratchDir& dir, const std::string& name, const gltf::Document& d) {
  const auto path = dir / name;
  const Status s = gltf::write_glb(path, d);
  EXPECT_TRUE(s) << s.error().message();
  return path;
}

std::filesystem::path write_text(const testing::ScratchDir& dir, const std::string& name, const std::string& text) {
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

Avatar load_ok(const std::filesystem::path& path, const AvatarOptions& o = {}) {
  auto a = load_avatar(path, o);
  EXPECT_TRUE(a) << a.error().message();
  return a ? *a : Avatar{};
}

Eigen::Vector3f origin(const Eigen::Matrix4f& m) { return m.topRightCorner<3, 1>(); }
Eigen::Matrix3f linear(const Eigen::Matrix4f& m) { return m.topLeftCorner<3, 3>(); }

RetargetedPose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  RetargetedPose p;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kJointCount); ++j) {
    p.global[j] = Eigen::Quaternionf(Eigen::AngleAxisf(3.0f * u(rng), Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized()));
    p.local[j].setIdentity();
  }
  p.root_translation = {u(rng), u(rng), u(rng)};
  return p;
}

// ---- VRM -------------------------------------------------------------------------------------

TEST(AvatarVrm, Vrm1HumanoidMapsEveryJoint) {
  testing::ScratchDir dir;
  gltf::Document d = humanoid({});
  d.extensions["VRMC_vrm"] = gltf::normal_extension_json(vrm1_humanoid().dump()).value();
  const Avatar a = load_ok(write(dir, "model.vrm", d));
  EXPECT_EQ(a.rule, BoneMapRule::kVrm1);
  EXPECT_FALSE(a.turned);
  EXPECT_TRUE(a.unmapped.empty());
  for (std::size_t i = 0; i < kBones.size(); ++i) {
    if (kBoneJoint[i] < 0) continue;
    EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(kBoneJoint[i])], i) << kBones[i].vrm;
  }
  EXPECT_EQ(a.head_node, std::optional<std::size_t>(4));
  EXPECT_EQ(a.bind_world, gltf::world_matrices(a.document).value());
  const RetargetRig rig = retarget_rig(a);
  EXPECT_GT(rig.bind_positions[static_cast<std::size_t>(Joint::kLeftShoulder)]->x(), 0.1f);  // left at +X
}

TEST(AvatarVrm, Vrm0IsTurnedToFacePlusZ) {
  testing::ScratchDir dir;
  gltf::Document d = humanoid({.facing_minus_z = true});
  d.extensions["VRM"] = gltf::normal_extension_json(vrm0_humanoid().dump()).value();
  const Avatar a = load_ok(write(dir, "old.vrm", d));
  EXPECT_EQ(a.rule, BoneMapRule::kVrm0);
  EXPECT_TRUE(a.turned);
  EXPECT_TRUE(a.unmapped.empty());
  ASSERT_EQ(a.document.nodes.size(), d.nodes.size() + 1);  // the turn node
  EXPECT_EQ(a.document.scenes[0].nodes, std::vector<std::size_t>{d.nodes.size()});
  // Every world matrix is the file's turned by 180 degrees about +Y.
  const auto file_world = gltf::world_matrices(d).value();
  Eigen::Matrix4f turn = Eigen::Matrix4f::Identity();
  turn(0, 0) = turn(2, 2) = -1;
  for (std::size_t i = 0; i < d.nodes.size(); ++i) EXPECT_TRUE(a.bind_world[i].isApprox(turn * file_world[i], 1e-6f)) << i;
  const RetargetRig rig = retarget_rig(a);
  EXPECT_GT(rig.bind_positions[static_cast<std::size_t>(Joint::kLeftShoulder)]->x(), 0.1f);
  EXPECT_LT(rig.bind_positions[static_cast<std::size_t>(Joint::kRightHip)]->x(), -0.05f);
  // The nose (the last three vertices, in front of the head in the file) ends up at +Z.
  ASSERT_EQ(a.parts.size(), 2u);
  const SkinnedPart& body = a.parts[1];  // node order: the hat (node 20) first
  ASSERT_TRUE(body.skin);
  const AvatarPose bind = bind_pose(a);
  const gltf::Vectors3 v = skin_positions(body, part_joint_matrices(bind, body));
  const float head_z = origin(a.bind_world[*a.head_node]).z();
  EXPECT_GT(v(v.rows() - 1, 2), head_z + 0.05f);
  // The avatar faces +Z: the torso frame's z (left x up) points to +Z.
  const auto frame = torso_frame(rig.bind_positions);
  ASSERT_TRUE(frame);
  EXPECT_GT(frame->col(2).z(), 0.9f);
}

TEST(AvatarVrm, MalformedHumanoidNamesTheField) {
  testing::ScratchDir dir;
  gltf::Document d = humanoid({});
  json vrm = vrm1_humanoid();
  vrm["humanoid"]["humanBones"]["leftHand"]["node"] = 99;
  d.extensions["VRMC_vrm"] = gltf::normal_extension_json(vrm.dump()).value();
  auto a = load_avatar(write(dir, "bad.vrm", d));
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().field(), "extensions.VRMC_vrm.humanoid.humanBones.leftHand.node");
  EXPECT_NE(a.error().source().find("bad.vrm"), std::string::npos);
  json old = vrm0_humanoid();
  old["humanoid"]["humanBones"][3].erase("node");
  d.extensions.clear();
  d.extensions["VRM"] = gltf::normal_extension_json(old.dump()).value();
  a = load_avatar(write(dir, "bad0.vrm", d));
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().field(), "extensions.VRM.humanoid.humanBones[3].node");
}

// ---- bone-map files ----------------------------------------------------------------------------

TEST(AvatarBoneMap, FileOverridesVrmAndIsComplete) {
  testing::ScratchDir dir;
  gltf::Document d = humanoid({});
  d.extensions["VRMC_vrm"] = gltf::normal_extension_json(vrm1_humanoid().dump()).value();
  const auto map = write_text(dir, "map.json", R"({"version": 1, "joints": {"torso": "Hips", "neck": "Chest",
      "head": "Head", "left_shoulder": "LeftUpperArm", "right_shoulder": "RightUpperArm", "left_hip": "LeftUpperLeg",
      "right_hip": "RightUpperLeg", "left_wrist": null}, "chin_offset": [0, -0.05, 0.1],
      "expressions": [{"weight": "AU26", "target": "Surprised", "gain": 2}]})");
  const Avatar a = load_ok(write(dir, "model.vrm", d), {.bone_map = map});
  EXPECT_EQ(a.rule, BoneMapRule::kFile);
  EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(Joint::kNeck)], std::optional<std::size_t>(2));
  EXPECT_FALSE(a.joint_nodes[static_cast<std::size_t>(Joint::kLeftElbow)]);  // not named: unmapped
  EXPECT_EQ(a.unmapped.size(), 10u);
  EXPECT_EQ(a.unmapped[0], "left_collar");
  EXPECT_TRUE(a.chin_offset.isApprox(Eigen::Vector3f(0, -0.05f, 0.1f)));
  EXPECT_TRUE(origin(a.chin_anchor_bind).isApprox(origin(a.bind_world[4]) + a.chin_offset));
  EXPECT_TRUE(linear(a.chin_anchor_bind).isIdentity());
  ASSERT_EQ(a.expressions.size(), 1u);
  EXPECT_EQ(a.expressions[0].gain, 2.0f);
}

TEST(AvatarBoneMap, ParseErrorsNameTheKey) {
  struct Case {
    const char* text;
    ErrorKind kind;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"{", ErrorKind::kParse, ""},
      {"[1]", ErrorKind::kInvalid, ""},
      {R"({"joints": {}})", ErrorKind::kInvalid, "version"},
      {R"({"version": 2, "joints": {}})", ErrorKind::kVersion, "version"},
      {R"({"version": 1})", ErrorKind::kInvalid, "joints"},
      {R"({"version": 1, "joints": {"left_elbw": "a"}})", ErrorKind::kInvalid, "joints.left_elbw"},
      {R"({"version": 1, "joints": {"neck": 3}})", ErrorKind::kInvalid, "joints.neck"},
      {R"({"version": 1, "joints": {"neck": ""}})", ErrorKind::kInvalid, "joints.neck"},
      {R"({"version": 1, "joints": {"neck": "a", "head": "a"}})", ErrorKind::kInvalid, "joints.neck"},
      {R"({"version": 1, "joints": {}, "chin_offset": [0, 1]})", ErrorKind::kInvalid, "chin_offset"},
      {R"({"version": 1, "joints": {}, "chin_offset": [0, 1, "x"]})", ErrorKind::kInvalid, "chin_offset[2]"},
      {R"({"version": 1, "joints": {}, "expressions": [{"weight": "AU1"}]})", ErrorKind::kInvalid, "expressions[0].target"},
      {R"({"version": 1, "joints": {}, "expressions": [{"weight": "AU1", "target": "x", "gain": "big"}]})", ErrorKind::kInvalid,
       "expressions[0].gain"},
      {R"({"version": 1, "joints": {}, "expressions": [{"weight": "a", "target": "x", "scale": 1}]})", ErrorKind::kInvalid, "expressions[0].scale"},
      {R"({"version": 1, "joints": {}, "chinoffset": [0, 0, 0]})", ErrorKind::kInvalid, "chinoffset"},
  };
  for (const Case& c : cases) {
    auto m = parse_bone_map(c.text, "map.json");
    ASSERT_FALSE(m) << c.text;
    EXPECT_EQ(m.error().kind(), c.kind) << m.error().message();
    EXPECT_EQ(m.error().field(), c.field) << m.error().message();
    EXPECT_EQ(m.error().source(), "map.json");
  }
  auto ok = parse_bone_map(R"({"version": 1, "comment": "x", "joints": {"head": "Head", "neck": null}})", "map.json");
  ASSERT_TRUE(ok) << ok.error().message();
  EXPECT_EQ(ok->nodes[static_cast<std::size_t>(Joint::kHead)], std::optional<std::string>("Head"));
  EXPECT_FALSE(ok->nodes[static_cast<std::size_t>(Joint::kNeck)]);
  auto missing = read_bone_map("/nonexistent/map.json");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
}

TEST(AvatarBoneMap, LoadFailsOnANodeOrTargetTheFileLacks) {
  testing::ScratchDir dir;
  const auto model = write(dir, "model.glb", humanoid({}));
  const auto map = write_text(dir, "map.json", R"({"version": 1, "joints": {"torso": "Hips", "neck": "Nek"}})");
  auto a = load_avatar(model, {.bone_map = map});
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().source(), map.string());
  EXPECT_EQ(a.error().field(), "joints.neck");
  EXPECT_NE(a.error().what().find("Nek"), std::string::npos);
  const auto map2 =
      write_text(dir, "map2.json", R"({"version": 1, "joints": {"torso": "Hips"}, "expressions": [{"weight": "AU1", "target": "Smile"}]})");
  a = load_avatar(model, {.bone_map = map2});
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().field(), "expressions[0].target");
}

// ---- name rules ---------------------------------------------------------------------------------

TEST(AvatarNames, CommonRigsMapEveryJoint) {
  const std::vector<std::pair<const char*, Names>> rigs = {
      {"vrm", kVrmNames},
      {"mixamo",
       {"mixamorig:Hips", "mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Neck", "mixamorig:Head", "mixamorig:LeftShoulder", "mixamorig:LeftArm",
        "mixamorig:LeftForeArm", "mixamorig:LeftHand", "mixamorig:RightShoulder", "mixamorig:RightArm", "mixamorig:RightForeArm",
        "mixamorig:RightHand", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot", "mixamorig:RightUpLeg", "mixamorig:RightLeg",
        "mixamorig:RightFoot"}},
      {"vroid",
       {"J_Bip_C_Hips", "J_Bip_C_Spine", "J_Bip_C_Chest", "J_Bip_C_Neck", "J_Bip_C_Head", "J_Bip_L_Shoulder", "J_Bip_L_UpperArm", "J_Bip_L_LowerArm",
        "J_Bip_L_Hand", "J_Bip_R_Shoulder", "J_Bip_R_UpperArm", "J_Bip_R_LowerArm", "J_Bip_R_Hand", "J_Bip_L_UpperLeg", "J_Bip_L_LowerLeg",
        "J_Bip_L_Foot", "J_Bip_R_UpperLeg", "J_Bip_R_LowerLeg", "J_Bip_R_Foot"}},
      {"blender",
       {"hips", "spine", "chest", "neck", "head", "shoulder.L", "upper_arm.L", "forearm.L", "hand.L", "shoulder.R", "upper_arm.R", "forearm.R",
        "hand.R", "thigh.L", "shin.L", "foot.L", "thigh.R", "shin.R", "foot.R"}},
      {"unreal",
       {"pelvis", "spine_01", "spine_02", "neck_01", "head", "clavicle_l", "upperarm_l", "lowerarm_l", "hand_l", "clavicle_r", "upperarm_r",
        "lowerarm_r", "hand_r", "thigh_l", "calf_l", "foot_l", "thigh_r", "calf_r", "foot_r"}},
      {"robot",
       {"Body", "Abdomen", "Torso_1", "Neck", "Head", "ShoulderL", "UpperArmL", "LowerArmL", "HandL", "ShoulderR", "UpperArmR", "LowerArmR", "HandR",
        "UpperLegL", "LowerLegL", "FootL", "UpperLegR", "LowerLegR", "FootR"}},
  };
  testing::ScratchDir dir;
  for (const auto& [rig, names] : rigs) {
    SCOPED_TRACE(rig);
    const Avatar a = load_ok(write(dir, std::string(rig) + ".glb", humanoid({.names = names})));
    EXPECT_EQ(a.rule, BoneMapRule::kNames);
    for (std::size_t i = 0; i < kBones.size(); ++i) {
      const int j = kBoneJoint[i];
      if (j < 0) continue;
      if (std::string(rig) == "robot" && j == static_cast<int>(Joint::kTorso)) {
        // "Body" is no rig's pelvis name, "Torso_1" reads as the torso: the robot needs its map file.
        EXPECT_EQ(a.joint_nodes[0], std::optional<std::size_t>(2));
        continue;
      }
      EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(j)], i) << names[i];
    }
  }
}

TEST(AvatarNames, KenneyStyleAndHelpersAndShallowest) {
  // leg-left is the hip when nothing more specific is; end/pole nodes never map; of Head and
  // Head_1 the shallower wins.
  Names names = {"torso",     "spine", "chest", "Neck",     "Head", "x1",        "arm-left",  "x2",          "Head_1", "x4",
                 "arm-right", "x5",    "x6",    "leg-left", "x8",   "FootL_end", "leg-right", "PoleTargetR", "x7"};
  testing::ScratchDir dir;
  const Avatar a = load_ok(write(dir, "k.glb", humanoid({.names = names})));
  EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(Joint::kTorso)], std::optional<std::size_t>(0));
  EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(Joint::kHead)], std::optional<std::size_t>(4));
  EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(Joint::kLeftShoulder)], std::optional<std::size_t>(6));
  EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(Joint::kRightShoulder)], std::optional<std::size_t>(10));
  EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(Joint::kLeftHip)], std::optional<std::size_t>(13));
  EXPECT_EQ(a.joint_nodes[static_cast<std::size_t>(Joint::kRightHip)], std::optional<std::size_t>(16));
  EXPECT_FALSE(a.joint_nodes[static_cast<std::size_t>(Joint::kLeftKnee)]);
  EXPECT_FALSE(a.joint_nodes[static_cast<std::size_t>(Joint::kLeftFoot)]);
  EXPECT_FALSE(a.joint_nodes[static_cast<std::size_t>(Joint::kRightKnee)]);
  EXPECT_EQ(a.unmapped.size(), 10u);
}

// ---- parts ---------------------------------------------------------------------------------------

TEST(AvatarParts, WeightsNormalsRigidPartsAndErrors) {
  testing::ScratchDir dir;
  gltf::Document d = humanoid({});
  auto& w = *d.meshes[0].primitives[0].weights0;
  auto& j = *d.meshes[0].primitives[0].joints0;
  w.row(0) << 2, 2, 0, 0;
  j.row(0) << 3, 4, 0, 0;
  w.row(1) << 0, 0, 0, 0;
  j.row(1) << 5, 6, 7, 8;
  w.row(2) << 0.5f, -0.25f, 0.5f, 0;
  const Avatar a = load_ok(write(dir, "w.glb", d));
  ASSERT_EQ(a.parts.size(), 2u);
  const SkinnedPart& body = a.parts[1].skin ? a.parts[1] : a.parts[0];
  const SkinnedPart& hat = a.parts[1].skin ? a.parts[0] : a.parts[1];
  EXPECT_EQ(body.weights.row(0), Eigen::RowVector4f(0.5f, 0.5f, 0, 0));
  EXPECT_EQ(body.weights.row(1), Eigen::RowVector4f(1, 0, 0, 0));  // a zero row: all to joint 0
  EXPECT_EQ(body.joints.row(1), (Eigen::Matrix<std::uint16_t, 1, 4>::Zero()));
  EXPECT_EQ(body.weights.row(2), Eigen::RowVector4f(0.5f, 0, 0.5f, 0));  // negative weights drop out
  EXPECT_EQ(body.zero_weight_vertices, 1);
  for (Eigen::Index r = 0; r < body.weights.rows(); ++r) EXPECT_NEAR(body.weights.row(r).sum(), 1.0f, 1e-6f);
  EXPECT_EQ(body.target_names, std::vector<std::string>{"Surprised"});
  EXPECT_EQ(body.base_color, Eigen::Vector4f::Ones());
  // The rigid hat: placed by its node, skinned by world[node] alone, red, normals computed (+Z).
  EXPECT_FALSE(hat.skin);
  EXPECT_EQ(hat.node, kHat);
  EXPECT_EQ(hat.weights.col(0), Eigen::VectorXf::Ones(3));
  EXPECT_EQ(hat.base_color, Eigen::Vector4f(1, 0, 0, 1));
  for (Eigen::Index r = 0; r < 3; ++r) EXPECT_TRUE(hat.normals.row(r).isApprox(Eigen::RowVector3f(0, 0, 1)));
  // bind_bounds holds the skinned bind vertices, with the hat placed by its node.
  EXPECT_TRUE(a.bind_bounds.contains(origin(a.bind_world[kHat])));
  EXPECT_GT(a.bind_bounds.max().y(), origin(a.bind_world[4]).y());
  // No skinned mesh: refused, naming the file.
  gltf::Document rigid = humanoid({});
  rigid.nodes[21].skin.reset();
  rigid.meshes[0].primitives[0].joints0.reset();
  rigid.meshes[0].primitives[0].weights0.reset();
  auto r = load_avatar(write(dir, "rigid.glb", rigid));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "nodes");
  EXPECT_NE(r.error().source().find("rigid.glb"), std::string::npos);
  auto missing = load_avatar(dir / "none.glb");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
}

// ---- posing -------------------------------------------------------------------------------------

TEST(AvatarPose, BindPoseGivesTheBindWorldExactly) {
  testing::ScratchDir dir;
  const Avatar a = load_ok(write(dir, "m.glb", humanoid({})));
  const AvatarPose p = bind_pose(a);
  EXPECT_EQ(p.world, a.bind_world);
  EXPECT_EQ(p.joint_matrices, a.bind_joint_matrices);
  EXPECT_EQ(p.joint_matrices[0], gltf::joint_matrices(a.document, a.bind_world, 0).value());
  for (const auto& m : p.joint_matrices[0]) EXPECT_TRUE(m.isIdentity(1e-5f));  // this file's IBMs match its nodes
  EXPECT_EQ(p.chin_anchor, a.chin_anchor_bind);
}

TEST(AvatarPose, BonesPointAlongTheGlobalRotations) {
  testing::ScratchDir dir;
  const Avatar a = load_ok(write(dir, "m.glb", humanoid({})));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const RetargetedPose rp = random_pose(rng);
    const AvatarPose p = pose_avatar(a, rp);
    for (std::size_t i = 0; i < kBones.size(); ++i) {
      const int pi = kBones[i].parent;
      if (pi < 0) continue;
      // The nearest mapped ancestor's rotation turns this bone.
      std::size_t anc = static_cast<std::size_t>(pi);
      while (kBoneJoint[anc] < 0) anc = static_cast<std::size_t>(kBones[anc].parent);
      const Eigen::Matrix3f r = rp.global[static_cast<std::size_t>(kBoneJoint[anc])].toRotationMatrix();
      const Eigen::Vector3f bind_dir = origin(a.bind_world[i]) - origin(a.bind_world[anc]);
      const Eigen::Vector3f posed_dir = origin(p.world[i]) - origin(p.world[anc]);
      EXPECT_LT((posed_dir - r * bind_dir).norm(), 1e-5f) << kBones[i].vrm;
      // The world linear part of a mapped node is R * A_bind.
      if (kBoneJoint[i] >= 0) {
        const Eigen::Matrix3f ri = rp.global[static_cast<std::size_t>(kBoneJoint[i])].toRotationMatrix();
        EXPECT_TRUE(linear(p.world[i]).isApprox(ri * linear(a.bind_world[i]), 1e-5f));
      }
    }
    // The root moves by root_translation; joint matrices are world * inverseBind.
    EXPECT_EQ(a.root_node, std::optional<std::size_t>(0));
    EXPECT_TRUE(origin(p.world[0]).isApprox(origin(a.bind_world[0]) + rp.root_translation, 1e-6f));
    for (std::size_t k = 0; k < kBones.size(); ++k) {
      EXPECT_TRUE(p.joint_matrices[0][k].isApprox(p.world[k] * a.document.skins[0].inverse_bind_matrices[k], 1e-5f));
    }
    // The rigid hat moves with the head.
    EXPECT_TRUE(p.world[kHat].isApprox(p.motion[4] * a.bind_world[kHat], 1e-5f));
  }
}

TEST(AvatarPose, HeadRotationReplacesTheHeadsAndTheChinFollows) {
  testing::ScratchDir dir;
  const Avatar a = load_ok(write(dir, "m.glb", humanoid({})));
  std::mt19937 rng(5);
  const RetargetedPose rp = random_pose(rng);
  const Eigen::Quaternionf face(Eigen::AngleAxisf(0.4f, Eigen::Vector3f(0.2f, 1, 0).normalized()));
  const AvatarPose p = pose_avatar(a, rp, face);
  EXPECT_TRUE(linear(p.world[4]).isApprox(face.toRotationMatrix() * linear(a.bind_world[4]), 1e-5f));
  // The chin anchor: rigid, turned by the head's rotation about the head's origin.
  EXPECT_TRUE(linear(p.chin_anchor).isApprox(face.toRotationMatrix(), 1e-5f));
  const Eigen::Vector3f expected = origin(p.world[4]) + face.toRotationMatrix() * a.chin_offset;
  EXPECT_LT((origin(p.chin_anchor) - expected).norm(), 1e-5f);
  // The allocation-free form gives the same.
  AvatarPose q = bind_pose(a);
  pose_avatar(a, rp, face, q);
  EXPECT_EQ(q.world, p.world);
  EXPECT_EQ(q.joint_matrices, p.joint_matrices);
}

TEST(AvatarRig, TipsAreCentroidsOfWhatTheJointDominates) {
  testing::ScratchDir dir;
  const Avatar a = load_ok(write(dir, "m.glb", humanoid({})));
  const RetargetRig rig = retarget_rig(a);
  const auto world = a.bind_world;
  for (int j = 0; j < kJointCount; ++j) EXPECT_TRUE(rig.bind_positions[static_cast<std::size_t>(j)]) << j;
  // Tips: head, wrists, feet only.
  for (int j = 0; j < kJointCount; ++j) {
    const auto joint = static_cast<Joint>(j);
    const bool tip =
        joint == Joint::kHead || joint == Joint::kLeftWrist || joint == Joint::kRightWrist || joint == Joint::kLeftFoot || joint == Joint::kRightFoot;
    EXPECT_EQ(rig.bind_tips[static_cast<std::size_t>(j)].has_value(), tip) << schema::joint_name(joint);
  }
  // The left hand's tip: its three vertices, 1.5 bone-lengths out (see humanoid()).
  const Eigen::Vector3f hand = origin(world[8]), elbow = origin(world[7]);
  const Eigen::Vector3f expected = hand + 0.5f * (hand - elbow) + Eigen::Vector3f::Constant(0.01f / 3);
  EXPECT_LT((*rig.bind_tips[static_cast<std::size_t>(Joint::kLeftWrist)] - expected).norm(), 1e-5f);
  // The head's tip: its own 3 vertices, the 3 nose vertices and the 3 hat vertices (rigid, below it).
  EXPECT_GT(rig.bind_tips[static_cast<std::size_t>(Joint::kHead)]->y(), origin(world[4]).y());
  // Algorithm 1 accepts the rig.
  auto model = prepare_retarget(rig);
  EXPECT_TRUE(model) << model.error().message();
}

TEST(AvatarExpressions, WeightsDriveTheMappedTargets) {
  testing::ScratchDir dir;
  const auto map = write_text(dir, "map.json", R"({"version": 1, "joints": {"torso": "Hips"}, "expressions": [
      {"weight": "AU26", "target": "Surprised", "gain": 2}, {"weight": "AU1", "target": "Surprised", "gain": 0.5}]})");
  const Avatar a = load_ok(write(dir, "m.glb", humanoid({})), {.bone_map = map});
  const SkinnedPart& body = a.parts[0].skin ? a.parts[0] : a.parts[1];
  auto weight = [&](const std::vector<schema::NamedWeight>& face) {
    const std::vector<float> w = expression_weights(a, body, face);
    EXPECT_EQ(w.size(), 1u);
    return w.empty() ? -1.0f : w[0];
  };
  EXPECT_EQ(weight({}), 0.0f);
  EXPECT_NEAR(weight({{"AU26", 0.2f}}), 0.4f, 1e-6f);
  EXPECT_NEAR(weight({{"AU26", 0.2f}, {"AU1", 0.4f}, {"AU12", 1.0f}}), 0.6f, 1e-6f);
  EXPECT_EQ(weight({{"AU26", 0.9f}}), 1.0f);  // clamped
  EXPECT_EQ(weight({{"AU26", -0.9f}}), 0.0f);
  // The morph lifts the nose by 0.02 at weight 1 (morphs first, then skinning).
  const AvatarPose bind = bind_pose(a);
  const std::vector<float> one = {1.0f};
  const gltf::Vectors3 base = skin_positions(body, part_joint_matrices(bind, body));
  const gltf::Vectors3 up = skin_positions(body, part_joint_matrices(bind, body), one);
  EXPECT_NEAR(up(up.rows() - 1, 1) - base(base.rows() - 1, 1), 0.02f, 1e-6f);
}

}  // namespace
}  // namespace avateer::avatar
