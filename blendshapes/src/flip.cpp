// The index-invariant flip of annotated faces (flip.h gives the formulas and why they hold).
#include "avateer/blendshapes/flip.h"

#include <algorithm>
#include <string>

#include "avateer/data_schema/names.h"

namespace avateer::face {
namespace {

constexpr const char* kSource = "flip";
constexpr std::size_t kListedUnmatched = 10;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, kSource, field, what); }

Error prefixed(const Error& e, const std::string& prefix) {
  return Error(e.kind(), e.source(), e.field().empty() ? prefix : prefix + "." + e.field(), e.what());
}

}  // namespace

Result<std::vector<int>> flip_map(const std::vector<std::optional<int>>& symmetry, const FlipOptions& options) {
  const std::size_t n = symmetry.size();
  if (n == 0) return invalid("symmetry", "empty: the template has no symmetry map (compute_symmetry makes one)");
  std::vector<int> out(n);
  std::vector<int> unmatched;
  for (std::size_t i = 0; i < n; ++i) {
    if (!symmetry[i]) {
      unmatched.push_back(static_cast<int>(i));
      out[i] = static_cast<int>(i);
      continue;
    }
    const int j = *symmetry[i];
    if (j < 0 || static_cast<std::size_t>(j) >= n) {
      return invalid("symmetry[" + std::to_string(i) + "]", "partner " + std::to_string(j) + " outside 0.." + std::to_string(n - 1));
    }
    out[i] = j;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto& back = symmetry[static_cast<std::size_t>(out[i])];
    if (symmetry[i] && back != static_cast<int>(i)) {
      return invalid("symmetry[" + std::to_string(i) + "]",
                     "not an involution: symmetry[" + std::to_string(i) + "] = " + std::to_string(out[i]) + " but symmetry[" +
                         std::to_string(out[i]) + "] = " + (back ? std::to_string(*back) : std::string("none")) + ", expected " + std::to_string(i));
    }
  }
  if (!unmatched.empty() && !options.unmatched_to_self) {
    std::string list;
    for (std::size_t k = 0; k < std::min(unmatched.size(), kListedUnmatched); ++k) list += (k ? ", " : "") + std::to_string(unmatched[k]);
    if (unmatched.size() > kListedUnmatched) list += ", ...";
    return invalid("symmetry", std::to_string(unmatched.size()) + " vertices have no mirror partner (" + list +
                                   "): a flip needs every landmark's partner (FlipOptions::unmatched_to_self maps them to themselves)");
  }
  return out;
}

schema::Pose flip_pose(const schema::Pose& pose) {
  schema::Pose out = pose;
  out.rotation = Eigen::Quaterniond(pose.rotation.w(), pose.rotation.x(), -pose.rotation.y(), -pose.rotation.z());
  out.translation.x() = -pose.translation.x();
  return out;
}

schema::Camera flip_camera(const schema::Camera& camera, int image_width) {
  schema::Camera out = camera;
  out.principal_px.x() = static_cast<double>(image_width - 1) - camera.principal_px.x();
  return out;
}

std::map<std::string, double> flip_weights(const std::map<std::string, double>& weights) {
  std::map<std::string, double> out;
  for (const auto& [name, w] : weights) out.emplace(schema::mirror_blendshape_name(name), w);
  return out;
}

Result<schema::AnnotatedFace> flip_face(const schema::AnnotatedFace& face, const std::vector<std::optional<int>>& symmetry, int image_width,
                                        const schema::FlipSource& source, const FlipOptions& options) {
  if (image_width < 1) return invalid("image_width", "expected >= 1 pixel, found " + std::to_string(image_width));
  Result<std::vector<int>> map = flip_map(symmetry, options);
  if (!map) return map.error();
  const std::vector<int>& sym = *map;
  const Eigen::Index n = static_cast<Eigen::Index>(sym.size());
  if (face.landmarks.rows() != n) {
    return invalid("landmarks", "expected " + std::to_string(n) + " rows (the symmetry map's N), found " + std::to_string(face.landmarks.rows()));
  }
  if (static_cast<Eigen::Index>(face.visible.size()) != n) {
    return invalid("visible", "expected " + std::to_string(n) + " entries, found " + std::to_string(face.visible.size()));
  }
  for (std::size_t k = 0; k < face.offsets.size(); ++k) {
    const int v = face.offsets[k].vertex;
    if (v < 0 || v >= n) return invalid("offsets[" + std::to_string(k) + "]", "vertex " + std::to_string(v) + " outside 0.." + std::to_string(n - 1));
  }

  schema::AnnotatedFace out = face;
  const double right = static_cast<double>(image_width - 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int s = sym[static_cast<std::size_t>(i)];
    out.landmarks(i, 0) = right - face.landmarks(s, 0);
    out.landmarks(i, 1) = face.landmarks(s, 1);
    out.visible[static_cast<std::size_t>(i)] = face.visible[static_cast<std::size_t>(s)];
  }
  out.pose = flip_pose(face.pose);
  out.camera = flip_camera(face.camera, image_width);
  out.weights = flip_weights(face.weights);
  out.offsets.clear();
  for (const schema::VertexOffset& o : face.offsets) {
    out.offsets.push_back({sym[static_cast<std::size_t>(o.vertex)], Eigen::Vector3d(-o.delta.x(), o.delta.y(), o.delta.z())});
  }
  std::sort(out.offsets.begin(), out.offsets.end(), [](const schema::VertexOffset& a, const schema::VertexOffset& b) { return a.vertex < b.vertex; });
  if (face.flipped_from) {
    out.flipped_from.reset();
  } else {
    out.flipped_from = source;
  }
  return out;
}

Result<schema::Annotation> flip_annotation(const schema::Annotation& annotation, const std::string& annotation_file,
                                           const std::vector<std::optional<int>>& symmetry, const std::string& flipped_image_sha256,
                                           const FlipOptions& options) {
  if (static_cast<std::size_t>(annotation.template_ref.vertex_count) != symmetry.size()) {
    return invalid("template.vertex_count", "the annotation's template has " + std::to_string(annotation.template_ref.vertex_count) +
                                                " vertices, the symmetry map " + std::to_string(symmetry.size()));
  }
  schema::Annotation out = annotation;
  out.image.path = schema::flipped_image_path(annotation.image.path).string();
  out.image.sha256 = flipped_image_sha256;
  for (std::size_t k = 0; k < annotation.faces.size(); ++k) {
    Result<schema::AnnotatedFace> f =
        flip_face(annotation.faces[k], symmetry, annotation.image.width, schema::FlipSource{annotation_file, static_cast<int>(k)}, options);
    if (!f) return prefixed(f.error(), "faces[" + std::to_string(k) + "]");
    out.faces[k] = std::move(*f);
  }
  return out;
}

}  // namespace avateer::face
