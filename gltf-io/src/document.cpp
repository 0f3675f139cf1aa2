// Equality and first_difference for the Document types, and link_parents.
#include "avateer/gltf_io/document.h"

#include <sstream>
#include <type_traits>

#include "hierarchy.h"

namespace avateer::gltf {
namespace {

using detail::at;
using Diff = std::optional<std::string>;

std::string show(float v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

Diff differs(const std::string& path, const std::string& what) { return path + ": " + what; }

template <class Derived>
Diff diff_matrix(const std::string& path, const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return differs(path,
                   std::to_string(a.rows()) + "x" + std::to_string(a.cols()) + " vs " + std::to_string(b.rows()) + "x" + std::to_string(b.cols()));
  }
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      if (!(a(r, c) == b(r, c))) {
        return differs(path, "row " + std::to_string(r) + " column " + std::to_string(c) + ": " + show(static_cast<float>(a(r, c))) + " vs " +
                                 show(static_cast<float>(b(r, c))));
      }
    }
  }
  return std::nullopt;
}

template <class M>
Diff diff_optional_matrix(const std::string& path, const std::optional<M>& a, const std::optional<M>& b) {
  if (a.has_value() != b.has_value()) return differs(path, a ? "present vs absent" : "absent vs present");
  if (!a) return std::nullopt;
  return diff_matrix(path, *a, *b);
}

Diff diff_string(const std::string& path, const std::string& a, const std::string& b) {
  if (a != b) return differs(path, "'" + a + "' vs '" + b + "'");
  return std::nullopt;
}

Diff diff_index(const std::string& path, const std::optional<std::size_t>& a, const std::optional<std::size_t>& b) {
  if (a == b) return std::nullopt;
  auto s = [](const std::optional<std::size_t>& v) { return v ? std::to_string(*v) : std::string("none"); };
  return differs(path, s(a) + " vs " + s(b));
}

template <class T>
Diff diff_values(const std::string& path, const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return differs(path, std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " items");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!(a[i] == b[i])) {
      if constexpr (std::is_floating_point_v<T>)
        return differs(at(path, i), show(a[i]) + " vs " + show(b[i]));
      else if constexpr (std::is_integral_v<T>)
        return differs(at(path, i), std::to_string(a[i]) + " vs " + std::to_string(b[i]));
      else
        return differs(at(path, i), "'" + a[i] + "' vs '" + b[i] + "'");
    }
  }
  return std::nullopt;
}

// Compares two vectors of structs item by item with `each(path, a, b)`.
template <class T, class Each>
Diff diff_each(const std::string& path, const std::vector<T>& a, const std::vector<T>& b, Each each) {
  if (a.size() != b.size()) return differs(path, std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " items");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (Diff d = each(at(path, i), a[i], b[i])) return d;
  }
  return std::nullopt;
}

Diff diff_target(const std::string& p, const MorphTarget& a, const MorphTarget& b) {
  if (Diff d = diff_matrix(p + ".position_deltas", a.position_deltas, b.position_deltas)) return d;
  return diff_optional_matrix(p + ".normal_deltas", a.normal_deltas, b.normal_deltas);
}

Diff diff_primitive(const std::string& p, const Primitive& a, const Primitive& b) {
  if (Diff d = diff_matrix(p + ".positions", a.positions, b.positions)) return d;
  if (Diff d = diff_optional_matrix(p + ".normals", a.normals, b.normals)) return d;
  if (Diff d = diff_optional_matrix(p + ".uv0", a.uv0, b.uv0)) return d;
  if (Diff d = diff_optional_matrix(p + ".joints0", a.joints0, b.joints0)) return d;
  if (Diff d = diff_optional_matrix(p + ".weights0", a.weights0, b.weights0)) return d;
  if (Diff d = diff_values(p + ".indices", a.indices, b.indices)) return d;
  if (Diff d = diff_index(p + ".material", a.material, b.material)) return d;
  return diff_each(p + ".targets", a.targets, b.targets, diff_target);
}

Diff diff_mesh(const std::string& p, const Mesh& a, const Mesh& b) {
  if (Diff d = diff_string(p + ".name", a.name, b.name)) return d;
  if (Diff d = diff_values(p + ".weights", a.weights, b.weights)) return d;
  if (Diff d = diff_values(p + ".target_names", a.target_names, b.target_names)) return d;
  return diff_each(p + ".primitives", a.primitives, b.primitives, diff_primitive);
}

Diff diff_node(const std::string& p, const Node& a, const Node& b) {
  if (Diff d = diff_string(p + ".name", a.name, b.name)) return d;
  if (Diff d = diff_index(p + ".parent", a.parent, b.parent)) return d;
  if (Diff d = diff_values(p + ".children", a.children, b.children)) return d;
  if (Diff d = diff_matrix(p + ".translation", a.translation, b.translation)) return d;
  if (Diff d = diff_matrix(p + ".rotation", a.rotation.coeffs(), b.rotation.coeffs())) return d;
  if (Diff d = diff_matrix(p + ".scale", a.scale, b.scale)) return d;
  if (Diff d = diff_optional_matrix(p + ".matrix", a.matrix, b.matrix)) return d;
  if (Diff d = diff_index(p + ".mesh", a.mesh, b.mesh)) return d;
  if (Diff d = diff_index(p + ".skin", a.skin, b.skin)) return d;
  return diff_values(p + ".weights", a.weights, b.weights);
}

