// The reader: pre-checks the bytes (container.h), lets tinygltf parse the JSON, then converts the
// tinygltf::Model into a Document, describing each accessor for the checked decoder
// (accessors.h) and finally running validate(). With extensions.cpp (the root extensions as JSON
// text), the only files that include tinygltf.
//
// Debian's libtinygltf.so (2.7) holds the implementation, built with its defaults (stb_image,
// stb_image_write, the file system callbacks), so no TINYGLTF_* macro is defined here. The loader
// is given a no-op image loader and our own file system callbacks, so that neither stb_image nor
// wordexp nor an unrestricted fopen ever sees what an untrusted file names.
#include <tiny_gltf.h>

#include <algorithm>
#include <exception>
#include <numeric>

#include "accessors.h"
#include "avateer/data_schema/files.h"
#include "avateer/gltf_io/io.h"
#include "container.h"
#include "extensions.h"
#include "hierarchy.h"

namespace avateer::gltf {
namespace {

namespace fs = std::filesystem;
using detail::AccessorDesc;
using detail::at;
using detail::Use;
using detail::View;

constexpr std::size_t kTinygltfMaxBytes = 0x7fffffff;  // tinygltf takes unsigned int sizes

// ---- file system callbacks handed to tinygltf -------------------------------------------------

struct FsContext {
  std::optional<fs::path> base_dir;  // absent: reading from memory, no external files
  std::size_t max_bytes = 0;
  std::string refused;              // the last external name refused
  std::optional<Error> read_error;  // the last read that failed, in our terms
};

bool inside(const fs::path& base, const fs::path& p) {
  std::error_code ec;
  const fs::path b = fs::weakly_canonical(base, ec);
  if (ec) return false;
  const fs::path c = fs::weakly_canonical(p, ec);
  if (ec) return false;
  const fs::path rel = c.lexically_relative(b);
  return !rel.empty() && rel != "." && *rel.begin() != "..";
}

bool fs_exists(const std::string& path, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  std::error_code ec;
  if (!ctx->base_dir || !inside(*ctx->base_dir, path) || !fs::is_regular_file(path, ec)) {
    ctx->refused = path;
    return false;
  }
  return true;
}

std::string fs_expand(const std::string& path, void*) { return path; }  // no wordexp, no ~

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (!ctx->base_dir || !inside(*ctx->base_dir, path)) {
    if (err) *err = "refused";
    return false;
  }
  auto bytes = schema::read_file(path, ctx->max_bytes);
  if (!bytes) {
    ctx->read_error = bytes.error();
    if (err) *err = bytes.error().message();
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "the reader writes no files";
  return false;
}

// Images are not part of a Document: accept them undecoded.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

Result<tinygltf::Model> load_model(std::span<const std::uint8_t> bytes, const std::string& source, const std::optional<fs::path>& base_dir,
                                   const ReadOptions& options) {
  const std::size_t limit = std::min(options.max_input_bytes, kTinygltfMaxBytes);
  if (bytes.size() > limit) {
    return Error(ErrorKind::kTooLarge, source, "", std::to_string(bytes.size()) + " bytes, the limit is " + std::to_string(limit));
  }
  const bool binary = detail::looks_like_glb(bytes);
  std::size_t length = bytes.size();
  if (binary) {
    auto layout = detail::check_glb(bytes, source);
    if (!layout) return layout.error();
    length = layout->length;
    if (Status s = detail::check_json_depth(layout->json, options.max_json_depth, source); !s) return s.error();
  } else {
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (Status s = detail::looks_like_json(text, source); !s) return s.error();
    if (Status s = detail::check_json_depth(text, options.max_json_depth, source); !s) return s.error();
  }

  FsContext ctx;
  ctx.base_dir = base_dir;
  ctx.max_bytes = limit;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skip_image, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &ctx});
  tinygltf::Model model;
  std::string err;
  std::string warn;
  const std::string base = base_dir ? base_dir->string() : std::string();
  bool ok = false;
  try {
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), static_cast<unsigned int>(length), base, tinygltf::REQUIRE_VERSION);
    } else {
      ok = loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()), static_cast<unsigned int>(length), base,
                                      tinygltf::REQUIRE_VERSION);
    }
  } catch (const std::exception& e) {
    return Error(ErrorKind::kParse, source, "", std::string("tinygltf failed: ") + e.what());
  }
  if (!ok) {
    if (ctx.read_error) return ctx.read_error->with_source(source + " (" + ctx.read_error->source() + ")");
    if (!ctx.refused.empty() && err.find("File not found") != std::string::npos) {
      if (!base_dir) {
        return Error(ErrorKind::kUnsupported, source, "buffers",
                     "names an external file (" + trimmed(err) + "); reading from memory accepts only data URIs and GLB");
      }
      return Error(ErrorKind::kIo, source, "buffers", trimmed(err) + " (external files must lie inside " + base + ")");
    }
    return Error(ErrorKind::kParse, source, "", trimmed(err.empty() ? std::string("tinygltf refused the input") : err));
  }
  if (model.asset.version.rfind("2.", 0) != 0) {
    return Error(ErrorKind::kVersion, source, "asset.version", "this reader knows glTF 2.x, found '" + model.asset.version + "'");
  }
  for (const std::string& e : model.extensionsRequired) {
    if (!detail::geometry_neutral_extension(e)) {
      return Error(ErrorKind::kUnsupported, source, "extensionsRequired", "'" + e + "' is not supported");
    }
  }
  return model;
}

