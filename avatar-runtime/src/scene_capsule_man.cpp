// capsule_man_avatar() (scene.h): a skinned humanoid made of capsules, so avateer-view has an
// avatar on a clone without data. Built as a glTF Document (17 joint nodes, one skinned mesh node)
// and the Avatar fields avatar.h documents; the posing fields by load_avatar's own prepare_posing().
#include <algorithm>
#include <cmath>

#include "avatar_internal.h"
#include "avateer/gltf_io/geometry.h"
#include "scene_state.h"

namespace avateer::avatar {
namespace {

using J = schema::SkeletonJoint;

constexpr int kSegments = 14;   // around each capsule
constexpr int kCapRings = 5;    // per hemisphere
constexpr float kBlend = 0.2f;  // the fraction of a bone near its ends blended with its neighbour

// Bind positions (metres, +Y up, facing +Z, the figure's left at +X), in DESIGN.md joint order.
const Eigen::Vector3f kJointPositions[kJointCount] = {
    {0.0f, 0.95f, 0.0f},                                                                         // torso (hips)
    {0.0f, 1.45f, 0.0f},   {0.0f, 1.55f, 0.0f},                                                  // neck, head
    {0.04f, 1.42f, 0.0f},  {0.19f, 1.42f, 0.0f},  {0.46f, 1.42f, 0.0f},  {0.70f, 1.42f, 0.0f},   // left arm
    {-0.04f, 1.42f, 0.0f}, {-0.19f, 1.42f, 0.0f}, {-0.46f, 1.42f, 0.0f}, {-0.70f, 1.42f, 0.0f},  // right arm
    {0.09f, 0.92f, 0.0f},  {0.09f, 0.50f, 0.0f},  {0.09f, 0.08f, 0.0f},                          // left leg
    {-0.09f, 0.92f, 0.0f}, {-0.09f, 0.50f, 0.0f}, {-0.09f, 0.08f, 0.0f},                         // right leg
};
const char* const kNodeNames[kJointCount] = {
    "Hips",          "Neck",      "Head",         "LeftShoulder", "LeftUpperArm", "LeftLowerArm",  "LeftHand",      "RightShoulder", "RightUpperArm",
    "RightLowerArm", "RightHand", "LeftUpperLeg", "LeftLowerLeg", "LeftFoot",     "RightUpperLeg", "RightLowerLeg", "RightFoot",
};
// The head's chin anchor from the head joint (metres, avatar axes): at the bottom front of the head.
const Eigen::Vector3f kChinOffset{0.0f, 0.0f, 0.095f};

struct Builder {
  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<Eigen::Matrix<std::uint16_t, 1, 4>> joints;
  std::vector<Eigen::Vector4f> weights;
  std::vector<std::uint32_t> indices;

