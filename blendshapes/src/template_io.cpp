// Face templates from manifests and meshes, and saved as GLB + manifest (template_io.h). glTF
// goes through gltf-io's Document; OBJ through obj_io.h.
#include "avateer/blendshapes/template_io.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <set>

#include "avateer/blendshapes/semantic_groups.h"
#include "avateer/data_schema/names.h"
#include "avateer/gltf_io/document.h"
#include "avateer/gltf_io/io.h"

namespace avateer::face {
namespace {

constexpr std::string_view kManifestSuffix = ".manifest.json";
constexpr std::size_t kMaxNameLength = 64;
constexpr std::size_t kMeshesListed = 32;  // meshes named in a "which mesh?" error

bool is_alpha(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

std::string lower(std::string s) {
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

bool is_manifest_path(const std::filesystem::path& p) {
  const std::string name = lower(p.filename().string());
  return name.size() > kManifestSuffix.size() && name.ends_with(kManifestSuffix);
}

// A morph target name made a blendshape name ([A-Za-z][A-Za-z0-9_]*, at most 64).
std::string blendshape_name(std::string_view raw) {
  std::string s;
  for (char c : raw) s += (is_alpha(c) || is_digit(c) || c == '_') ? c : '_';
  if (s.empty() || !is_alpha(s[0])) s = "shape_" + s;
  if (s.size() > kMaxNameLength) s.resize(kMaxNameLength);
  return s;
}

// ---- glTF -> template geometry ----

bool moves_something(const gltf::Mesh& mesh) {
  for (const gltf::Primitive& p : mesh.primitives) {
    for (const gltf::MorphTarget& t : p.targets) {
      if (t.position_deltas.size() > 0 && t.position_deltas.cwiseAbs().maxCoeff() > 0) return true;
    }
  }
  return false;
}

std::string list_meshes(const gltf::Document& doc) {
  std::string out = "the document's meshes:";
  for (std::size_t m = 0; m < doc.meshes.size() && m < kMeshesListed; ++m) {
    const gltf::Mesh& mesh = doc.meshes[m];
    std::size_t vertices = 0;
    for (const gltf::Primitive& p : mesh.primitives) vertices += static_cast<std::size_t>(p.positions.rows());
    out += " [" + std::to_string(m) + "] \"" + mesh.name + "\"";
    for (const gltf::Node& n : doc.nodes) {
      if (n.mesh == m) {
        out += " on node \"" + n.name + "\"";
        break;
      }
    }
    out += " (" + std::to_string(vertices) + " vertices, " + std::to_string(mesh.primitives[0].targets.size()) + " morph targets);";
  }
  if (doc.meshes.size() > kMeshesListed) out += " ... (" + std::to_string(doc.meshes.size()) + " in all)";
  return out;
}

Result<std::size_t> choose_mesh(const gltf::Document& doc, const std::string& source, const LoadOptions& o) {
  const int set = int(o.node_name.has_value()) + int(o.mesh_name.has_value()) + int(o.mesh_index.has_value());
  if (set > 1) return Error(ErrorKind::kInvalid, source, "options", "set at most one of node_name, mesh_name, mesh_index");
  if (doc.meshes.empty()) return Error(ErrorKind::kInvalid, source, "meshes", "the document has no mesh");
  if (o.mesh_index) {
    if (*o.mesh_index < doc.meshes.size()) return *o.mesh_index;
    return Error(ErrorKind::kInvalid, source, "options.mesh_index", "no mesh " + std::to_string(*o.mesh_index) + "; " + list_meshes(doc));
  }
  if (o.mesh_name) {
    for (std::size_t m = 0; m < doc.meshes.size(); ++m) {
      if (doc.meshes[m].name == *o.mesh_name) return m;
    }
    return Error(ErrorKind::kInvalid, source, "options.mesh_name", "no mesh named \"" + *o.mesh_name + "\"; " + list_meshes(doc));
  }
  if (o.node_name) {
    for (const gltf::Node& n : doc.nodes) {
      if (n.name != *o.node_name) continue;
      if (n.mesh) return *n.mesh;
      return Error(ErrorKind::kInvalid, source, "options.node_name", "node \"" + n.name + "\" has no mesh; " + list_meshes(doc));
    }
    return Error(ErrorKind::kInvalid, source, "options.node_name", "no node named \"" + *o.node_name + "\"; " + list_meshes(doc));
  }
  if (doc.meshes.size() == 1) return std::size_t{0};
  for (std::size_t m = 0; m < doc.meshes.size(); ++m) {
    if (moves_something(doc.meshes[m])) return m;
  }
  for (std::size_t m = 0; m < doc.meshes.size(); ++m) {
    if (!doc.meshes[m].primitives[0].targets.empty()) return m;
  }
  return Error(ErrorKind::kInvalid, source, "meshes",
               "several meshes and none with morph targets: choose one (LoadOptions node_name, mesh_name or mesh_index); " + list_meshes(doc));
}

// The template geometry of doc.meshes[m] (manifest left default): see template_io.h.
Result<FaceTemplate> gltf_geometry(const gltf::Document& doc, std::size_t m, const std::string& source) {
  const gltf::Mesh& mesh = doc.meshes[m];
  const std::string field = "meshes[" + std::to_string(m) + "]";
  std::size_t n = 0, triangles = 0;
  bool all_uv = true;
  for (const gltf::Primitive& p : mesh.primitives) {
    n += static_cast<std::size_t>(p.positions.rows());
    triangles += p.indices.size() / 3;
    all_uv = all_uv && p.uv0.has_value();
  }
  if (n > static_cast<std::size_t>(schema::kMaxTemplateVertices)) {
    return Error(ErrorKind::kTooLarge, source, field,
                 std::to_string(n) + " vertices, over a template's limit of " + std::to_string(schema::kMaxTemplateVertices));
  }
  const std::size_t k_targets = mesh.primitives[0].targets.size();
  FaceTemplate t;
  const auto rows = static_cast<Eigen::Index>(n);
  t.neutral.resize(rows, 3);
  t.triangles.resize(static_cast<Eigen::Index>(triangles), 3);
  if (all_uv) t.uvs.resize(rows, 2);
  t.morphs.resize(k_targets);
  for (std::size_t k = 0; k < k_targets; ++k) {
    t.morphs[k].name = k < mesh.target_names.size() ? mesh.target_names[k] : "target" + std::to_string(k);
    t.morphs[k].deltas.resize(rows, 3);
  }
  Eigen::Index base = 0, tri = 0;
  for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const gltf::Primitive& p = mesh.primitives[pi];
    const Eigen::Index pn = p.positions.rows();
    if (p.targets.size() != k_targets) {
      return Error(ErrorKind::kInvalid, source, field + ".primitives[" + std::to_string(pi) + "].targets",
                   "expected " + std::to_string(k_targets) + " morph targets like primitive 0, found " + std::to_string(p.targets.size()));
    }
    t.neutral.middleRows(base, pn) = p.positions.cast<double>();
    if (all_uv) {
      for (Eigen::Index i = 0; i < pn; ++i) t.uvs.row(base + i) << double((*p.uv0)(i, 0)), 1.0 - double((*p.uv0)(i, 1));
    }
    for (std::size_t k = 0; k < k_targets; ++k) t.morphs[k].deltas.middleRows(base, pn) = p.targets[k].position_deltas.cast<double>();
    for (std::size_t i = 0; i + 2 < p.indices.size(); i += 3, ++tri) {
      t.triangles.row(tri) << static_cast<int>(base + p.indices[i]), static_cast<int>(base + p.indices[i + 1]),
          static_cast<int>(base + p.indices[i + 2]);
    }
    base += pn;
  }
  if (all_uv) t.uv_triangles = t.triangles;
  return t;
}

// ---- template -> glTF ----

Error save_error(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "face template", field, what); }

// Checks that every value of m fits a float (a larger double has no float to round to).
template <class M>
Status fits_float(const M& m, const std::string& field) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!(std::abs(m(r, c)) <= double(FLT_MAX))) {
        return save_error(field + "[" + std::to_string(r) + "][" + std::to_string(c) + "]", "does not fit a float32 (GLB)");
      }
    }
  }
  return Ok{};
}

