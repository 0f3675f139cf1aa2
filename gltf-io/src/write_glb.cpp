// The writer: Document → GLB. The JSON is written here (json_writer.h), not by tinygltf: the
// Debian tinygltf 2.7 serializer writes an object with no properties as `null` (an all-default
// node, an unnamed empty scene), which no reader accepts, and a channel without a node as
// "node": -1. One buffer in the BIN chunk; every buffer view starts on a 4-byte boundary.
#include <algorithm>
#include <cstring>
#include <exception>

#include "accessors.h"
#include "avateer/data_schema/files.h"
#include "avateer/gltf_io/io.h"
#include "json_writer.h"

namespace avateer::gltf {
namespace {

using detail::JsonWriter;

constexpr std::size_t kMaxGlbBytes = 0x7fffffff;  // what the reader accepts
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

struct ViewRecord {
  std::size_t offset = 0;
  std::size_t length = 0;
  int target = 0;  // 0: none
};

struct AccessorRecord {
  std::size_t view = 0;
  int component_type = 0;
  const char* type = "SCALAR";
  std::size_t count = 0;
  std::vector<float> min, max;  // empty: not written
};

class Builder {
 public:
  // count elements of `components` floats; min/max per component when `bounds`.
  std::size_t floats(const float* values, std::size_t count, const char* type, std::size_t components, bool bounds, int target = 0) {
    AccessorRecord a;
    a.view = view(values, count * components * sizeof(float), target);
    a.component_type = detail::kFloat;
    a.type = type;
    a.count = count;
    if (bounds && count > 0) {
      a.min.assign(values, values + components);
      a.max = a.min;
      for (std::size_t i = 1; i < count; ++i) {
        for (std::size_t c = 0; c < components; ++c) {
          a.min[c] = std::min(a.min[c], values[i * components + c]);
          a.max[c] = std::max(a.max[c], values[i * components + c]);
        }
      }
    }
    return accessor(std::move(a));
  }

  std::size_t joints(const Joints4& j) {
    AccessorRecord a;
    a.view = view(j.data(), static_cast<std::size_t>(j.size()) * sizeof(std::uint16_t), kArrayBuffer);
    a.component_type = detail::kUnsignedShort;
    a.type = "VEC4";
    a.count = static_cast<std::size_t>(j.rows());
    return accessor(std::move(a));
  }

  // Unsigned short indices when every index is below 65535 (the restart value), else uint.
  std::size_t indices(const std::vector<std::uint32_t>& idx, std::size_t vertex_count) {
    AccessorRecord a;
    a.count = idx.size();
    if (vertex_count <= 65535) {
      const std::vector<std::uint16_t> narrow(idx.begin(), idx.end());
      a.view = view(narrow.data(), narrow.size() * 2, kElementArrayBuffer);
      a.component_type = detail::kUnsignedShort;
    } else {
      a.view = view(idx.data(), idx.size() * 4, kElementArrayBuffer);
      a.component_type = detail::kUnsignedInt;
    }
    return accessor(std::move(a));
  }

  const std::vector<std::uint8_t>& bin() const { return bin_; }

  void write_accessors_and_views(JsonWriter& w) const {
    if (!accessors_.empty()) {
      w.key("accessors");
      w.begin_array();
      for (const AccessorRecord& a : accessors_) {
        w.begin_object();
        w.member("bufferView", a.view);
        w.member("componentType", a.component_type);
        w.member("count", a.count);
        w.member("type", a.type);
        if (!a.min.empty()) {
          w.member_array("min", a.min);
          w.member_array("max", a.max);
        }
        w.end_object();
      }
      w.end_array();
    }
    if (!views_.empty()) {
      w.key("bufferViews");
      w.begin_array();
      for (const ViewRecord& v : views_) {
        w.begin_object();
        w.member("buffer", std::size_t{0});
        w.member("byteOffset", v.offset);
        w.member("byteLength", v.length);
        if (v.target) w.member("target", v.target);
        w.end_object();
      }
      w.end_array();
      w.key("buffers");
      w.begin_array();
      w.begin_object();
      w.member("byteLength", bin_.size());
      w.end_object();
      w.end_array();
    }
  }

 private:
  std::size_t view(const void* bytes, std::size_t size, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    views_.push_back({bin_.size(), size, target});
    const auto* p = static_cast<const std::uint8_t*>(bytes);
    bin_.insert(bin_.end(), p, p + size);
    return views_.size() - 1;
  }
  std::size_t accessor(AccessorRecord a) {
    accessors_.push_back(std::move(a));
    return accessors_.size() - 1;
  }

