// avateer/data_schema/template_manifest.h — the face template manifest, <name>.manifest.json.
//
// The manifest sits beside a face mesh (glTF/GLB or OBJ) and says what its vertices mean: semantic
// groups, the left-right symmetry map, the 68 iBUG correspondences, the chin anchor, and the
// blendshapes with their group and the region each may move. Schema:
// data-schema/schemas/template-manifest.schema.json; prose: data-schema/docs/template-manifest.md.
//
// Indices are 0-based template vertex indices, in the mesh's own vertex order. Vertex i is
// landmark i everywhere in avateer.
//
//   Result<TemplateManifest> m = read_template_manifest("default.manifest.json");
//   std::filesystem::path mesh = m->mesh_path("default.manifest.json");
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::string_view kTemplateManifestFormat = "avateer.template";
inline constexpr int kTemplateManifestVersion = 1;
inline constexpr int kMaxTemplateVertices = 1000000;
inline constexpr int kIbug68Count = 68;

enum class BlendshapeGroup { kAnthropometric, kExpression, kFap, kCaricature };
const char* to_string(BlendshapeGroup g);

struct BlendshapeInfo {
  std::string name;  // see names.h: AU12_L / AU12_R / AU26 ...
  BlendshapeGroup group = BlendshapeGroup::kExpression;
  std::vector<std::string> region;  // semantic groups this shape may move (non-empty)
  // For controls defined as a weighted sum of other shapes (the MPEG-4 FAPs): shape name ->
  // weight. Empty for shapes that are morph targets of the mesh.
  std::map<std::string, double> combination;
  bool operator==(const BlendshapeInfo&) const = default;
};

struct TemplateManifest {
  std::string id;           // names.h id rule
  std::string mesh_file;    // relative to the manifest's folder
  int vertex_count = 0;     // 1 .. kMaxTemplateVertices
  std::string units = "m";  // "m", "cm", "mm" or "unit" (unknown scale)
  // Named vertex groups ("left_eye", "mouth", "jaw", ...). Indices unique within a group.
  std::map<std::string, std::vector<int>> groups;
  // symmetry[i] is the vertex mirroring i (i itself on the midline); nullopt: no partner found.
  // Either empty (not computed) or vertex_count long, and an involution: sym(sym(i)) == i.
  std::vector<std::optional<int>> symmetry;
  // ibug68[k] is the template vertex of iBUG point k (0-based 300-W order). Empty, or 68 long.
  std::vector<int> ibug68;
  std::optional<int> chin_anchor;  // the vertex the avatar's face attaches at
  std::vector<BlendshapeInfo> blendshapes;

  bool operator==(const TemplateManifest&) const = default;

  // The mesh file resolved against the manifest's own path.
  std::filesystem::path mesh_path(const std::filesystem::path& manifest_path) const;
  const BlendshapeInfo* find_blendshape(std::string_view name) const;
};

// Checks every rule of docs/template-manifest.md; the error names the field.
Status validate(const TemplateManifest& m);

Result<TemplateManifest> parse_template_manifest(std::string_view json_text, const std::string& source);
Result<TemplateManifest> read_template_manifest(const std::filesystem::path& path);
Result<std::string> format_template_manifest(const TemplateManifest& m);
Status write_template_manifest(const std::filesystem::path& path, const TemplateManifest& m);

// "<mesh>.manifest.json" for a mesh path, where the mesh's own manifest is looked for.
std::filesystem::path manifest_path_for_mesh(const std::filesystem::path& mesh);

}  // namespace avateer::schema