Result<gltf::Document> to_document(const FaceTemplate& t) {
  if (Status s = validate(t); !s) return s.error();
  if (t.triangles.rows() == 0) return save_error("triangles", "a GLB template needs triangles (a glTF primitive without any is invalid)");
  const Eigen::Index n = t.neutral.rows();
  gltf::Primitive p;
  if (Status s = fits_float(t.neutral, "neutral"); !s) return s.error();
  p.positions = t.neutral.cast<float>();
  if (t.uvs.rows() != 0) {
    auto uv = per_vertex_uvs(t);
    if (!uv) {
      return save_error("uvs", uv.error().what() + "; GLB stores one texture coordinate per vertex and vertex i must stay vertex i");
    }
    Eigen::MatrixX2d stored(n, 2);
    stored.col(0) = uv->col(0);
    stored.col(1) = Eigen::VectorXd::Ones(n) - uv->col(1);  // v down
    if (Status s = fits_float(stored, "uvs"); !s) return s.error();
    p.uv0 = gltf::Vectors2(stored.cast<float>());
  }
  p.indices.reserve(static_cast<std::size_t>(t.triangles.size()));
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) p.indices.push_back(static_cast<std::uint32_t>(t.triangles(f, c)));
  }
  gltf::Mesh mesh;
  mesh.name = t.manifest.id;
  for (std::size_t k = 0; k < t.morphs.size(); ++k) {
    if (Status s = fits_float(t.morphs[k].deltas, "morphs[" + std::to_string(k) + "]"); !s) return s.error();
    p.targets.push_back(gltf::MorphTarget{gltf::Vectors3(t.morphs[k].deltas.cast<float>()), std::nullopt});
    mesh.target_names.push_back(t.morphs[k].name);
  }
  mesh.weights.assign(t.morphs.size(), 0.0f);
  mesh.primitives.push_back(std::move(p));
  gltf::Document doc;
  doc.meshes.push_back(std::move(mesh));
  gltf::Node node;
  node.name = t.manifest.id;
  node.mesh = 0;
  doc.nodes.push_back(std::move(node));
  doc.scenes.push_back(gltf::Scene{t.manifest.id, {0}});
  doc.scene = 0;
  return doc;
}

