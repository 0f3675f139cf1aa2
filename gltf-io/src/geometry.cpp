#include "avateer/gltf_io/geometry.h"

#include <cstdio>
#include <cstdlib>

#include "avateer/data_schema/check.h"
#include "hierarchy.h"

namespace avateer::gltf {
namespace {

// A programmer error (a precondition the caller broke): print the values and abort.
void require(bool ok, const char* function, std::size_t index, std::size_t size) {
  AVATEER_CHECK(ok) << "avateer::gltf::" << function << ": index " << index << " out of range (size " << size << ")";
}

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "", field, what); }

Status check_targets(const Primitive& p, const std::vector<float>& weights) {
  if (weights.size() != p.targets.size()) {
    return invalid("weights", std::to_string(weights.size()) + " weights for " + std::to_string(p.targets.size()) + " morph targets");
  }
  for (std::size_t k = 0; k < p.targets.size(); ++k) {
    if (p.targets[k].position_deltas.rows() != p.positions.rows()) {
      return invalid(detail::at("targets", k) + ".position_deltas",
                     std::to_string(p.targets[k].position_deltas.rows()) + " rows for " + std::to_string(p.positions.rows()) + " vertices");
    }
  }
  return Ok{};
}

}  // namespace

Eigen::Matrix4f local_matrix(const Node& node) {
  if (node.matrix) return *node.matrix;
  Eigen::Affine3f t = Eigen::Affine3f::Identity();
  t.translate(node.translation);
  t.rotate(node.rotation.normalized());
  t.scale(node.scale);
  return t.matrix();
}

Result<std::vector<Eigen::Matrix4f>> world_matrices(const Document& doc) {
  auto forest = detail::build_forest(doc.nodes, "");
  if (!forest) return forest.error();
  std::vector<Eigen::Matrix4f> world(doc.nodes.size(), Eigen::Matrix4f::Identity());
  for (std::size_t i : forest->order) {
    const Eigen::Matrix4f local = local_matrix(doc.nodes[i]);
    world[i] = forest->parent[i] ? Eigen::Matrix4f(world[*forest->parent[i]] * local) : local;
  }
  return world;
}

Eigen::Matrix4f mesh_matrix(const Document& doc, const std::vector<Eigen::Matrix4f>& world, std::size_t node) {
  require(node < doc.nodes.size(), "mesh_matrix", node, doc.nodes.size());
  require(world.size() == doc.nodes.size(), "mesh_matrix (world.size())", world.size(), doc.nodes.size());
  const Node& n = doc.nodes[node];
  if (n.mesh && n.skin) return Eigen::Matrix4f::Identity();  // glTF: a skinned mesh node's transform is ignored
  return world[node];
}

Result<std::vector<Eigen::Matrix4f>> joint_matrices(const Document& doc, const std::vector<Eigen::Matrix4f>& world, std::size_t skin) {
  if (skin >= doc.skins.size()) {
    return invalid("skin", "index " + std::to_string(skin) + " is out of range (" + std::to_string(doc.skins.size()) + " skins)");
  }
  if (world.size() != doc.nodes.size()) {
    return invalid("world", std::to_string(world.size()) + " matrices for " + std::to_string(doc.nodes.size()) + " nodes");
  }
  const Skin& s = doc.skins[skin];
  if (s.inverse_bind_matrices.size() != s.joints.size()) {
    return invalid(detail::at("skins", skin) + ".inverse_bind_matrices", "count differs from the joint count");
  }
  std::vector<Eigen::Matrix4f> out;
  out.reserve(s.joints.size());
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    if (s.joints[j] >= world.size()) {
      return invalid(detail::at(detail::at("skins", skin) + ".joints", j), "node index out of range");
    }
    out.push_back(world[s.joints[j]] * s.inverse_bind_matrices[j]);
  }
  return out;
}

std::vector<float> morph_weights(const Document& doc, std::size_t node) {
  require(node < doc.nodes.size(), "morph_weights", node, doc.nodes.size());
  const Node& n = doc.nodes[node];
  if (!n.weights.empty()) return n.weights;
  if (!n.mesh || *n.mesh >= doc.meshes.size()) return {};
  return doc.meshes[*n.mesh].weights;
}

Result<Vectors3> apply_morph_weights(const Primitive& primitive, const std::vector<float>& weights) {
  if (Status s = check_targets(primitive, weights); !s) return s.error();
  Vectors3 out = primitive.positions;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (weights[k] != 0.0f) out += weights[k] * primitive.targets[k].position_deltas;
  }
  return out;
}

Result<Vectors3> apply_morph_weights_to_normals(const Primitive& primitive, const std::vector<float>& weights) {
  if (Status s = check_targets(primitive, weights); !s) return s.error();
  if (!primitive.normals) return invalid("normals", "the primitive has no normals");
  Vectors3 out = *primitive.normals;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const auto& d = primitive.targets[k].normal_deltas;
    if (!d || weights[k] == 0.0f) continue;
    if (d->rows() != out.rows()) {
      return invalid(detail::at("targets", k) + ".normal_deltas",
                     std::to_string(d->rows()) + " rows for " + std::to_string(out.rows()) + " vertices");
    }
    out += weights[k] * *d;
  }
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    const float len = out.row(r).norm();
    if (len > 0.0f) out.row(r) /= len;
  }
  return out;
}

}  // namespace avateer::gltf
