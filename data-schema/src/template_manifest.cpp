#include "avateer/data_schema/template_manifest.h"

#include <set>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/names.h"
#include "json_in.h"

namespace avateer::schema {
namespace {

using detail::FieldError;
using detail::JsonIn;
using nlohmann::ordered_json;

constexpr std::string_view kGroupNames[] = {"anthropometric", "expression", "fap", "caricature"};
constexpr std::size_t kMaxGroups = 4096;
constexpr std::size_t kMaxBlendshapes = 4096;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "", field, what); }

Status check_index(int v, int n, const std::string& field) {
  if (v < 0 || v >= n) return invalid(field, "vertex index " + std::to_string(v) + " is outside 0.." + std::to_string(n - 1));
  return Ok{};
}

}  // namespace

const char* to_string(BlendshapeGroup g) { return kGroupNames[static_cast<int>(g)].data(); }

std::filesystem::path TemplateManifest::mesh_path(const std::filesystem::path& manifest_path) const {
  return manifest_path.parent_path() / mesh_file;
}

const BlendshapeInfo* TemplateManifest::find_blendshape(std::string_view name) const {
  for (const BlendshapeInfo& b : blendshapes) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

std::filesystem::path manifest_path_for_mesh(const std::filesystem::path& mesh) {
  return mesh.parent_path() / (mesh.stem().string() + ".manifest.json");
}

Status validate(const TemplateManifest& m) {
  const int n = m.vertex_count;
  if (!is_valid_id(m.id)) return invalid("id", "\"" + m.id + "\" is not a valid id (1-64 of [A-Za-z0-9_.-])");
  if (m.mesh_file.empty()) return invalid("mesh.file", "empty");
  if (n < 1 || n > kMaxTemplateVertices)
    return invalid("mesh.vertex_count", "expected 1.." + std::to_string(kMaxTemplateVertices) + ", found " + std::to_string(n));
  if (m.units != "m" && m.units != "cm" && m.units != "mm" && m.units != "unit") {
    return invalid("mesh.units", "expected one of m, cm, mm, unit; found \"" + m.units + "\"");
  }
  for (const auto& [name, indices] : m.groups) {
    const std::string f = "groups." + name;
    if (!is_valid_blendshape_name(name)) return invalid(f, "group names follow the blendshape name rule ([A-Za-z][A-Za-z0-9_]*)");
    if (indices.empty()) return invalid(f, "empty group");
    std::set<int> seen;
    for (std::size_t k = 0; k < indices.size(); ++k) {
      if (Status s = check_index(indices[k], n, f + "[" + std::to_string(k) + "]"); !s) return s;
      if (!seen.insert(indices[k]).second)
        return invalid(f + "[" + std::to_string(k) + "]", "vertex " + std::to_string(indices[k]) + " appears twice");
    }
  }
  if (!m.symmetry.empty()) {
    if (static_cast<int>(m.symmetry.size()) != n) {
      return invalid("symmetry", "expected " + std::to_string(n) + " entries (one per vertex), found " + std::to_string(m.symmetry.size()));
    }
    for (int i = 0; i < n; ++i) {
      const auto& s = m.symmetry[i];
      if (!s) continue;
      const std::string f = "symmetry[" + std::to_string(i) + "]";
      if (Status st = check_index(*s, n, f); !st) return st;
      const auto& back = m.symmetry[*s];
      if (!back || *back != i) {
        return invalid(f, "the map must be its own inverse: symmetry[" + std::to_string(i) + "] = " + std::to_string(*s) + " but symmetry[" +
                              std::to_string(*s) + "] = " + (back ? std::to_string(*back) : "null"));
      }
    }
  }
  if (!m.ibug68.empty()) {
    if (m.ibug68.size() != kIbug68Count) return invalid("ibug68", "expected 68 vertex indices, found " + std::to_string(m.ibug68.size()));
    for (std::size_t k = 0; k < m.ibug68.size(); ++k) {
      if (Status s = check_index(m.ibug68[k], n, "ibug68[" + std::to_string(k) + "]"); !s) return s;
    }
  }
  if (m.chin_anchor) {
    if (Status s = check_index(*m.chin_anchor, n, "chin_anchor"); !s) return s;
  }
  std::set<std::string> names;
  for (std::size_t k = 0; k < m.blendshapes.size(); ++k) {
    const BlendshapeInfo& b = m.blendshapes[k];
    const std::string f = "blendshapes[" + std::to_string(k) + "]";
    if (!is_valid_blendshape_name(b.name)) return invalid(f + ".name", "\"" + b.name + "\" breaks the name rule ([A-Za-z][A-Za-z0-9_]*, at most 64)");
    if (!names.insert(b.name).second) return invalid(f + ".name", "\"" + b.name + "\" appears twice");
    if (b.region.empty()) return invalid(f + ".region", "every shape declares the groups it may move");
    for (std::size_t r = 0; r < b.region.size(); ++r) {
      if (!m.groups.count(b.region[r])) return invalid(f + ".region[" + std::to_string(r) + "]", "no group named \"" + b.region[r] + "\"");
    }
  }
  for (std::size_t k = 0; k < m.blendshapes.size(); ++k) {
    const BlendshapeInfo& b = m.blendshapes[k];
    const std::string f = "blendshapes[" + std::to_string(k) + "]";
    if (blendshape_side(b.name) != Side::kNone && !names.count(mirror_blendshape_name(b.name))) {
      return invalid(f + ".name", "one-sided shape \"" + b.name + "\" has no mirror twin \"" + mirror_blendshape_name(b.name) + "\"");
    }
    for (const auto& [part, w] : b.combination) {
      const std::string fc = f + ".combination." + part;
      if (!std::isfinite(w)) return invalid(fc, "weight is not finite");
      if (part == b.name) return invalid(fc, "a shape cannot be a combination of itself");
      const BlendshapeInfo* target = m.find_blendshape(part);
      if (!target) return invalid(fc, "no blendshape named \"" + part + "\"");
      if (!target->combination.empty()) return invalid(fc, "\"" + part + "\" is itself a combination; combinations are one level deep");
    }
  }
  return Ok{};
}

Result<TemplateManifest> parse_template_manifest(std::string_view text, const std::string& source) {
  auto parsed = detail::read_json<TemplateManifest>(text, source, [](const JsonIn& in) {
    in.expect_format(kTemplateManifestFormat, kTemplateManifestVersion);
    in.object({"format", "version", "id", "mesh", "groups", "symmetry", "ibug68", "chin_anchor", "blendshapes"});
    TemplateManifest m;
    m.id = in["id"].string(64);
    const JsonIn mesh = in["mesh"];
    mesh.object({"file", "vertex_count", "units"});
    m.mesh_file = mesh["file"].string(4096);
    m.vertex_count = static_cast<int>(mesh["vertex_count"].integer(1, kMaxTemplateVertices));
    m.units = mesh["units"].string(8);
    const int n = m.vertex_count;
    if (auto groups = in.optional("groups")) {
      groups->any_object();
      if (groups->raw().size() > kMaxGroups) groups->fail("more than " + std::to_string(kMaxGroups) + " groups", ErrorKind::kTooLarge);
      for (const auto& [name, value] : groups->raw().items()) {
        const JsonIn g = (*groups)[name];
        const std::size_t count = g.array(1, static_cast<std::size_t>(n));
        std::vector<int> indices(count);
        for (std::size_t k = 0; k < count; ++k) indices[k] = static_cast<int>(g.at(k).integer(0, n - 1));
        m.groups[name] = std::move(indices);
      }
    }
    if (auto sym = in.optional("symmetry")) {
      const std::size_t count = sym->array(static_cast<std::size_t>(n), static_cast<std::size_t>(n));
      m.symmetry.resize(count);
      for (std::size_t i = 0; i < count; ++i) {
        const JsonIn e = sym->at(i);
        if (!e.raw().is_null()) m.symmetry[i] = static_cast<int>(e.integer(0, n - 1));
      }
    }
    if (auto ib = in.optional("ibug68")) {
      const std::size_t count = ib->array(kIbug68Count, kIbug68Count);
      for (std::size_t k = 0; k < count; ++k) m.ibug68.push_back(static_cast<int>(ib->at(k).integer(0, n - 1)));
    }
    if (auto chin = in.optional("chin_anchor")) m.chin_anchor = static_cast<int>(chin->integer(0, n - 1));
    if (auto shapes = in.optional("blendshapes")) {
      const std::size_t count = shapes->array(0, kMaxBlendshapes);
      for (std::size_t k = 0; k < count; ++k) {
        const JsonIn s = shapes->at(k);
        s.object({"name", "group", "region", "combination"});
        BlendshapeInfo b;
        b.name = s["name"].string(64);
        b.group = static_cast<BlendshapeGroup>(s["group"].choice({kGroupNames[0], kGroupNames[1], kGroupNames[2], kGroupNames[3]}));
        const JsonIn region = s["region"];
        const std::size_t nr = region.array(1, kMaxGroups);
        for (std::size_t r = 0; r < nr; ++r) b.region.push_back(region.at(r).string(64));
        if (auto comb = s.optional("combination")) {
          comb->any_object();
          if (comb->raw().size() > kMaxBlendshapes) comb->fail("too many entries", ErrorKind::kTooLarge);
          for (const auto& [name, value] : comb->raw().items()) b.combination[name] = (*comb)[name].number(-100, 100);
        }
        m.blendshapes.push_back(std::move(b));
      }
    }
    return m;
  });
  if (!parsed) return parsed;
  if (Status s = validate(parsed.value()); !s) return s.error().with_source(source);
  return parsed;
}

Result<TemplateManifest> read_template_manifest(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxTextFileBytes);
  if (!text) return text.error();
  return parse_template_manifest(text.value(), path.string());
}

