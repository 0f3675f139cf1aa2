// validate(): the invariants every Document from the reader satisfies and the writer relies on.
// Field paths use glTF names (attributes.POSITION, targets[k].NORMAL, extras.targetNames) so that
// an error in a file and an error in a Document built in code read the same.
#include <cmath>
#include <set>
#include <sstream>

#include "avateer/gltf_io/document.h"
#include "hierarchy.h"

namespace avateer::gltf {
namespace {

using detail::at;

class Validator {
 public:
  Validator(const Document& doc, const std::string& source) : doc_(doc), source_(source) {}

  Status run() {
    auto forest = detail::build_forest(doc_.nodes, source_);
    if (!forest) return forest.error();
    for (std::size_t i = 0; i < doc_.nodes.size(); ++i) {
      if (doc_.nodes[i].parent != forest->parent[i]) {
        auto s = [](const std::optional<std::size_t>& v) { return v ? std::to_string(*v) : std::string("none"); };
        return fail(at("nodes", i) + ".parent",
                    "is " + s(doc_.nodes[i].parent) + " but the children lists say " + s(forest->parent[i]) + " (see link_parents)");
      }
    }
    for (std::size_t m = 0; m < doc_.meshes.size(); ++m) {
      if (Status s = mesh(m); !s) return s;
    }
    for (std::size_t i = 0; i < doc_.nodes.size(); ++i) {
      if (Status s = node(i); !s) return s;
    }
    for (std::size_t k = 0; k < doc_.skins.size(); ++k) {
      if (Status s = skin(k); !s) return s;
    }
    for (std::size_t a = 0; a < doc_.animations.size(); ++a) {
      if (Status s = animation(a); !s) return s;
    }
    for (std::size_t s = 0; s < doc_.scenes.size(); ++s) {
      if (Status st = utf8(at("scenes", s) + ".name", doc_.scenes[s].name); !st) return st;
      const auto& roots = doc_.scenes[s].nodes;
      for (std::size_t k = 0; k < roots.size(); ++k) {
        const std::string field = at(at("scenes", s) + ".nodes", k);
        if (Status st = index(field, roots[k], doc_.nodes.size(), "nodes"); !st) return st;
        if (doc_.nodes[roots[k]].parent) {
          return fail(field, "nodes[" + std::to_string(roots[k]) + "] is not a root (its parent is nodes[" +
                                 std::to_string(*doc_.nodes[roots[k]].parent) + "])");
        }
      }
    }
    if (doc_.scene) {
      if (Status st = index("scene", *doc_.scene, doc_.scenes.size(), "scenes"); !st) return st;
    }
    for (std::size_t m = 0; m < doc_.materials.size(); ++m) {
      const std::string mp = at("materials", m);
      if (Status st = utf8(mp + ".name", doc_.materials[m].name); !st) return st;
      if (Status st = finite(mp + ".pbrMetallicRoughness.baseColorFactor", doc_.materials[m].base_color.transpose(), "row"); !st) {
        return st;
      }
    }
    for (const auto& [name, text] : doc_.extensions) {
      const std::string field = "extensions." + name;
      if (name.empty()) return fail("extensions", "an extension name is empty");
      if (Status st = utf8("extensions", name); !st) return st;
      auto normal = normal_extension_json(text);
      if (!normal) return fail(field, normal.error().what());
      if (*normal != text) return fail(field, "is not in the normal form (see normal_extension_json)");
    }
    return Ok{};
  }

 private:
  Error fail(const std::string& field, const std::string& what) const { return Error(ErrorKind::kInvalid, source_, field, what); }

  Status index(const std::string& field, std::size_t i, std::size_t n, const char* what) const {
    if (i < n) return Ok{};
    return fail(field, "index " + std::to_string(i) + " is out of range (" + std::to_string(n) + " " + what + ")");
  }

  // Names must be valid UTF-8 (JSON text is UTF-8; the reader's JSON parser refuses anything else).
  Status utf8(const std::string& field, const std::string& s) const {
    std::size_t i = 0;
    while (i < s.size()) {
      const auto c = static_cast<unsigned char>(s[i]);
      const std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
      bool ok = len != 0 && i + len <= s.size();
      std::uint32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
      for (std::size_t k = 1; ok && k < len; ++k) {
        const auto d = static_cast<unsigned char>(s[i + k]);
        ok = (d >> 6) == 0x2;
        cp = (cp << 6) | (d & 0x3F);
      }
      // No overlong forms, no surrogates, nothing above U+10FFFF.
      ok = ok && !(len == 2 && cp < 0x80) && !(len == 3 && cp < 0x800) && !(len == 4 && cp < 0x10000) && !(cp >= 0xD800 && cp <= 0xDFFF) &&
           cp <= 0x10FFFF;
      if (!ok) return fail(field, "is not valid UTF-8 (byte " + std::to_string(i) + ")");
      i += len;
    }
    return Ok{};
  }

