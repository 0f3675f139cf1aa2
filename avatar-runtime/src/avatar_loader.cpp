// load_avatar: a glTF document turned into drawable parts, a bone map, the chin anchor and what
// posing needs (avatar.h).
#include <algorithm>
#include <cmath>

#include "avatar_internal.h"
#include "avateer/avatar_runtime/skinning.h"
#include "avateer/gltf_io/geometry.h"
#include "avateer/gltf_io/io.h"

namespace avateer::avatar {
namespace {

constexpr const char* kTurnNodeName = "avateer:vrm0-turn";

// VRM 0.x faces -Z: a new root node turning everything by 180 degrees about +Y. Every node
// without a parent becomes its child, and every scene shows it alone.
gltf::Document turn_vrm0(gltf::Document doc) {
  gltf::Node turn;
  turn.name = kTurnNodeName;
  turn.rotation = Eigen::Quaternionf(0.0f, 0.0f, 1.0f, 0.0f);  // w x y z: exactly 180 degrees about +Y
  for (std::size_t n = 0; n < doc.nodes.size(); ++n) {
    if (!doc.nodes[n].parent) turn.children.push_back(n);
  }
  const std::size_t index = doc.nodes.size();
  doc.nodes.push_back(std::move(turn));
  for (gltf::Scene& s : doc.scenes) s.nodes = {index};
  return gltf::link_parents(std::move(doc));
}

// The nodes the default scene shows (doc.scene, else scenes[0], else every root), in index order.
std::vector<bool> shown_nodes(const gltf::Document& doc) {
  std::vector<std::size_t> stack;
  if (!doc.scenes.empty()) {
    const gltf::Scene& s = doc.scenes[doc.scene.value_or(0)];
    stack.assign(s.nodes.begin(), s.nodes.end());
  } else {
    for (std::size_t n = 0; n < doc.nodes.size(); ++n) {
      if (!doc.nodes[n].parent) stack.push_back(n);
    }
  }
  std::vector<bool> shown(doc.nodes.size(), false);
  while (!stack.empty()) {
    const std::size_t n = stack.back();
    stack.pop_back();
    if (shown[n]) continue;
    shown[n] = true;
    stack.insert(stack.end(), doc.nodes[n].children.begin(), doc.nodes[n].children.end());
  }
  return shown;
}

// Area-weighted vertex normals of a triangle list; +Z where no proper triangle touches a vertex.
gltf::Vectors3 face_normals(const gltf::Vectors3& positions, const std::vector<std::uint32_t>& indices) {
  gltf::Vectors3 n = gltf::Vectors3::Zero(positions.rows(), 3);
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const Eigen::Vector3f a = positions.row(indices[t]), b = positions.row(indices[t + 1]), c = positions.row(indices[t + 2]);
    const Eigen::RowVector3f f = (b - a).cross(c - a).transpose();  // length = twice the area
    for (int k = 0; k < 3; ++k) n.row(indices[t + static_cast<std::size_t>(k)]) += f;
  }
  for (Eigen::Index v = 0; v < n.rows(); ++v) {
    const float len = n.row(v).norm();
    if (len > 0.0f && std::isfinite(len))
      n.row(v) /= len;
    else
      n.row(v) << 0.0f, 0.0f, 1.0f;
  }
  return n;
}

// L1 normalisation (avatar.h); returns the number of rows that summed to zero.
int normalise_weights(gltf::Vectors4& w, gltf::Joints4& j) {
  int zero = 0;
  for (Eigen::Index v = 0; v < w.rows(); ++v) {
    w.row(v) = w.row(v).cwiseMax(0.0f);
    const float sum = w.row(v).sum();
    if (sum > 0.0f) {
      w.row(v) /= sum;
    } else {
      w.row(v) << 1.0f, 0.0f, 0.0f, 0.0f;
      j.row(v).setZero();
      ++zero;
    }
  }
  return zero;
}

SkinnedPart make_part(const gltf::Document& doc, std::size_t node, std::size_t k) {
  const gltf::Node& n = doc.nodes[node];
  const gltf::Mesh& mesh = doc.meshes[*n.mesh];
  const gltf::Primitive& prim = mesh.primitives[k];
  SkinnedPart p;
  p.node = node;
  p.mesh = *n.mesh;
  p.primitive = k;
  p.skin = n.skin;
  p.positions = prim.positions;
  p.normals = prim.normals ? *prim.normals : face_normals(prim.positions, prim.indices);
  p.uv0 = prim.uv0;
  const Eigen::Index rows = prim.positions.rows();
  if (n.skin) {
    p.joints = *prim.joints0;
    p.weights = *prim.weights0;
    p.zero_weight_vertices = normalise_weights(p.weights, p.joints);
  } else {
    p.joints = gltf::Joints4::Zero(rows, 4);
    p.weights = gltf::Vectors4::Zero(rows, 4);
    p.weights.col(0).setOnes();
  }
  p.indices = prim.indices;
  const bool any_normals =
      std::any_of(prim.targets.begin(), prim.targets.end(), [](const gltf::MorphTarget& t) { return t.normal_deltas.has_value(); });
  for (std::size_t t = 0; t < prim.targets.size(); ++t) {
    p.target_names.push_back(t < mesh.target_names.size() ? mesh.target_names[t] : std::to_string(t));
    p.target_deltas.push_back(prim.targets[t].position_deltas);
    if (any_normals) {
      p.target_normal_deltas.push_back(prim.targets[t].normal_deltas ? *prim.targets[t].normal_deltas : gltf::Vectors3::Zero(rows, 3));
    }
  }
  p.default_weights = gltf::morph_weights(doc, node);
  if (prim.material && *prim.material < doc.materials.size()) p.base_color = doc.materials[*prim.material].base_color;
  return p;
}

}  // namespace

