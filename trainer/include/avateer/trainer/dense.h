// avateer/trainer/dense.h — what a dense model (one landmark per template vertex) takes from its
// face template: the landmark tables of TrainOptions (train.h) and the model's template link.
//
// - mirror: the template's symmetry map made complete by flip.h's flip_map (a vertex without a
//   partner is its own mirror; a map that is empty or not an involution is refused).
// - normals: the vertex's profile direction in the template's frontal view (topology.h's
//   profile_directions of the neutral projected with x right, y down): across the boundary for
//   vertices on a boundary loop (the face's outline, the eye and mouth openings), along the
//   surface normal's image direction elsewhere, radially outward where that is unreliable. They
//   are model-frame normals (LandmarkInfo::model_normals; no contour neighbours), rotated with
//   the shape at search time.
// - weights: 1 on boundary loops, where the image has an edge to lock onto; `interior_weight`
//   elsewhere (interior vertices are placed mostly by the shape model).
// - ibug68: the manifest's 68-point map; the link: the manifest id and the SHA-256 of its JSON as
//   data-schema formats it (format_template_manifest), so a model names the exact template.
#pragma once

#include "avateer/asm_core/model.h"
#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/trainer/train.h"

namespace avateer::trainer {

struct DenseTables {
  asm_core::LandmarkInfo landmarks;
  std::vector<int> ibug68;
  asm_core::TemplateLink link;
  int boundary_count = 0;  // landmarks on a boundary loop (weight 1)
};

// Fails (kInvalid) when the template has no 68-point map, no triangles, a symmetry map flip_map
// refuses, or interior_weight is not in (0, 1].
Result<DenseTables> dense_tables(const face::FaceTemplate& t, double interior_weight = 0.3);

// Sets what a dense model of the tables' template takes from it: options.landmarks, ibug68 and
// template_link.
void use_dense_tables(const DenseTables& tables, TrainOptions& options);

// The link of a template (id and manifest hash), as dense_tables sets it.
Result<asm_core::TemplateLink> template_link(const face::FaceTemplate& t);

}  // namespace avateer::trainer