  template <class Derived>
  Status finite(const std::string& field, const Eigen::MatrixBase<Derived>& m, const char* row_name) const {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      for (Eigen::Index c = 0; c < m.cols(); ++c) {
        if (!std::isfinite(m(r, c))) {
          std::ostringstream s;
          s << row_name << " " << r << " component " << c << " is " << m(r, c) << ", expected a finite number";
          return fail(field, s.str());
        }
      }
    }
    return Ok{};
  }

  Status finite(const std::string& field, const std::vector<float>& v) const {
    return finite(field, Eigen::Map<const Eigen::RowVectorXf>(v.data(), static_cast<Eigen::Index>(v.size())), "row");
  }

  template <class Derived>
  Status per_vertex(const std::string& field, const Eigen::MatrixBase<Derived>& m, Eigen::Index n) const {
    if (m.rows() != n) {
      return fail(field, "has " + std::to_string(m.rows()) + " rows, expected the vertex count " + std::to_string(n));
    }
    return Ok{};
  }

  Status primitive(const std::string& p, const Primitive& prim) {
    const Eigen::Index n = prim.positions.rows();
    if (n < 1) return fail(p + ".attributes.POSITION", "has no vertices");
    if (Status s = finite(p + ".attributes.POSITION", prim.positions, "vertex"); !s) return s;
    if (prim.normals) {
      if (Status s = per_vertex(p + ".attributes.NORMAL", *prim.normals, n); !s) return s;
      if (Status s = finite(p + ".attributes.NORMAL", *prim.normals, "vertex"); !s) return s;
    }
    if (prim.uv0) {
      if (Status s = per_vertex(p + ".attributes.TEXCOORD_0", *prim.uv0, n); !s) return s;
      if (Status s = finite(p + ".attributes.TEXCOORD_0", *prim.uv0, "vertex"); !s) return s;
    }
    if (prim.joints0.has_value() != prim.weights0.has_value()) {
      return fail(p + ".attributes", prim.joints0 ? "has JOINTS_0 without WEIGHTS_0" : "has WEIGHTS_0 without JOINTS_0");
    }
    if (prim.joints0) {
      if (Status s = per_vertex(p + ".attributes.JOINTS_0", *prim.joints0, n); !s) return s;
      if (Status s = per_vertex(p + ".attributes.WEIGHTS_0", *prim.weights0, n); !s) return s;
      if (Status s = finite(p + ".attributes.WEIGHTS_0", *prim.weights0, "vertex"); !s) return s;
    }
    if (prim.material) {
      if (Status s = index(p + ".material", *prim.material, doc_.materials.size(), "materials"); !s) return s;
    }
    if (prim.indices.empty()) return fail(p + ".indices", "a primitive needs at least one triangle");
    if (prim.indices.size() % 3 != 0) {
      return fail(p + ".indices", "has " + std::to_string(prim.indices.size()) + " indices, not a multiple of 3");
    }
    for (std::size_t k = 0; k < prim.indices.size(); ++k) {
      if (prim.indices[k] >= static_cast<std::uint64_t>(n)) {
        return fail(p + ".indices", "index " + std::to_string(prim.indices[k]) + " at position " + std::to_string(k) +
                                        " is not below the vertex count " + std::to_string(n));
      }
    }
    for (std::size_t t = 0; t < prim.targets.size(); ++t) {
      const std::string tp = at(p + ".targets", t);
      const MorphTarget& target = prim.targets[t];
      if (Status s = per_vertex(tp + ".POSITION", target.position_deltas, n); !s) return s;
      if (Status s = finite(tp + ".POSITION", target.position_deltas, "vertex"); !s) return s;
      if (target.normal_deltas) {
        if (Status s = per_vertex(tp + ".NORMAL", *target.normal_deltas, n); !s) return s;
        if (Status s = finite(tp + ".NORMAL", *target.normal_deltas, "vertex"); !s) return s;
      }
    }
    return Ok{};
  }