// ---- tinygltf::Model → Document -----------------------------------------------------------

template <int C>
using Rows = Eigen::Matrix<float, Eigen::Dynamic, C, C == 1 ? Eigen::ColMajor : Eigen::RowMajor>;

class Converter {
 public:
  Converter(const tinygltf::Model& model, const std::string& source, std::size_t budget) : m_(model), source_(source), budget_{budget} {}

  Result<Document> run() {
    Document doc;
    for (std::size_t i = 0; i < m_.nodes.size(); ++i) {
      auto n = node(i);
      if (!n) return n.error();
      doc.nodes.push_back(std::move(*n));
    }
    for (std::size_t i = 0; i < m_.meshes.size(); ++i) {
      auto mesh = this->mesh(i);
      if (!mesh) return mesh.error();
      doc.meshes.push_back(std::move(*mesh));
    }
    for (std::size_t i = 0; i < m_.skins.size(); ++i) {
      auto s = skin(i);
      if (!s) return s.error();
      doc.skins.push_back(std::move(*s));
    }
    for (std::size_t i = 0; i < m_.animations.size(); ++i) {
      auto a = animation(i);
      if (!a) return a.error();
      doc.animations.push_back(std::move(*a));
    }
    for (std::size_t i = 0; i < m_.scenes.size(); ++i) {
      Scene scene;
      scene.name = m_.scenes[i].name;
      auto roots = indices(m_.scenes[i].nodes, at("scenes", i) + ".nodes");
      if (!roots) return roots.error();
      scene.nodes = std::move(*roots);
      doc.scenes.push_back(std::move(scene));
    }
    auto scene = optional_index(m_.defaultScene, "scene");
    if (!scene) return scene.error();
    doc.scene = *scene;
    for (std::size_t i = 0; i < m_.materials.size(); ++i) {
      const tinygltf::Material& tm = m_.materials[i];
      const std::vector<double>& c = tm.pbrMetallicRoughness.baseColorFactor;
      if (c.size() != 4) {
        return invalid(at("materials", i) + ".pbrMetallicRoughness.baseColorFactor", "has " + std::to_string(c.size()) + " numbers, expected 4");
      }
      Material mat;
      mat.name = tm.name;
      for (int k = 0; k < 4; ++k) mat.base_color[k] = detail::to_float(c[static_cast<std::size_t>(k)]);
      doc.materials.push_back(std::move(mat));
    }
    doc.extensions = detail::extensions_json(m_.extensions);
    doc = link_parents(std::move(doc));
    if (Status s = validate(doc, source_); !s) return s.error();
    return doc;
  }

