// Face templates from OBJ files (obj_io.h): one neutral mesh plus one mesh per blendshape.
#include <set>

#include "avateer/blendshapes/obj_io.h"
#include "avateer/blendshapes/template_io.h"

namespace avateer::face {

FaceTemplate template_geometry(const ObjMesh& mesh) {
  FaceTemplate t;
  t.neutral = mesh.positions;
  t.triangles = mesh.triangles;
  if (mesh.uv_triangles.rows() != 0) {
    t.uvs = mesh.uvs;
    t.uv_triangles = mesh.uv_triangles;
  }
  return t;
}

Result<FaceTemplate> load_obj_template(const std::filesystem::path& neutral_obj, const std::map<std::string, std::filesystem::path>& blendshape_objs,
                                       const std::optional<schema::TemplateManifest>& manifest, const ObjReadOptions& options) {
  auto neutral = read_obj(neutral_obj, options);
  if (!neutral) return neutral.error();
  FaceTemplate t = template_geometry(*neutral);
  const Eigen::Index n = neutral->positions.rows();

  // Morph order: the manifest's blendshape order, then any other given shape by name.
  std::vector<std::string> order;
  std::set<std::string> placed;
  if (manifest) {
    for (const schema::BlendshapeInfo& b : manifest->blendshapes) {
      if (blendshape_objs.count(b.name) && placed.insert(b.name).second) order.push_back(b.name);
    }
  }
  for (const auto& [name, path] : blendshape_objs) {
    if (placed.insert(name).second) order.push_back(name);
  }

  for (const std::string& name : order) {
    const std::filesystem::path& path = blendshape_objs.at(name);
    auto shape = read_obj(path, options);
    if (!shape) return shape.error();
    if (shape->positions.rows() != n) {
      return Error(ErrorKind::kInvalid, path.string(), "v",
                   "blendshape \"" + name + "\" has " + std::to_string(shape->positions.rows()) + " vertices, the neutral mesh " +
                       neutral_obj.string() + " has " + std::to_string(n) + " (every file must have the same vertices in the same order)");
    }
    if (shape->triangles.rows() != neutral->triangles.rows()) {
      return Error(ErrorKind::kInvalid, path.string(), "f",
                   "blendshape \"" + name + "\" has " + std::to_string(shape->triangles.rows()) + " triangles, the neutral mesh " +
                       neutral_obj.string() + " has " + std::to_string(neutral->triangles.rows()));
    }
    for (Eigen::Index f = 0; f < shape->triangles.rows(); ++f) {
      if (shape->triangles.row(f) != neutral->triangles.row(f)) {
        return Error(ErrorKind::kInvalid, path.string(), "f",
                     "blendshape \"" + name + "\": triangle " + std::to_string(f) + " differs from the neutral mesh " + neutral_obj.string() +
                         "'s (the files must share their faces)");
      }
    }
    t.morphs.push_back(Morph{name, shape->positions - neutral->positions});
  }

  if (!manifest) return with_derived_manifest(std::move(t), neutral_obj);
  t.manifest = *manifest;
  if (t.manifest.vertex_count != n) {
    return Error(ErrorKind::kInvalid, neutral_obj.string(), "mesh.vertex_count",
                 "the manifest of template \"" + t.manifest.id + "\" says " + std::to_string(t.manifest.vertex_count) + " vertices, the mesh has " +
                     std::to_string(n));
  }
  if (Status s = validate(t); !s) return s.error().with_source(neutral_obj.string());
  return t;
}

}  // namespace avateer::face