Result<std::string> format_template_manifest(const TemplateManifest& m) {
  if (Status s = validate(m); !s) return s.error();
  ordered_json j;
  j["format"] = kTemplateManifestFormat;
  j["version"] = kTemplateManifestVersion;
  j["id"] = m.id;
  j["mesh"] = {{"file", m.mesh_file}, {"vertex_count", m.vertex_count}, {"units", m.units}};
  ordered_json groups = ordered_json::object();
  for (const auto& [name, indices] : m.groups) groups[name] = indices;
  j["groups"] = groups;
  if (!m.symmetry.empty()) {
    ordered_json sym = ordered_json::array();
    for (const auto& s : m.symmetry) sym.push_back(s ? ordered_json(*s) : ordered_json(nullptr));
    j["symmetry"] = sym;
  }
  if (!m.ibug68.empty()) j["ibug68"] = m.ibug68;
  if (m.chin_anchor) j["chin_anchor"] = *m.chin_anchor;
  ordered_json shapes = ordered_json::array();
  for (const BlendshapeInfo& b : m.blendshapes) {
    ordered_json s = {{"name", b.name}, {"group", to_string(b.group)}, {"region", b.region}};
    if (!b.combination.empty()) {
      ordered_json c = ordered_json::object();
      for (const auto& [name, w] : b.combination) c[name] = w;
      s["combination"] = c;
    }
    shapes.push_back(s);
  }
  j["blendshapes"] = shapes;
  return j.dump(1) + "\n";
}

Status write_template_manifest(const std::filesystem::path& path, const TemplateManifest& m) {
  auto text = format_template_manifest(m);
  if (!text) return text.error().with_source(path.string());
  return write_file_atomic(path, text.value());
}

}  // namespace avateer::schema