  Status mesh(std::size_t m) {
    const Mesh& mesh = doc_.meshes[m];
    const std::string mp = at("meshes", m);
    if (Status s = utf8(mp + ".name", mesh.name); !s) return s;
    for (std::size_t t = 0; t < mesh.target_names.size(); ++t) {
      if (Status s = utf8(at(mp + ".extras.targetNames", t), mesh.target_names[t]); !s) return s;
    }
    if (mesh.primitives.empty()) return fail(mp + ".primitives", "a mesh needs at least one primitive");
    const std::size_t k = mesh.primitives[0].targets.size();
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const std::string pp = at(mp + ".primitives", p);
      if (mesh.primitives[p].targets.size() != k) {
        return fail(pp + ".targets", "has " + std::to_string(mesh.primitives[p].targets.size()) + " morph targets, primitives[0] has " +
                                         std::to_string(k) + " (every primitive of a mesh has the same targets)");
      }
      if (Status s = primitive(pp, mesh.primitives[p]); !s) return s;
    }
    if (mesh.weights.size() != k) {
      return fail(mp + ".weights",
                  "has " + std::to_string(mesh.weights.size()) + " weights, expected one per morph target (" + std::to_string(k) + ")");
    }
    if (Status s = finite(mp + ".weights", mesh.weights); !s) return s;
    if (!mesh.target_names.empty() && mesh.target_names.size() != k) {
      return fail(mp + ".extras.targetNames",
                  "has " + std::to_string(mesh.target_names.size()) + " names, expected none or one per morph target (" + std::to_string(k) + ")");
    }
    return Ok{};
  }

  Status node(std::size_t i) {
    const Node& n = doc_.nodes[i];
    const std::string np = at("nodes", i);
    if (Status s = utf8(np + ".name", n.name); !s) return s;
    if (Status s = finite(np + ".translation", n.translation.transpose(), "row"); !s) return s;
    if (Status s = finite(np + ".rotation", n.rotation.coeffs().transpose(), "row"); !s) return s;
    if (Status s = finite(np + ".scale", n.scale.transpose(), "row"); !s) return s;
    if (n.matrix) {
      if (Status s = finite(np + ".matrix", *n.matrix, "row"); !s) return s;
      if (n.translation != Eigen::Vector3f::Zero() || n.rotation.coeffs() != Eigen::Quaternionf::Identity().coeffs() ||
          n.scale != Eigen::Vector3f::Ones()) {
        return fail(np + ".matrix", "a node has either a matrix or translation/rotation/scale, not both");
      }
    }
    if (Status s = finite(np + ".weights", n.weights); !s) return s;
    if (n.mesh) {
      if (Status s = index(np + ".mesh", *n.mesh, doc_.meshes.size(), "meshes"); !s) return s;
    }
    const Mesh* mesh = n.mesh ? &doc_.meshes[*n.mesh] : nullptr;
    if (!n.weights.empty()) {
      if (!mesh) return fail(np + ".weights", "morph weights on a node without a mesh");
      if (n.weights.size() != mesh->weights.size()) {
        return fail(np + ".weights",
                    "has " + std::to_string(n.weights.size()) + " weights, its mesh has " + std::to_string(mesh->weights.size()) + " morph targets");
      }
    }
    if (n.skin) {
      if (Status s = index(np + ".skin", *n.skin, doc_.skins.size(), "skins"); !s) return s;
      if (!mesh) return fail(np + ".skin", "a skin on a node without a mesh");
      const std::size_t joint_count = doc_.skins[*n.skin].joints.size();
      for (std::size_t p = 0; p < mesh->primitives.size(); ++p) {
        const std::string pp = at(at("meshes", *n.mesh) + ".primitives", p) + ".attributes.JOINTS_0";
        const auto& joints = mesh->primitives[p].joints0;
        if (!joints) return fail(pp, "is missing, but the mesh is skinned by " + np);
        for (Eigen::Index v = 0; v < joints->rows(); ++v) {
          for (int c = 0; c < 4; ++c) {
            if ((*joints)(v, c) >= joint_count) {
              return fail(pp, "joint " + std::to_string((*joints)(v, c)) + " at vertex " + std::to_string(v) + " is not below skins[" +
                                  std::to_string(*n.skin) + "]'s joint count " + std::to_string(joint_count) + " (skinned by " + np + ")");
            }
          }
        }
      }
    }
    return Ok{};
  }