  std::vector<std::uint8_t> bin_;
  std::vector<ViewRecord> views_;
  std::vector<AccessorRecord> accessors_;
};

void write_primitive(JsonWriter& w, Builder& b, const Primitive& p) {
  const std::size_t n = static_cast<std::size_t>(p.positions.rows());
  w.begin_object();
  w.key("attributes");
  w.begin_object();
  w.member("POSITION", b.floats(p.positions.data(), n, "VEC3", 3, true, kArrayBuffer));
  if (p.normals) w.member("NORMAL", b.floats(p.normals->data(), n, "VEC3", 3, false, kArrayBuffer));
  if (p.uv0) w.member("TEXCOORD_0", b.floats(p.uv0->data(), n, "VEC2", 2, false, kArrayBuffer));
  if (p.joints0) w.member("JOINTS_0", b.joints(*p.joints0));
  if (p.weights0) w.member("WEIGHTS_0", b.floats(p.weights0->data(), n, "VEC4", 4, false, kArrayBuffer));
  w.end_object();
  w.member("indices", b.indices(p.indices, n));
  if (p.material) w.member("material", *p.material);
  w.member("mode", 4);
  if (!p.targets.empty()) {
    w.key("targets");
    w.begin_array();
    for (const MorphTarget& t : p.targets) {
      w.begin_object();
      w.member("POSITION", b.floats(t.position_deltas.data(), n, "VEC3", 3, true, kArrayBuffer));
      if (t.normal_deltas) w.member("NORMAL", b.floats(t.normal_deltas->data(), n, "VEC3", 3, false, kArrayBuffer));
      w.end_object();
    }
    w.end_array();
  }
  w.end_object();
}

void write_mesh(JsonWriter& w, Builder& b, const Mesh& mesh) {
  w.begin_object();
  if (!mesh.name.empty()) w.member("name", mesh.name);
  w.key("primitives");
  w.begin_array();
  for (const Primitive& p : mesh.primitives) write_primitive(w, b, p);
  w.end_array();
  if (!mesh.weights.empty()) w.member_array("weights", mesh.weights);
  if (!mesh.target_names.empty()) {
    w.key("extras");
    w.begin_object();
    w.member_array("targetNames", mesh.target_names);
    w.end_object();
  }
  w.end_object();
}

// Every member is optional in glTF; an all-default node is written as {}.
void write_node(JsonWriter& w, const Node& n) {
  w.begin_object();
  if (!n.name.empty()) w.member("name", n.name);
  if (!n.children.empty()) w.member_array("children", n.children);
  if (n.matrix) {
    w.member_array("matrix", n.matrix->data(), 16);  // Eigen's default storage is column-major, as glTF's
  } else {
    if (n.translation != Eigen::Vector3f::Zero()) w.member_array("translation", n.translation.data(), 3);
    if (n.rotation.coeffs() != Eigen::Quaternionf::Identity().coeffs()) {
      w.member_array("rotation", n.rotation.coeffs().data(), 4);  // Eigen stores x, y, z, w, as glTF
    }
    if (n.scale != Eigen::Vector3f::Ones()) w.member_array("scale", n.scale.data(), 3);
  }
  if (n.mesh) w.member("mesh", *n.mesh);
  if (n.skin) w.member("skin", *n.skin);
  if (!n.weights.empty()) w.member_array("weights", n.weights);
  w.end_object();
}

void write_skin(JsonWriter& w, Builder& b, const Skin& s) {
  std::vector<float> ibm;
  ibm.reserve(16 * s.inverse_bind_matrices.size());
  for (const Eigen::Matrix4f& m : s.inverse_bind_matrices) ibm.insert(ibm.end(), m.data(), m.data() + 16);
  w.begin_object();
  if (!s.name.empty()) w.member("name", s.name);
  w.member_array("joints", s.joints);
  w.member("inverseBindMatrices", b.floats(ibm.data(), s.inverse_bind_matrices.size(), "MAT4", 16, false));
  if (s.skeleton) w.member("skeleton", *s.skeleton);
  w.end_object();
}

const char* path_name(AnimationPath p) {
  switch (p) {
    case AnimationPath::kTranslation: return "translation";
    case AnimationPath::kRotation: return "rotation";
    case AnimationPath::kScale: return "scale";
    case AnimationPath::kWeights: return "weights";
  }
  return "translation";
}

const char* interpolation_name(Interpolation i) {
  switch (i) {
    case Interpolation::kLinear: return "LINEAR";
    case Interpolation::kStep: return "STEP";
    case Interpolation::kCubicSpline: return "CUBICSPLINE";
  }
  return "LINEAR";
}

void write_animation(JsonWriter& w, Builder& b, const Animation& a) {
  w.begin_object();
  if (!a.name.empty()) w.member("name", a.name);
  w.key("samplers");
  w.begin_array();
  for (std::size_t s = 0; s < a.samplers.size(); ++s) {
    const AnimationSampler& sampler = a.samplers[s];
    // The output accessor's type follows the first channel that animates a node with it.
    const char* type = "SCALAR";
    std::size_t components = 1;
    for (const AnimationChannel& c : a.channels) {
      if (c.sampler != s || !c.node) continue;
      if (c.path == AnimationPath::kRotation)
        type = "VEC4", components = 4;
      else if (c.path != AnimationPath::kWeights)
        type = "VEC3", components = 3;
      break;
    }
    w.begin_object();
    w.member("input", b.floats(sampler.times.data(), sampler.times.size(), "SCALAR", 1, true));
    w.member("output", b.floats(sampler.values.data(), sampler.values.size() / components, type, components, false));
    w.member("interpolation", interpolation_name(sampler.interpolation));
    w.end_object();
  }
  w.end_array();
  w.key("channels");
  w.begin_array();
  for (const AnimationChannel& c : a.channels) {
    w.begin_object();
    w.member("sampler", c.sampler);
    w.key("target");
    w.begin_object();
    if (c.node) w.member("node", *c.node);
    w.member("path", path_name(c.path));
    w.end_object();
    w.end_object();
  }
  w.end_array();
  w.end_object();
}

template <class T, class Each>
void write_list(JsonWriter& w, const char* key, const std::vector<T>& items, Each each) {
  if (items.empty()) return;
  w.key(key);
  w.begin_array();
  for (const T& item : items) each(item);
  w.end_array();
}

void put_u32(std::string& out, std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); }  // little-endian host

}  // namespace

