// dense_tables (dense.h).
#include "avateer/trainer/dense.h"

#include "avateer/blendshapes/flip.h"
#include "avateer/blendshapes/topology.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/template_manifest.h"

namespace avateer::trainer {

Result<asm_core::TemplateLink> template_link(const face::FaceTemplate& t) {
  auto json = schema::format_template_manifest(t.manifest);
  if (!json) return json.error();
  return asm_core::TemplateLink{t.manifest.id, schema::sha256_hex(*json)};
}

void use_dense_tables(const DenseTables& tables, TrainOptions& options) {
  options.landmarks = tables.landmarks;
  options.ibug68 = tables.ibug68;
  options.template_link = tables.link;
}

Result<DenseTables> dense_tables(const face::FaceTemplate& t, double interior_weight) {
  const std::string source = "template \"" + t.manifest.id + "\"";
  if (!(interior_weight > 0 && interior_weight <= 1))
    return Error(ErrorKind::kInvalid, "dense_tables", "interior_weight", "expected a value in (0, 1]");
  if (t.manifest.ibug68.size() != 68) return Error(ErrorKind::kInvalid, source, "ibug68", "a dense model needs the template's 68-point map");
  auto topo = face::build_topology(t.neutral, t.triangles);
  if (!topo) return topo.error();
  const int n = t.vertex_count();
  DenseTables d;
  // The flip's own map: complete, an involution, unmatched vertices their own mirrors.
  auto mirror = face::flip_map(t.manifest.symmetry, {.unmatched_to_self = true});
  if (!mirror) return Error(mirror.error().kind(), source, mirror.error().field(), mirror.error().what());
  d.landmarks.mirror = std::move(mirror).value();
  d.landmarks.neighbours.assign(static_cast<std::size_t>(n), {-1, -1});
  // The frontal view, y down: the model frame's axes.
  Eigen::MatrixX2d projected(n, 2);
  projected.col(0) = t.neutral.col(0);
  projected.col(1) = -t.neutral.col(1);
  Eigen::MatrixX2d image_normals(n, 2);
  image_normals.col(0) = topo->normals.col(0);
  image_normals.col(1) = -topo->normals.col(1);
  d.landmarks.model_normals = face::profile_directions(*topo, projected, image_normals);
  d.landmarks.weights = Eigen::VectorXd::Constant(n, interior_weight);
  for (int i = 0; i < n; ++i) {
    if (topo->is_boundary(i)) {
      d.landmarks.weights(i) = 1.0;
      ++d.boundary_count;
    }
  }
  d.ibug68 = t.manifest.ibug68;
  auto link = template_link(t);
  if (!link) return link.error();
  d.link = *link;
  return d;
}

}  // namespace avateer::trainer