 private:
  Error invalid(const std::string& field, const std::string& what) const { return Error(ErrorKind::kInvalid, source_, field, what); }

  Result<std::optional<std::size_t>> optional_index(int v, const std::string& field) const {
    if (v == -1) return std::optional<std::size_t>();
    if (v < 0) return invalid(field, "is " + std::to_string(v) + ", expected an index >= 0");
    return std::optional<std::size_t>(static_cast<std::size_t>(v));
  }

  Result<std::vector<std::size_t>> indices(const std::vector<int>& v, const std::string& field) const {
    std::vector<std::size_t> out;
    out.reserve(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] < 0) return invalid(at(field, k), "is " + std::to_string(v[k]) + ", expected an index >= 0");
      out.push_back(static_cast<std::size_t>(v[k]));
    }
    return out;
  }

  Result<View> view(int index, const std::string& field) const {
    const std::string name = at("bufferViews", static_cast<std::size_t>(std::max(index, 0)));
    if (index < 0 || static_cast<std::size_t>(index) >= m_.bufferViews.size()) {
      return invalid(field, "bufferView " + std::to_string(index) + " is out of range (" + std::to_string(m_.bufferViews.size()) + " bufferViews)");
    }
    const tinygltf::BufferView& bv = m_.bufferViews[static_cast<std::size_t>(index)];
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m_.buffers.size()) {
      return invalid(field, name + ".buffer " + std::to_string(bv.buffer) + " is out of range (" + std::to_string(m_.buffers.size()) + " buffers)");
    }
    const std::vector<unsigned char>& data = m_.buffers[static_cast<std::size_t>(bv.buffer)].data;
    std::size_t end = 0;
    if (bv.byteLength == 0 || __builtin_add_overflow(bv.byteOffset, bv.byteLength, &end) || end > data.size()) {
      return invalid(field, name + " (byteOffset " + std::to_string(bv.byteOffset) + ", byteLength " + std::to_string(bv.byteLength) +
                                ") reaches outside buffers[" + std::to_string(bv.buffer) + "] (" + std::to_string(data.size()) + " bytes)");
    }
    if (bv.byteStride != 0 && (bv.byteStride < 4 || bv.byteStride > 252 || bv.byteStride % 4 != 0)) {
      return invalid(field, name + ".byteStride is " + std::to_string(bv.byteStride) + ", expected a multiple of 4 from 4 to 252");
    }
    return View{std::span<const std::uint8_t>(data.data() + bv.byteOffset, bv.byteLength), bv.byteStride, name};
  }

  Result<AccessorDesc> accessor(int index, const std::string& field) const {
    if (index < 0 || static_cast<std::size_t>(index) >= m_.accessors.size()) {
      return invalid(field, "accessor " + std::to_string(index) + " is out of range (" + std::to_string(m_.accessors.size()) + " accessors)");
    }
    const tinygltf::Accessor& a = m_.accessors[static_cast<std::size_t>(index)];
    AccessorDesc d;
    d.name = at("accessors", static_cast<std::size_t>(index));
    d.component_type = a.componentType;
    d.count = a.count;
    d.normalized = a.normalized;
    d.byte_offset = a.byteOffset;
    switch (a.type) {
      case TINYGLTF_TYPE_SCALAR: d.components = 1, d.type_name = "SCALAR"; break;
      case TINYGLTF_TYPE_VEC2: d.components = 2, d.type_name = "VEC2"; break;
      case TINYGLTF_TYPE_VEC3: d.components = 3, d.type_name = "VEC3"; break;
      case TINYGLTF_TYPE_VEC4: d.components = 4, d.type_name = "VEC4"; break;
      case TINYGLTF_TYPE_MAT2: d.components = 4, d.type_name = "MAT2"; break;
      case TINYGLTF_TYPE_MAT3: d.components = 9, d.type_name = "MAT3"; break;
      case TINYGLTF_TYPE_MAT4: d.components = 16, d.type_name = "MAT4"; break;
      default: return invalid(field, d.name + " has an unknown type");
    }
    if ((a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3) && detail::component_size(a.componentType) < 4) {
      return Error(ErrorKind::kUnsupported, source_, field, d.name + ": 1- and 2-byte MAT2/MAT3 (column padding)");
    }
    if (a.bufferView != -1) {
      auto v = view(a.bufferView, field);
      if (!v) return v.error();
      d.view = std::move(*v);
    }
    if (a.sparse.isSparse) {
      detail::SparseDesc s;
      if (a.sparse.count < 0 || a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0) {
        return invalid(field, d.name + ".sparse has a negative count or byteOffset");
      }
      s.count = static_cast<std::size_t>(a.sparse.count);
      s.indices_component_type = a.sparse.indices.componentType;
      s.indices_offset = static_cast<std::size_t>(a.sparse.indices.byteOffset);
      s.values_offset = static_cast<std::size_t>(a.sparse.values.byteOffset);
      auto iv = view(a.sparse.indices.bufferView, field);
      if (!iv) return iv.error();
      auto vv = view(a.sparse.values.bufferView, field);
      if (!vv) return vv.error();
      s.indices = std::move(*iv);
      s.values = std::move(*vv);
      d.sparse = std::move(s);
    }
    return d;
  }

  // Reads accessor `index` as N x C floats; `expected_count` (when set) must match its count.
  template <int C>
  Result<Rows<C>> rows(int index, const std::string& field, std::initializer_list<int> types, bool normalized_ok,
                       std::optional<std::size_t> expected_count = std::nullopt) {
    auto d = accessor(index, field);
    if (!d) return d.error();
    const Use use{source_, field};
    if (Status s = detail::check_format(*d, use, C, types, normalized_ok); !s) return s.error();
    if (expected_count && d->count != *expected_count) {
      return invalid(
          field, d->name + " has count " + std::to_string(d->count) + ", expected the primitive's vertex count " + std::to_string(*expected_count));
    }
    auto v = detail::decode_floats(*d, use, budget_);
    if (!v) return v.error();
    return Rows<C>(Eigen::Map<const Rows<C>>(v->data(), static_cast<Eigen::Index>(d->count), C));
  }

  Result<Primitive> primitive(const tinygltf::Primitive& tp, const std::string& p) {
    using namespace detail;
    const int mode = tp.mode == -1 ? TINYGLTF_MODE_TRIANGLES : tp.mode;
    if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
      return Error(ErrorKind::kUnsupported, source_, p + ".mode", "points and lines are not read, only triangles");
    }
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      return invalid(p + ".mode", "is " + std::to_string(mode) + ", expected 0 to 6");
    }
    const std::initializer_list<int> kAny = {kFloat, kByte, kUnsignedByte, kShort, kUnsignedShort};
    auto find = [&](const std::map<std::string, int>& attrs, const char* name) -> std::optional<int> {
      auto it = attrs.find(name);
      return it == attrs.end() ? std::nullopt : std::optional<int>(it->second);
    };
    Primitive prim;
    const auto pos = find(tp.attributes, "POSITION");
    if (!pos) return invalid(p + ".attributes.POSITION", "is missing");
    auto positions = rows<3>(*pos, p + ".attributes.POSITION", kAny, true);
    if (!positions) return positions.error();
    prim.positions = std::move(*positions);
    const std::size_t n = static_cast<std::size_t>(prim.positions.rows());
    if (auto a = find(tp.attributes, "NORMAL")) {
      auto r = rows<3>(*a, p + ".attributes.NORMAL", kAny, true, n);
      if (!r) return r.error();
      prim.normals = std::move(*r);
    }
    if (auto a = find(tp.attributes, "TEXCOORD_0")) {
      auto r = rows<2>(*a, p + ".attributes.TEXCOORD_0", kAny, true, n);
      if (!r) return r.error();
      prim.uv0 = std::move(*r);
    }
    if (auto a = find(tp.attributes, "WEIGHTS_0")) {
      const std::string field = p + ".attributes.WEIGHTS_0";
      auto r = rows<4>(*a, field, {kFloat, kUnsignedByte, kUnsignedShort}, true, n);
      if (!r) return r.error();
      const auto& acc = m_.accessors[static_cast<std::size_t>(*a)];
      if (acc.componentType != kFloat && !acc.normalized) return invalid(field, "integer weights must be normalized");
      prim.weights0 = std::move(*r);
    }
    if (auto a = find(tp.attributes, "JOINTS_0")) {
      const std::string field = p + ".attributes.JOINTS_0";
      auto d = accessor(*a, field);
      if (!d) return d.error();
      const Use use{source_, field};
      if (Status s = check_format(*d, use, 4, {kUnsignedByte, kUnsignedShort}, false); !s) return s.error();
      if (d->count != n) {
        return invalid(field, d->name + " has count " + std::to_string(d->count) + ", expected the primitive's vertex count " + std::to_string(n));
      }
      auto v = decode_uints(*d, use, budget_);
      if (!v) return v.error();
      Joints4 j(static_cast<Eigen::Index>(n), 4);
      for (std::size_t k = 0; k < v->size(); ++k) j.data()[k] = static_cast<std::uint16_t>((*v)[k]);
      prim.joints0 = std::move(j);
    }
    std::vector<std::uint32_t> idx;
    if (tp.indices != -1) {
      const std::string field = p + ".indices";
      auto d = accessor(tp.indices, field);
      if (!d) return d.error();
      const Use use{source_, field};
      if (Status s = check_format(*d, use, 1, {kUnsignedByte, kUnsignedShort, kUnsignedInt}, false); !s) return s.error();
      auto v = decode_uints(*d, use, budget_);
      if (!v) return v.error();
      idx = std::move(*v);
    } else {
      idx.resize(n);
      std::iota(idx.begin(), idx.end(), 0u);
    }
    prim.indices = detail::to_triangle_list(idx, mode);
    auto material = optional_index(tp.material, p + ".material");
    if (!material) return material.error();
    prim.material = *material;
    for (std::size_t t = 0; t < tp.targets.size(); ++t) {
      const std::string tpath = at(p + ".targets", t);
      MorphTarget target;
      if (auto a = find(tp.targets[t], "POSITION")) {
        auto r = rows<3>(*a, tpath + ".POSITION", kAny, true, n);
        if (!r) return r.error();
        target.position_deltas = std::move(*r);
      } else {
        target.position_deltas = Vectors3::Zero(static_cast<Eigen::Index>(n), 3);
      }
      if (auto a = find(tp.targets[t], "NORMAL")) {
        auto r = rows<3>(*a, tpath + ".NORMAL", kAny, true, n);
        if (!r) return r.error();
        target.normal_deltas = std::move(*r);
      }
      prim.targets.push_back(std::move(target));
    }
    return prim;
  }

  Result<Mesh> mesh(std::size_t i) {
    const tinygltf::Mesh& tm = m_.meshes[i];
    const std::string mp = at("meshes", i);
    Mesh mesh;
    mesh.name = tm.name;
    for (std::size_t k = 0; k < tm.primitives.size(); ++k) {
      auto p = primitive(tm.primitives[k], at(mp + ".primitives", k));
      if (!p) return p.error();
      mesh.primitives.push_back(std::move(*p));
    }
    const std::size_t targets = tm.primitives.empty() ? 0 : tm.primitives[0].targets.size();
    for (double w : tm.weights) mesh.weights.push_back(detail::to_float(w));
    if (tm.weights.empty()) mesh.weights.assign(targets, 0.0f);
    if (tm.extras.IsObject() && tm.extras.Has("targetNames")) {
      const tinygltf::Value& names = tm.extras.Get("targetNames");
      if (!names.IsArray()) return invalid(mp + ".extras.targetNames", "expected an array of strings");
      for (std::size_t k = 0; k < names.ArrayLen(); ++k) {
        const tinygltf::Value& name = names.Get(static_cast<int>(k));
        if (!name.IsString()) return invalid(at(mp + ".extras.targetNames", k), "expected a string");
        mesh.target_names.push_back(name.Get<std::string>());
      }
    }
    return mesh;
  }

  Result<Node> node(std::size_t i) {
    const tinygltf::Node& tn = m_.nodes[i];
    const std::string np = at("nodes", i);
    Node n;
    n.name = tn.name;
    auto sized = [&](const std::vector<double>& v, std::size_t size, const char* field) -> Status {
      if (!v.empty() && v.size() != size) {
        return invalid(np + "." + field, "has " + std::to_string(v.size()) + " numbers, expected " + std::to_string(size));
      }
      return Ok{};
    };
    if (Status s = sized(tn.translation, 3, "translation"); !s) return s.error();
    if (Status s = sized(tn.rotation, 4, "rotation"); !s) return s.error();
    if (Status s = sized(tn.scale, 3, "scale"); !s) return s.error();
    if (Status s = sized(tn.matrix, 16, "matrix"); !s) return s.error();
    using detail::to_float;
    if (!tn.translation.empty()) n.translation = {to_float(tn.translation[0]), to_float(tn.translation[1]), to_float(tn.translation[2])};
    if (!tn.rotation.empty()) {
      n.rotation = Eigen::Quaternionf(to_float(tn.rotation[3]), to_float(tn.rotation[0]), to_float(tn.rotation[1]),
                                      to_float(tn.rotation[2]));  // file order x, y, z, w
    }
    if (!tn.scale.empty()) n.scale = {to_float(tn.scale[0]), to_float(tn.scale[1]), to_float(tn.scale[2])};
    if (!tn.matrix.empty()) {
      Eigen::Matrix4f m;
      for (int k = 0; k < 16; ++k) m(k % 4, k / 4) = to_float(tn.matrix[static_cast<std::size_t>(k)]);  // column-major
      n.matrix = m;
    }
    auto children = indices(tn.children, np + ".children");
    if (!children) return children.error();
    n.children = std::move(*children);
    auto mesh = optional_index(tn.mesh, np + ".mesh");
    if (!mesh) return mesh.error();
    n.mesh = *mesh;
    auto skin = optional_index(tn.skin, np + ".skin");
    if (!skin) return skin.error();
    n.skin = *skin;
    for (double w : tn.weights) n.weights.push_back(to_float(w));
    return n;
  }

  Result<Skin> skin(std::size_t i) {
    const tinygltf::Skin& ts = m_.skins[i];
    const std::string sp = at("skins", i);
    Skin s;
    s.name = ts.name;
    auto joints = indices(ts.joints, sp + ".joints");
    if (!joints) return joints.error();
    s.joints = std::move(*joints);
    auto skeleton = optional_index(ts.skeleton, sp + ".skeleton");
    if (!skeleton) return skeleton.error();
    s.skeleton = *skeleton;
    if (ts.inverseBindMatrices == -1) {
      s.inverse_bind_matrices.assign(s.joints.size(), Eigen::Matrix4f::Identity());
      return s;
    }
    auto m = rows<16>(ts.inverseBindMatrices, sp + ".inverseBindMatrices", {detail::kFloat}, false);
    if (!m) return m.error();
    if (static_cast<std::size_t>(m->rows()) < s.joints.size()) {
      return invalid(sp + ".inverseBindMatrices",
                     "has " + std::to_string(m->rows()) + " matrices for " + std::to_string(s.joints.size()) + " joints");
    }
    for (std::size_t j = 0; j < s.joints.size(); ++j) {
      s.inverse_bind_matrices.push_back(Eigen::Map<const Eigen::Matrix4f>(m->row(static_cast<Eigen::Index>(j)).data()));
    }
    return s;
  }

  Result<Animation> animation(std::size_t i) {
    using namespace detail;
    const tinygltf::Animation& ta = m_.animations[i];
    const std::string ap = at("animations", i);
    Animation anim;
    anim.name = ta.name;
    for (std::size_t k = 0; k < ta.samplers.size(); ++k) {
      const tinygltf::AnimationSampler& ts = ta.samplers[k];
      const std::string sp = at(ap + ".samplers", k);
      AnimationSampler s;
      if (ts.interpolation == "LINEAR")
        s.interpolation = Interpolation::kLinear;
      else if (ts.interpolation == "STEP")
        s.interpolation = Interpolation::kStep;
      else if (ts.interpolation == "CUBICSPLINE")
        s.interpolation = Interpolation::kCubicSpline;
      else
        return invalid(sp + ".interpolation", "is '" + ts.interpolation + "', expected LINEAR, STEP or CUBICSPLINE");
      auto times = rows<1>(ts.input, sp + ".input", {kFloat}, false);
      if (!times) return times.error();
      s.times.assign(times->data(), times->data() + times->size());
      const std::string out_field = sp + ".output";
      auto d = accessor(ts.output, out_field);
      if (!d) return d.error();
      const Use use{source_, out_field};
      if (Status st = check_format(*d, use, d->components, {kFloat, kByte, kUnsignedByte, kShort, kUnsignedShort}, true); !st) {
        return st.error();
      }
      auto values = decode_floats(*d, use, budget_);
      if (!values) return values.error();
      s.values = std::move(*values);
      anim.samplers.push_back(std::move(s));
    }
    for (std::size_t k = 0; k < ta.channels.size(); ++k) {
      const tinygltf::AnimationChannel& tc = ta.channels[k];
      const std::string cp = at(ap + ".channels", k);
      AnimationChannel c;
      if (tc.sampler < 0) return invalid(cp + ".sampler", "is " + std::to_string(tc.sampler) + ", expected an index >= 0");
      c.sampler = static_cast<std::size_t>(tc.sampler);
      auto node = optional_index(tc.target_node, cp + ".target.node");
      if (!node) return node.error();
      c.node = *node;
      if (tc.target_path == "translation")
        c.path = AnimationPath::kTranslation;
      else if (tc.target_path == "rotation")
        c.path = AnimationPath::kRotation;
      else if (tc.target_path == "scale")
        c.path = AnimationPath::kScale;
      else if (tc.target_path == "weights")
        c.path = AnimationPath::kWeights;
      else
        return invalid(cp + ".target.path", "is '" + tc.target_path + "', expected translation, rotation, scale or weights");
      anim.channels.push_back(c);
    }
    return anim;
  }

  const tinygltf::Model& m_;
  const std::string& source_;
  detail::Budget budget_;
};