  // A capsule from a to b of radius r, skinned to `joint`; near a its vertices blend toward
  // `before` (the parent bone's joint) and near b toward `after` (the child's), half and half at
  // the very end.
  void capsule(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float r, int joint, int before = -1, int after = -1) {
    Eigen::Vector3f axis = b - a;
    const float length = axis.norm();
    axis = length > 0 ? Eigen::Vector3f(axis / length) : Eigen::Vector3f::UnitY();
    const Eigen::Vector3f helper = std::abs(axis.y()) < 0.9f ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitX();
    const Eigen::Vector3f v = axis.cross(helper).normalized();
    const Eigen::Vector3f w = axis.cross(v);
    const auto first = static_cast<std::uint32_t>(positions.size());
    const int rings = 2 * (kCapRings + 1);
    for (int k = 0; k < rings; ++k) {
      // Rings 0..kCapRings: the hemisphere at a (from its pole to the equator); then the one at b.
      const bool at_b = k > kCapRings;
      const int i = at_b ? k - (kCapRings + 1) : k;
      const float theta =
          static_cast<float>(M_PI) * (at_b ? 0.5f + 0.5f * static_cast<float>(i) / kCapRings : 0.5f * static_cast<float>(i) / kCapRings);
      const Eigen::Vector3f centre = at_b ? b : a;
      for (int j = 0; j <= kSegments; ++j) {
        const float phi = 2.0f * static_cast<float>(M_PI) * static_cast<float>(j) / kSegments;
        const Eigen::Vector3f n = (-std::cos(theta)) * axis + std::sin(theta) * (std::cos(phi) * v + std::sin(phi) * w);
        const Eigen::Vector3f p = centre + r * n;
        positions.push_back(p);
        normals.push_back(n.normalized());
        const float t = length > 0 ? std::clamp((p - a).dot(axis) / length, 0.0f, 1.0f) : 0.5f;
        Eigen::Matrix<std::uint16_t, 1, 4> jt(static_cast<std::uint16_t>(joint), 0, 0, 0);
        Eigen::Vector4f wt(1, 0, 0, 0);
        if (after >= 0 && t > 1 - kBlend) {
          const float s = 0.5f * (t - (1 - kBlend)) / kBlend;
          jt(1) = static_cast<std::uint16_t>(after);
          wt = {1 - s, s, 0, 0};
        } else if (before >= 0 && t < kBlend) {
          const float s = 0.5f * (kBlend - t) / kBlend;
          jt(1) = static_cast<std::uint16_t>(before);
          wt = {1 - s, s, 0, 0};
        }
        joints.push_back(jt);
        weights.push_back(wt);
      }
    }
    const std::uint32_t stride = kSegments + 1;
    const auto start = indices.size();
    for (int k = 0; k + 1 < rings; ++k) {
      for (int j = 0; j < kSegments; ++j) {
        const std::uint32_t i0 = first + k * stride + j, i1 = i0 + 1, i2 = i0 + stride, i3 = i2 + 1;
        indices.insert(indices.end(), {i0, i2, i1, i1, i2, i3});
      }
    }
    // Counter-clockwise seen from outside: check one non-degenerate triangle, flip all if needed.
    for (std::size_t t = start; t + 2 < indices.size(); t += 3) {
      const Eigen::Vector3f &p0 = positions[indices[t]], &p1 = positions[indices[t + 1]], &p2 = positions[indices[t + 2]];
      const Eigen::Vector3f c = (p1 - p0).cross(p2 - p0);
      if (c.norm() < 1e-9f) continue;
      if (c.dot(normals[indices[t]] + normals[indices[t + 1]] + normals[indices[t + 2]]) < 0) {
        for (std::size_t u = start; u + 2 < indices.size(); u += 3) std::swap(indices[u + 1], indices[u + 2]);
      }
      break;
    }
  }
};

int idx(J j) { return static_cast<int>(j); }
const Eigen::Vector3f& at(J j) { return kJointPositions[idx(j)]; }

}  // namespace

Avatar capsule_man_avatar() {
  Builder b;
  // Torso and pelvis (torso joint), neck, head and nose (head joint: the nose shows where it faces).
  b.capsule(at(J::kTorso) + Eigen::Vector3f(0, 0.02f, 0), at(J::kNeck) - Eigen::Vector3f(0, 0.06f, 0), 0.14f, idx(J::kTorso), -1, idx(J::kNeck));
  b.capsule(at(J::kLeftHip), at(J::kRightHip), 0.1f, idx(J::kTorso));
  b.capsule(at(J::kNeck), at(J::kHead), 0.05f, idx(J::kNeck), idx(J::kTorso), idx(J::kHead));
  // The head sphere sits a little back, so that a live face placed at the chin anchor (whose
  // surface lies about as far forward as its chin) covers its front; the nose stays under it.
  b.capsule(at(J::kHead) + Eigen::Vector3f(0, 0.095f, -0.02f), at(J::kHead) + Eigen::Vector3f(0, 0.105f, -0.02f), 0.1f, idx(J::kHead));
  b.capsule(at(J::kHead) + Eigen::Vector3f(0, 0.075f, 0.06f), at(J::kHead) + Eigen::Vector3f(0, 0.075f, 0.07f), 0.016f, idx(J::kHead));
  // Arms and legs: joint -> child, skinned to the joint, blended into its parent and child.
  struct Bone {
    J from, to;
    float radius;
    int before, after;
  };
  const Bone bones[] = {
      {J::kLeftCollar, J::kLeftShoulder, 0.05f, -1, idx(J::kLeftShoulder)},
      {J::kLeftShoulder, J::kLeftElbow, 0.05f, idx(J::kLeftCollar), idx(J::kLeftElbow)},
      {J::kLeftElbow, J::kLeftWrist, 0.042f, idx(J::kLeftShoulder), idx(J::kLeftWrist)},
      {J::kRightCollar, J::kRightShoulder, 0.05f, -1, idx(J::kRightShoulder)},
      {J::kRightShoulder, J::kRightElbow, 0.05f, idx(J::kRightCollar), idx(J::kRightElbow)},
      {J::kRightElbow, J::kRightWrist, 0.042f, idx(J::kRightShoulder), idx(J::kRightWrist)},
      {J::kLeftHip, J::kLeftKnee, 0.07f, idx(J::kTorso), idx(J::kLeftKnee)},
      {J::kLeftKnee, J::kLeftFoot, 0.055f, idx(J::kLeftHip), idx(J::kLeftFoot)},
      {J::kRightHip, J::kRightKnee, 0.07f, idx(J::kTorso), idx(J::kRightKnee)},
      {J::kRightKnee, J::kRightFoot, 0.055f, idx(J::kRightHip), idx(J::kRightFoot)},
  };
  for (const Bone& bone : bones) b.capsule(at(bone.from), at(bone.to), bone.radius, idx(bone.from), bone.before, bone.after);
  // Hands and feet, rigid on the wrist and ankle.
  b.capsule(at(J::kLeftWrist), at(J::kLeftWrist) + Eigen::Vector3f(0.13f, 0, 0), 0.035f, idx(J::kLeftWrist));
  b.capsule(at(J::kRightWrist), at(J::kRightWrist) - Eigen::Vector3f(0.13f, 0, 0), 0.035f, idx(J::kRightWrist));
  b.capsule(at(J::kLeftFoot), at(J::kLeftFoot) + Eigen::Vector3f(0, -0.03f, 0.16f), 0.045f, idx(J::kLeftFoot));
  b.capsule(at(J::kRightFoot), at(J::kRightFoot) + Eigen::Vector3f(0, -0.03f, 0.16f), 0.045f, idx(J::kRightFoot));

  const auto n = static_cast<Eigen::Index>(b.positions.size());
  gltf::Primitive prim;
  prim.positions.resize(n, 3);
  prim.normals = gltf::Vectors3(n, 3);
  prim.joints0 = gltf::Joints4(n, 4);
  prim.weights0 = gltf::Vectors4(n, 4);
  for (Eigen::Index i = 0; i < n; ++i) {
    prim.positions.row(i) = b.positions[i].transpose();
    prim.normals->row(i) = b.normals[i].transpose();
    prim.joints0->row(i) = b.joints[i];
    prim.weights0->row(i) = b.weights[i].transpose();
  }
  prim.indices = b.indices;

  gltf::Document doc;
  doc.nodes.resize(kJointCount + 1);
  gltf::Skin skin;
  skin.name = "CapsuleMan";
  for (int j = 0; j < kJointCount; ++j) {
    gltf::Node& node = doc.nodes[j];
    node.name = kNodeNames[j];
    const auto parent = schema::joint_parent(static_cast<J>(j));
    node.translation = parent ? Eigen::Vector3f(kJointPositions[j] - kJointPositions[static_cast<int>(*parent)]) : kJointPositions[j];
    if (parent) doc.nodes[static_cast<int>(*parent)].children.push_back(static_cast<std::size_t>(j));
    skin.joints.push_back(static_cast<std::size_t>(j));
    Eigen::Matrix4f inverse_bind = Eigen::Matrix4f::Identity();
    inverse_bind.topRightCorner<3, 1>() = -kJointPositions[j];
    skin.inverse_bind_matrices.push_back(inverse_bind);
  }
  skin.skeleton = 0;
  gltf::Node& body = doc.nodes[kJointCount];
  body.name = "CapsuleManBody";
  body.mesh = 0;
  body.skin = 0;
  gltf::Mesh mesh;
  mesh.name = "CapsuleMan";
  mesh.primitives.push_back(prim);
  doc.meshes.push_back(std::move(mesh));
  doc.skins.push_back(std::move(skin));
  doc.scenes.push_back({"Scene", {0, static_cast<std::size_t>(kJointCount)}});
  doc.scene = 0;
  doc = gltf::link_parents(std::move(doc));

  Avatar a;
  a.source = "capsule-man";
  a.bind_world = gltf::world_matrices(doc).value();  // a tree built above: cannot fail
  SkinnedPart part;
  part.node = kJointCount;
  part.mesh = 0;
  part.primitive = 0;
  part.skin = 0;
  part.positions = prim.positions;
  part.normals = *prim.normals;
  part.joints = *prim.joints0;
  part.weights = *prim.weights0;
  part.indices = prim.indices;
  part.base_color = Eigen::Vector4f(0.62f, 0.70f, 0.82f, 1.0f);
  a.parts.push_back(std::move(part));
  for (int j = 0; j < kJointCount; ++j) a.joint_nodes[j] = static_cast<std::size_t>(j);
  a.head_node = static_cast<std::size_t>(idx(J::kHead));
  a.chin_offset = kChinOffset;
  Eigen::Matrix4f chin = Eigen::Matrix4f::Identity();
  chin.topRightCorner<3, 1>() = kChinOffset;
  a.chin_anchor_bind = a.bind_world[*a.head_node] * chin;
  a.bind_bounds.setEmpty();
  for (const Eigen::Vector3f& p : b.positions) a.bind_bounds.extend(p);
  a.document = std::move(doc);
  detail::prepare_posing(a);  // pose_order, follows, node_joint, root_node, bind_joint_matrices: as load_avatar
  return a;
}

}  // namespace avateer::avatar