Status check_glb_path(const std::filesystem::path& glb_path) {
  if (lower(glb_path.extension().string()) != ".glb" || glb_path.stem().empty()) {
    return Error(ErrorKind::kInvalid, glb_path.string(), "", "save_template writes <stem>.glb: expected a path ending in .glb");
  }
  return Ok{};
}

// Puts the manifest on the geometry (or derives one), checks the vertex count and validates.
// `manifest_source` names the manifest file in errors (empty: none given).
Result<FaceTemplate> attach_manifest(FaceTemplate t, const std::optional<schema::TemplateManifest>& manifest, const std::filesystem::path& mesh_path,
                                     const std::string& manifest_source) {
  if (!manifest) {
    auto derived = with_derived_manifest(std::move(t), mesh_path);
    if (!derived) return derived.error().with_source(mesh_path.string());
    return derived;
  }
  if (manifest->vertex_count != t.vertex_count()) {
    return Error(ErrorKind::kInvalid, manifest_source, "mesh.vertex_count",
                 "the manifest says " + std::to_string(manifest->vertex_count) + " vertices, the mesh " + mesh_path.string() + " has " +
                     std::to_string(t.vertex_count()));
  }
  t.manifest = *manifest;
  if (Status s = validate(t); !s) return s.error().with_source(mesh_path.string() + " with " + manifest_source);
  return t;
}

Result<FaceTemplate> load_geometry(const std::filesystem::path& mesh_path, const LoadOptions& o) {
  const std::string ext = lower(mesh_path.extension().string());
  const bool gltf_option = o.node_name || o.mesh_name || o.mesh_index;
  if (ext == ".obj") {
    if (gltf_option)
      return Error(ErrorKind::kInvalid, mesh_path.string(), "options", "node_name, mesh_name and mesh_index apply to glTF meshes only");
    auto obj = read_obj(mesh_path, o.obj);
    if (!obj) return obj.error();
    return template_geometry(*obj);
  }
  if (ext == ".glb" || ext == ".gltf") {
    auto doc = gltf::read_gltf(mesh_path);
    if (!doc) return doc.error();
    auto m = choose_mesh(*doc, mesh_path.string(), o);
    if (!m) return m.error();
    return gltf_geometry(*doc, *m, mesh_path.string());
  }
  return Error(ErrorKind::kUnsupported, mesh_path.string(), "",
               "not a template mesh or manifest: expected .obj, .glb, .gltf or .manifest.json, found \"" + ext + "\"");
}

}  // namespace

std::string sanitize_id(std::string_view stem) {
  std::string s;
  for (char c : stem) s += (is_alpha(c) || is_digit(c) || c == '_' || c == '.' || c == '-') ? c : '_';
  if (s.size() > kMaxNameLength) s.resize(kMaxNameLength);
  if (!s.empty() && (s[0] == '.' || s[0] == '-')) s[0] = '_';
  return s.empty() ? "template" : s;
}