  Status skin(std::size_t k) {
    const Skin& s = doc_.skins[k];
    const std::string sp = at("skins", k);
    if (Status st = utf8(sp + ".name", s.name); !st) return st;
    if (s.joints.empty()) return fail(sp + ".joints", "a skin needs at least one joint");
    std::set<std::size_t> seen;
    for (std::size_t j = 0; j < s.joints.size(); ++j) {
      if (Status st = index(at(sp + ".joints", j), s.joints[j], doc_.nodes.size(), "nodes"); !st) return st;
      if (!seen.insert(s.joints[j]).second) {
        return fail(at(sp + ".joints", j), "nodes[" + std::to_string(s.joints[j]) + "] is listed twice");
      }
    }
    if (s.inverse_bind_matrices.size() != s.joints.size()) {
      return fail(sp + ".inverseBindMatrices", "has " + std::to_string(s.inverse_bind_matrices.size()) + " matrices, expected one per joint (" +
                                                   std::to_string(s.joints.size()) + ")");
    }
    for (std::size_t j = 0; j < s.inverse_bind_matrices.size(); ++j) {
      if (Status st = finite(at(sp + ".inverseBindMatrices", j), s.inverse_bind_matrices[j], "row"); !st) return st;
    }
    if (s.skeleton) {
      if (Status st = index(sp + ".skeleton", *s.skeleton, doc_.nodes.size(), "nodes"); !st) return st;
    }
    return Ok{};
  }

  Status animation(std::size_t a) {
    const Animation& anim = doc_.animations[a];
    const std::string ap = at("animations", a);
    if (Status st = utf8(ap + ".name", anim.name); !st) return st;
    if (anim.samplers.empty()) return fail(ap + ".samplers", "an animation needs at least one sampler");
    if (anim.channels.empty()) return fail(ap + ".channels", "an animation needs at least one channel");
    for (std::size_t s = 0; s < anim.samplers.size(); ++s) {
      const AnimationSampler& sampler = anim.samplers[s];
      const std::string sp = at(ap + ".samplers", s);
      if (sampler.times.empty()) return fail(sp + ".input", "a sampler needs at least one keyframe");
      if (Status st = finite(sp + ".input", sampler.times); !st) return st;
      for (std::size_t t = 1; t < sampler.times.size(); ++t) {
        if (!(sampler.times[t] > sampler.times[t - 1])) {
          return fail(sp + ".input",
                      "time " + std::to_string(t) + " is not after time " + std::to_string(t - 1) + " (keyframe times must be strictly increasing)");
        }
      }
      if (sampler.values.empty()) return fail(sp + ".output", "a sampler needs at least one value");
      if (Status st = finite(sp + ".output", sampler.values); !st) return st;
    }
    for (std::size_t c = 0; c < anim.channels.size(); ++c) {
      const AnimationChannel& ch = anim.channels[c];
      const std::string cp = at(ap + ".channels", c);
      if (Status st = index(cp + ".sampler", ch.sampler, anim.samplers.size(), "samplers"); !st) return st;
      if (!ch.node) continue;
      if (Status st = index(cp + ".target.node", *ch.node, doc_.nodes.size(), "nodes"); !st) return st;
      std::size_t components = 3;
      if (ch.path == AnimationPath::kRotation) components = 4;
      if (ch.path == AnimationPath::kWeights) {
        const Node& n = doc_.nodes[*ch.node];
        if (!n.mesh) return fail(cp + ".target.path", "animates weights of a node without a mesh");
        components = doc_.meshes[*n.mesh].weights.size();
        if (components == 0) return fail(cp + ".target.path", "animates weights of a mesh without morph targets");
      }
      const AnimationSampler& sampler = anim.samplers[ch.sampler];
      const std::size_t per_key = sampler.interpolation == Interpolation::kCubicSpline ? 3 * components : components;
      if (sampler.values.size() != sampler.times.size() * per_key) {
        return fail(at(ap + ".samplers", ch.sampler) + ".output", "has " + std::to_string(sampler.values.size()) + " values, expected " +
                                                                      std::to_string(sampler.times.size() * per_key) + " (" +
                                                                      std::to_string(sampler.times.size()) + " keyframes x " +
                                                                      std::to_string(per_key) + " for channels[" + std::to_string(c) + "])");
      }
    }
    return Ok{};
  }

  const Document& doc_;
  const std::string& source_;
};

}  // namespace

Status validate(const Document& doc, const std::string& source) { return Validator(doc, source).run(); }

}  // namespace avateer::gltf