Result<Avatar> load_avatar(const std::filesystem::path& path, const AvatarOptions& options) {
  auto doc = gltf::read_gltf(path);
  if (!doc) return doc.error();
  Avatar a;
  a.source = path.string();
  const detail::VrmVersion vrm = detail::vrm_version(*doc);
  a.turned = vrm == detail::VrmVersion::k0;
  a.document = a.turned ? turn_vrm0(std::move(*doc)) : std::move(*doc);
  auto world = gltf::world_matrices(a.document);
  if (!world) return world.error().with_source(a.source);
  a.bind_world = std::move(*world);

  const std::vector<bool> shown = shown_nodes(a.document);
  bool skinned = false;
  for (std::size_t n = 0; n < a.document.nodes.size(); ++n) {
    const gltf::Node& node = a.document.nodes[n];
    if (!shown[n] || !node.mesh) continue;
    skinned = skinned || node.skin.has_value();
    for (std::size_t k = 0; k < a.document.meshes[*node.mesh].primitives.size(); ++k) {
      a.parts.push_back(make_part(a.document, n, k));
    }
  }
  if (!skinned) {
    return Error(ErrorKind::kInvalid, a.source, "nodes", "no node of the default scene has both a mesh and a skin (an avatar needs a skinned mesh)");
  }

  BoneMap map;
  if (options.bone_map) {
    auto m = read_bone_map(*options.bone_map);
    if (!m) return m.error();
    map = std::move(*m);
    auto joints = detail::joints_from_bone_map(map, a.document, options.bone_map->string(), a.source);
    if (!joints) return joints.error();
    a.joint_nodes = *joints;
    a.rule = BoneMapRule::kFile;
  } else if (vrm != detail::VrmVersion::kNone) {
    auto joints = detail::joints_from_vrm(a.document, a.source);
    if (!joints) return joints.error();
    a.joint_nodes = *joints;
    a.rule = vrm == detail::VrmVersion::k1 ? BoneMapRule::kVrm1 : BoneMapRule::kVrm0;
  } else {
    a.joint_nodes = detail::joints_from_names(a.document);
    a.rule = BoneMapRule::kNames;
  }
  for (int j = 0; j < kJointCount; ++j) {
    if (!a.joint_nodes[static_cast<std::size_t>(j)]) a.unmapped.push_back(detail::name_of(j));
  }
  a.expressions = map.expressions;
  a.chin_offset = map.chin_offset.value_or(kDefaultChinOffset);
  a.head_node = a.joint_nodes[static_cast<std::size_t>(Joint::kHead)];
  if (a.head_node) {
    a.chin_anchor_bind.setIdentity();
    a.chin_anchor_bind.topRightCorner<3, 1>() = a.bind_world[*a.head_node].topRightCorner<3, 1>() + a.chin_offset;
  }
  detail::prepare_posing(a);

  const AvatarPose bind = bind_pose(a);
  for (const SkinnedPart& part : a.parts) {
    const gltf::Vectors3 v = skin_positions(part, part_joint_matrices(bind, part));
    for (Eigen::Index r = 0; r < v.rows(); ++r) a.bind_bounds.extend(Eigen::Vector3f(v.row(r).transpose()));
  }
  return a;
}

std::vector<float> expression_weights(const Avatar& avatar, const SkinnedPart& part, std::span<const schema::NamedWeight> weights) {
  std::vector<float> out = part.default_weights;
  out.resize(part.target_names.size(), 0.0f);
  std::vector<float> sum(out.size(), 0.0f);
  std::vector<bool> driven(out.size(), false);
  for (const BoneMap::Expression& e : avatar.expressions) {
    const auto t = std::find(part.target_names.begin(), part.target_names.end(), e.target);
    if (t == part.target_names.end()) continue;
    const auto w = std::find_if(weights.begin(), weights.end(), [&](const schema::NamedWeight& x) { return x.name == e.weight; });
    if (w == weights.end() || !std::isfinite(w->value)) continue;
    const auto k = static_cast<std::size_t>(t - part.target_names.begin());
    sum[k] += e.gain * w->value;
    driven[k] = true;
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (driven[k]) out[k] = std::clamp(sum[k], 0.0f, 1.0f);
  }
  return out;
}

}  // namespace avateer::avatar