Result<Document> parse(std::span<const std::uint8_t> bytes, const std::string& source, const std::optional<fs::path>& base_dir,
                       const ReadOptions& options) {
  try {
    auto model = load_model(bytes, source, base_dir, options);
    if (!model) return model.error();
    return Converter(*model, source, options.max_decoded_values).run();
  } catch (const std::bad_alloc&) {
    return Error(ErrorKind::kTooLarge, source, "", "out of memory while reading");
  } catch (const std::exception& e) {
    return Error(ErrorKind::kParse, source, "", std::string("unexpected failure: ") + e.what());
  }
}

}  // namespace

Result<Document> parse_gltf(std::span<const std::uint8_t> bytes, const std::string& source, const ReadOptions& options) {
  return parse(bytes, source, std::nullopt, options);
}

Result<Document> parse_gltf(std::string_view bytes, const std::string& source, const ReadOptions& options) {
  return parse(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), source, std::nullopt, options);
}

Result<Document> read_gltf(const std::filesystem::path& path, const ReadOptions& options) {
  auto bytes = schema::read_file(path, std::min(options.max_input_bytes, kTinygltfMaxBytes));
  if (!bytes) return bytes.error();
  fs::path base = path.parent_path();
  if (base.empty()) base = ".";
  return parse(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size()), path.string(), base, options);
}

}  // namespace avateer::gltf
