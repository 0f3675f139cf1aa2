// Posing (pose_avatar, bind_pose) and the bind rig for Algorithm 1 (retarget_rig), with the
// load-time preparation both walk (prepare_posing). See avatar.h for the rules.
//
// Every node's world matrix is written as world = D * bind_world with D rigid ("motion"): an
// unmapped node takes the D of the node it follows; a node mapped to joint j takes
// D = [R_j | D_f(b) - R_j b], b its bind origin and D_f the followed node's motion, so that its
// world linear part is R_j * A_bind and its origin goes where D_f carries b. At the bind pose every
// D is exactly the identity, so bind_world comes back bit for bit.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "avatar_internal.h"
#include "avateer/avatar_runtime/skinning.h"
#include "avateer/data_schema/check.h"

namespace avateer::avatar {
namespace {

using detail::JointNodes;

bool is_limb(int j) {
  const auto joint = static_cast<Joint>(j);
  return joint == Joint::kLeftElbow || joint == Joint::kLeftWrist || joint == Joint::kRightElbow || joint == Joint::kRightWrist ||
         joint == Joint::kLeftKnee || joint == Joint::kLeftFoot || joint == Joint::kRightKnee || joint == Joint::kRightFoot;
}

std::optional<int> parent_joint(int j) {
  const auto p = schema::joint_parent(static_cast<Joint>(j));
  return p ? std::optional<int>(static_cast<int>(*p)) : std::nullopt;
}

// True when `node` is `ancestor` or below it, following `up` (a parent per node).
bool below(const std::vector<std::optional<std::size_t>>& up, std::size_t node, std::size_t ancestor) {
  std::optional<std::size_t> n = node;
  for (std::size_t steps = 0; n && steps <= up.size(); ++steps, n = up[*n]) {
    if (*n == ancestor) return true;
  }
  return false;
}

Eigen::Matrix3f rotation_of(const Eigen::Quaternionf& q) {
  const float norm = q.norm();
  if (!std::isfinite(norm) || norm < 1e-6f) return Eigen::Matrix3f::Identity();
  return q.normalized().toRotationMatrix();  // exact for the identity
}

}  // namespace

namespace detail {

void prepare_posing(Avatar& a) {
  const std::size_t n = a.document.nodes.size();
  std::vector<std::optional<std::size_t>> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = a.document.nodes[i].parent;
  a.node_joint.assign(n, -1);
  for (int j = 0; j < kJointCount; ++j) {
    if (const auto node = a.joint_nodes[static_cast<std::size_t>(j)]) a.node_joint[*node] = j;
  }
  // Limb joints not below their (nearest mapped) 17-joint parent's node follow that node.
  a.follows = parent;
  for (int j = 0; j < kJointCount; ++j) {
    const auto node = a.joint_nodes[static_cast<std::size_t>(j)];
    if (!node || !is_limb(j)) continue;
    std::optional<int> p = parent_joint(j);
    while (p && !a.joint_nodes[static_cast<std::size_t>(*p)]) p = parent_joint(*p);
    if (!p) continue;
    const std::size_t pn = *a.joint_nodes[static_cast<std::size_t>(*p)];
    if (below(parent, *node, pn) || below(a.follows, pn, *node)) continue;  // already below, or a cycle
    a.follows[*node] = pn;
  }
  // pose_order: depth first over `follows`.
  std::vector<std::vector<std::size_t>> kids(n);
  std::vector<std::size_t> stack;
  for (std::size_t i = 0; i < n; ++i) {
    if (a.follows[i])
      kids[*a.follows[i]].push_back(i);
    else
      stack.push_back(i);
  }
  a.pose_order.clear();
  std::reverse(stack.begin(), stack.end());
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    a.pose_order.push_back(i);
    stack.insert(stack.end(), kids[i].rbegin(), kids[i].rend());
  }
  // root_node: the deepest common glTF ancestor (or self) of every mapped node.
  a.root_node.reset();
  std::optional<std::vector<std::size_t>> common;  // root-first path
  for (std::size_t i = 0; i < n; ++i) {
    if (a.node_joint[i] < 0) continue;
    std::vector<std::size_t> path;
    for (std::optional<std::size_t> m = i; m && path.size() <= n; m = parent[*m]) path.push_back(*m);
    std::reverse(path.begin(), path.end());
    if (!common) {
      common = path;
      continue;
    }
    std::size_t k = 0;
    while (k < common->size() && k < path.size() && (*common)[k] == path[k]) ++k;
    common->resize(k);
  }
  if (common && !common->empty()) a.root_node = common->back();
  // The bind pose's joint matrices.
  a.bind_joint_matrices.clear();
  for (const gltf::Skin& s : a.document.skins) {
    std::vector<Eigen::Matrix4f> m(s.joints.size());
    for (std::size_t k = 0; k < s.joints.size(); ++k) m[k] = a.bind_world[s.joints[k]] * s.inverse_bind_matrices[k];
    a.bind_joint_matrices.push_back(std::move(m));
  }
}

}  // namespace detail