Diff diff_skin(const std::string& p, const Skin& a, const Skin& b) {
  if (Diff d = diff_string(p + ".name", a.name, b.name)) return d;
  if (Diff d = diff_values(p + ".joints", a.joints, b.joints)) return d;
  if (Diff d = diff_each(p + ".inverse_bind_matrices", a.inverse_bind_matrices, b.inverse_bind_matrices,
                         [](const std::string& q, const Eigen::Matrix4f& x, const Eigen::Matrix4f& y) { return diff_matrix(q, x, y); })) {
    return d;
  }
  return diff_index(p + ".skeleton", a.skeleton, b.skeleton);
}

Diff diff_sampler(const std::string& p, const AnimationSampler& a, const AnimationSampler& b) {
  if (a.interpolation != b.interpolation) return differs(p + ".interpolation", "differs");
  if (Diff d = diff_values(p + ".times", a.times, b.times)) return d;
  return diff_values(p + ".values", a.values, b.values);
}

Diff diff_channel(const std::string& p, const AnimationChannel& a, const AnimationChannel& b) {
  if (a.sampler != b.sampler) return differs(p + ".sampler", std::to_string(a.sampler) + " vs " + std::to_string(b.sampler));
  if (Diff d = diff_index(p + ".node", a.node, b.node)) return d;
  if (a.path != b.path) return differs(p + ".path", "differs");
  return std::nullopt;
}

Diff diff_animation(const std::string& p, const Animation& a, const Animation& b) {
  if (Diff d = diff_string(p + ".name", a.name, b.name)) return d;
  if (Diff d = diff_each(p + ".samplers", a.samplers, b.samplers, diff_sampler)) return d;
  return diff_each(p + ".channels", a.channels, b.channels, diff_channel);
}

Diff diff_scene(const std::string& p, const Scene& a, const Scene& b) {
  if (Diff d = diff_string(p + ".name", a.name, b.name)) return d;
  return diff_values(p + ".nodes", a.nodes, b.nodes);
}

Diff diff_material(const std::string& p, const Material& a, const Material& b) {
  if (Diff d = diff_string(p + ".name", a.name, b.name)) return d;
  return diff_matrix(p + ".base_color", a.base_color, b.base_color);
}

Diff diff_extensions(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  for (const auto& [name, text] : a) {
    auto it = b.find(name);
    if (it == b.end()) return differs("extensions." + name, "present vs absent");
    if (Diff d = diff_string("extensions." + name, text, it->second)) return d;
  }
  for (const auto& [name, text] : b) {
    if (!a.count(name)) return differs("extensions." + name, "absent vs present");
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> first_difference(const Document& a, const Document& b) {
  if (Diff d = diff_each("nodes", a.nodes, b.nodes, diff_node)) return d;
  if (Diff d = diff_each("meshes", a.meshes, b.meshes, diff_mesh)) return d;
  if (Diff d = diff_each("skins", a.skins, b.skins, diff_skin)) return d;
  if (Diff d = diff_each("animations", a.animations, b.animations, diff_animation)) return d;
  if (Diff d = diff_each("scenes", a.scenes, b.scenes, diff_scene)) return d;
  if (Diff d = diff_index("scene", a.scene, b.scene)) return d;
  if (Diff d = diff_each("materials", a.materials, b.materials, diff_material)) return d;
  return diff_extensions(a.extensions, b.extensions);
}

bool operator==(const MorphTarget& a, const MorphTarget& b) { return !diff_target("", a, b); }
bool operator==(const Primitive& a, const Primitive& b) { return !diff_primitive("", a, b); }
bool operator==(const Mesh& a, const Mesh& b) { return !diff_mesh("", a, b); }
bool operator==(const Node& a, const Node& b) { return !diff_node("", a, b); }
bool operator==(const Skin& a, const Skin& b) { return !diff_skin("", a, b); }
bool operator==(const AnimationSampler& a, const AnimationSampler& b) { return !diff_sampler("", a, b); }
bool operator==(const AnimationChannel& a, const AnimationChannel& b) { return !diff_channel("", a, b); }
bool operator==(const Animation& a, const Animation& b) { return !diff_animation("", a, b); }
bool operator==(const Scene& a, const Scene& b) { return !diff_scene("", a, b); }
bool operator==(const Material& a, const Material& b) { return !diff_material("", a, b); }
bool operator==(const Document& a, const Document& b) { return !first_difference(a, b); }

Document link_parents(Document doc) {
  for (Node& n : doc.nodes) n.parent.reset();
  for (std::size_t i = 0; i < doc.nodes.size(); ++i) {
    for (std::size_t c : doc.nodes[i].children) {
      if (c < doc.nodes.size() && !doc.nodes[c].parent) doc.nodes[c].parent = i;
    }
  }
  return doc;
}

}  // namespace avateer::gltf