Result<std::string> encode_glb(const Document& doc) {
  if (Status s = validate(doc, "document"); !s) return s.error();
  try {
    Builder b;
    JsonWriter w;
    w.begin_object();
    w.key("asset");
    w.begin_object();
    w.member("version", "2.0");
    w.member("generator", "avateer gltf-io");
    w.end_object();
    if (doc.scene) w.member("scene", *doc.scene);
    write_list(w, "scenes", doc.scenes, [&](const Scene& s) {
      w.begin_object();
      if (!s.name.empty()) w.member("name", s.name);
      if (!s.nodes.empty()) w.member_array("nodes", s.nodes);
      w.end_object();
    });
    write_list(w, "nodes", doc.nodes, [&](const Node& n) { write_node(w, n); });
    write_list(w, "meshes", doc.meshes, [&](const Mesh& m) { write_mesh(w, b, m); });
    write_list(w, "skins", doc.skins, [&](const Skin& s) { write_skin(w, b, s); });
    write_list(w, "animations", doc.animations, [&](const Animation& a) { write_animation(w, b, a); });
    write_list(w, "materials", doc.materials, [&](const Material& m) {
      w.begin_object();
      if (!m.name.empty()) w.member("name", m.name);
      w.key("pbrMetallicRoughness");
      w.begin_object();
      w.member_array("baseColorFactor", m.base_color.data(), 4);
      w.end_object();
      w.end_object();
    });
    if (!doc.extensions.empty()) {
      w.key("extensionsUsed");
      w.begin_array();
      for (const auto& e : doc.extensions) w.value(e.first);
      w.end_array();
      w.key("extensions");
      w.begin_object();
      for (const auto& [name, text] : doc.extensions) {
        w.key(name);
        w.raw(text);  // validate() checked it is a JSON object in the normal form
      }
      w.end_object();
    }
    b.write_accessors_and_views(w);
    w.end_object();

    std::string json = w.text();
    while (json.size() % 4 != 0) json += ' ';
    const std::vector<std::uint8_t>& bin = b.bin();
    const std::size_t bin_padded = (bin.size() + 3) / 4 * 4;
    const std::size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin_padded);
    if (total > kMaxGlbBytes) {
      return Error(ErrorKind::kTooLarge, "document", "", std::to_string(total) + " bytes, more than a GLB the reader accepts");
    }
    std::string out;
    out.reserve(total);
    out += "glTF";
    put_u32(out, 2);
    put_u32(out, static_cast<std::uint32_t>(total));
    put_u32(out, static_cast<std::uint32_t>(json.size()));
    put_u32(out, 0x4E4F534A);  // JSON
    out += json;
    if (!bin.empty()) {
      put_u32(out, static_cast<std::uint32_t>(bin_padded));
      put_u32(out, 0x004E4942);  // BIN
      out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
      out.append(bin_padded - bin.size(), '\0');
    }
    return out;
  } catch (const std::bad_alloc&) {
    return Error(ErrorKind::kTooLarge, "document", "", "out of memory while encoding");
  }
}

Status write_glb(const std::filesystem::path& path, const Document& doc) {
  auto bytes = encode_glb(doc);
  if (!bytes) return bytes.error().with_source(path.string());
  return schema::write_file_atomic(path, *bytes);
}

}  // namespace avateer::gltf
