// generate_default_template: the neutral mesh (default_template_mesh.cpp), its manifest
// (default_template_groups.cpp), texture coordinates, then generate_blendshapes.
#include "avateer/blendshapes/default_template.h"

#include <cstdio>
#include <cstdlib>

#include "avateer/blendshapes/auto_blendshapes.h"
#include "avateer/data_schema/check.h"
#include "default_template_internal.h"

namespace avateer::face {
namespace {

// The frontal planar texture projection: kUvSpan metres across the whole image, centred on the
// midline at kUvCentreY (the middle of the forehead-to-chin span, -0.02 m), so every vertex lands
// inside [0, 1]^2 with a margin.
constexpr double kUvSpan = 0.2;
constexpr double kUvCentreY = -0.02;

}  // namespace

FaceTemplate generate_default_template(const DefaultTemplateOptions& options) {
  const default_face::Mesh mesh = default_face::build_mesh(options.density);
  FaceTemplate t;
  t.manifest = default_face::build_manifest(mesh);
  t.neutral = mesh.positions;
  t.triangles = mesh.triangles;
  t.uvs.resize(t.neutral.rows(), 2);
  t.uvs.col(0) = (t.neutral.col(0).array() / kUvSpan + 0.5).matrix();
  t.uvs.col(1) = ((t.neutral.col(1).array() - kUvCentreY) / kUvSpan + 0.5).matrix();
  t.uv_triangles = t.triangles;
  if (!options.blendshapes) return t;
  Result<FaceTemplate> shaped = generate_blendshapes(t);
  AVATEER_CHECK(shaped) << "avateer::face::generate_default_template: generate_blendshapes failed: " << shaped.error().message();
  return std::move(shaped).value();
}

}  // namespace avateer::face