Result<FaceTemplate> with_derived_manifest(FaceTemplate t, const std::filesystem::path& mesh_path) {
  schema::TemplateManifest m;
  m.id = sanitize_id(mesh_path.stem().string());
  m.mesh_file = mesh_path.filename().string();
  m.vertex_count = t.vertex_count();
  m.units = "m";
  std::vector<int> all(static_cast<std::size_t>(t.vertex_count()));
  for (int i = 0; i < t.vertex_count(); ++i) all[static_cast<std::size_t>(i)] = i;
  m.groups[std::string(groups::kFace)] = std::move(all);
  std::set<std::string> used;
  for (Morph& morph : t.morphs) {
    std::string name = blendshape_name(morph.name);
    for (int k = 2; used.count(name); ++k) {
      const std::string suffix = "_" + std::to_string(k);
      name = blendshape_name(morph.name).substr(0, kMaxNameLength - suffix.size()) + suffix;
    }
    used.insert(name);
    morph.name = name;
    m.blendshapes.push_back(schema::BlendshapeInfo{name, schema::BlendshapeGroup::kExpression, {std::string(groups::kFace)}, {}});
  }
  for (std::size_t k = 0; k < t.morphs.size(); ++k) {
    const std::string& name = t.morphs[k].name;
    if (schema::blendshape_side(name) != schema::Side::kNone && !used.count(schema::mirror_blendshape_name(name))) {
      return Error(ErrorKind::kInvalid, "", "morphs[" + std::to_string(k) + "]",
                   "one-sided morph target \"" + name + "\" has no twin \"" + schema::mirror_blendshape_name(name) +
                       "\"; a mesh like this needs a manifest of its own beside it");
    }
  }
  t.manifest = std::move(m);
  if (Status s = validate(t); !s) return s.error();
  return t;
}

Result<FaceTemplate> load_template(const std::filesystem::path& path, const LoadOptions& o) {
  std::optional<schema::TemplateManifest> manifest;
  std::filesystem::path mesh_path = path;
  std::string manifest_source;
  if (is_manifest_path(path)) {
    auto m = schema::read_template_manifest(path);
    if (!m) return m.error();
    manifest = std::move(*m);
    manifest_source = path.string();
    mesh_path = o.mesh ? *o.mesh : manifest->mesh_path(path);
  } else {
    if (o.mesh) return Error(ErrorKind::kInvalid, path.string(), "options.mesh", "a mesh path override needs a manifest to override");
    const std::filesystem::path beside = schema::manifest_path_for_mesh(path);
    std::error_code ec;
    if (std::filesystem::exists(beside, ec)) {
      auto m = schema::read_template_manifest(beside);
      if (!m) return m.error();
      manifest = std::move(*m);
      manifest_source = beside.string();
    }
  }
  auto geometry = load_geometry(mesh_path, o);
  if (!geometry) return geometry.error();
  auto t = attach_manifest(std::move(*geometry), manifest, mesh_path, manifest_source);
  if (!t || !o.derive_symmetry || !t->manifest.symmetry.empty()) return t;
  auto symmetry = compute_symmetry(t->neutral, t->triangles, o.symmetry);
  if (!symmetry) return symmetry.error().with_source(mesh_path.string() + " (symmetry at load)");
  t->manifest.symmetry = std::move(symmetry->map);
  if (Status s = validate(*t); !s) return s.error().with_source(mesh_path.string() + " (symmetry at load)");
  return t;
}

Result<FaceTemplate> saved_form(const FaceTemplate& t, const std::filesystem::path& glb_path) {
  if (Status s = check_glb_path(glb_path); !s) return s.error();
  auto doc = to_document(t);
  if (!doc) return doc.error();
  auto back = gltf_geometry(*doc, 0, glb_path.string());
  if (!back) return back.error();
  back->manifest = t.manifest;
  back->manifest.mesh_file = glb_path.filename().string();
  return back;
}

Status save_template(const FaceTemplate& t, const std::filesystem::path& glb_path) {
  if (Status s = check_glb_path(glb_path); !s) return s;
  auto doc = to_document(t);
  if (!doc) return doc.error().with_source(glb_path.string());
  schema::TemplateManifest m = t.manifest;
  m.mesh_file = glb_path.filename().string();
  if (Status s = gltf::write_glb(glb_path, *doc); !s) return s;
  return schema::write_template_manifest(schema::manifest_path_for_mesh(glb_path), m);
}

}  // namespace avateer::face