void pose_avatar(const Avatar& a, const RetargetedPose& pose, const std::optional<Eigen::Quaternionf>& head_rotation, AvatarPose& out) {
  const std::size_t n = a.bind_world.size();
  AVATEER_CHECK(a.pose_order.size() == n && a.follows.size() == n && a.node_joint.size() == n)
      << "pose_avatar: the Avatar was not made by load_avatar (" << n << " nodes, " << a.pose_order.size() << " in pose_order)";
  out.world.resize(n);
  out.motion.resize(n);
  for (std::size_t i : a.pose_order) {
    const Eigen::Matrix4f parent_motion = a.follows[i] ? out.motion[*a.follows[i]] : Eigen::Matrix4f::Identity();
    Eigen::Matrix4f d = parent_motion;
    if (const int j = a.node_joint[i]; j >= 0) {
      const bool head = j == static_cast<int>(Joint::kHead) && head_rotation;
      const Eigen::Matrix3f r = rotation_of(head ? *head_rotation : pose.global[static_cast<std::size_t>(j)]);
      const Eigen::Vector3f b = a.bind_world[i].topRightCorner<3, 1>();
      const Eigen::Vector3f carried = parent_motion.topLeftCorner<3, 3>() * b + parent_motion.topRightCorner<3, 1>();
      d.setIdentity();
      d.topLeftCorner<3, 3>() = r;
      d.topRightCorner<3, 1>() = carried - r * b;
    }
    if (a.root_node == i) d.topRightCorner<3, 1>() += pose.root_translation;
    out.motion[i] = d;
    out.world[i] = d * a.bind_world[i];
  }
  out.joint_matrices.resize(a.document.skins.size());
  for (std::size_t s = 0; s < a.document.skins.size(); ++s) {
    const auto& joints = a.document.skins[s].joints;
    out.joint_matrices[s].resize(joints.size());
    for (std::size_t k = 0; k < joints.size(); ++k) {
      out.joint_matrices[s][k] = out.motion[joints[k]] * a.bind_joint_matrices[s][k];
    }
  }
  const std::optional<std::size_t> anchor = a.head_node ? a.head_node : a.root_node;
  out.chin_anchor = anchor ? Eigen::Matrix4f(out.motion[*anchor] * a.chin_anchor_bind) : a.chin_anchor_bind;
}

AvatarPose pose_avatar(const Avatar& avatar, const RetargetedPose& pose, const std::optional<Eigen::Quaternionf>& head_rotation) {
  AvatarPose out;
  pose_avatar(avatar, pose, head_rotation, out);
  return out;
}

AvatarPose bind_pose(const Avatar& avatar) {
  RetargetedPose identity;
  for (auto& q : identity.global) q.setIdentity();
  for (auto& q : identity.local) q.setIdentity();
  return pose_avatar(avatar, identity);
}

std::span<const Eigen::Matrix4f> part_joint_matrices(const AvatarPose& pose, const SkinnedPart& part) {
  if (part.skin) return pose.joint_matrices.at(*part.skin);
  return std::span<const Eigen::Matrix4f>(&pose.world.at(part.node), 1);
}

RetargetRig retarget_rig(const Avatar& a) {
  RetargetRig rig;
  const std::size_t n = a.document.nodes.size();
  for (int j = 0; j < kJointCount; ++j) {
    if (const auto node = a.joint_nodes[static_cast<std::size_t>(j)]) {
      rig.bind_positions[static_cast<std::size_t>(j)] = a.bind_world[*node].topRightCorner<3, 1>();
    }
  }
  // Tip joints: mapped, with no mapped 17-joint descendant.
  std::array<bool, kJointCount> tip{};
  for (int j = 0; j < kJointCount; ++j) tip[static_cast<std::size_t>(j)] = a.joint_nodes[static_cast<std::size_t>(j)].has_value();
  for (int j = 0; j < kJointCount; ++j) {
    if (!a.joint_nodes[static_cast<std::size_t>(j)]) continue;
    for (auto p = parent_joint(j); p; p = parent_joint(*p)) tip[static_cast<std::size_t>(*p)] = false;
  }
  // owner[node]: the joint of the nearest mapped glTF ancestor (or self), or -1.
  std::vector<int> owner(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    std::optional<std::size_t> m = i;
    for (std::size_t steps = 0; m && steps <= n && owner[i] < 0; ++steps, m = a.document.nodes[*m].parent) {
      owner[i] = a.node_joint[*m];
    }
  }
  std::array<Eigen::Vector3d, kJointCount> sum{};
  std::array<long, kJointCount> count{};
  for (auto& s : sum) s.setZero();
  const AvatarPose bind = bind_pose(a);
  for (const SkinnedPart& part : a.parts) {
    const gltf::Vectors3 v = skin_positions(part, part_joint_matrices(bind, part));
    for (Eigen::Index r = 0; r < v.rows(); ++r) {
      Eigen::Index best = 0;
      part.weights.row(r).maxCoeff(&best);
      const std::size_t node = part.skin ? a.document.skins[*part.skin].joints[part.joints(r, best)] : part.node;
      const int j = owner[node];
      if (j < 0 || !tip[static_cast<std::size_t>(j)]) continue;
      sum[static_cast<std::size_t>(j)] += v.row(r).transpose().cast<double>();
      ++count[static_cast<std::size_t>(j)];
    }
  }
  const float size = a.bind_bounds.isEmpty() ? 1.0f : a.bind_bounds.diagonal().norm();
  for (int j = 0; j < kJointCount; ++j) {
    const auto k = static_cast<std::size_t>(j);
    if (!tip[k] || count[k] == 0) continue;
    const Eigen::Vector3f c = (sum[k] / static_cast<double>(count[k])).cast<float>();
    if ((c - *rig.bind_positions[k]).norm() > 1e-6f * size) rig.bind_tips[k] = c;
  }
  return rig;
}

}  // namespace avateer::avatar
