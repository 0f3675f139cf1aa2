// The free functions of edit_session.h: a face as the user controls it (FaceEdit) to and from the
// saved face, direct vertex drags, visibility marks, picking, and the blendshape sliders.
//
// edit_from_face() does not keep the face's landmarks: a FaceEdit holds what the user controls
// (pose, camera, weights, offsets, marks), and the landmarks are recomputed from it by pose_face().
// So a face whose landmarks came from elsewhere (an import, another tool) is accepted; only its
// `visible` flags are compared with the computed visibility, and where they differ they become
// marks. For a face written by to_annotated_face() the round trip is exact.
//
// A drag converts the image delta into a template-space delta at each dragged vertex (the inverse
// of the projection's Jacobian restricted to the image plane at the vertex's depth, which is exact:
// the motion keeps the depth), then spreads it over the falloff neighbourhood. Each vertex takes
// the delta of its nearest source (a dragged vertex, or with `symmetric` a dragged vertex's mirror
// partner) weighted by w(d) of that distance; a dragged vertex is its own nearest source (d = 0),
// so it moves exactly by its own delta, and the dragged vertices win ties against mirrored ones.
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "avateer/annotator/edit_session.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/data_schema/names.h"

namespace avateer::annotator {
namespace {

constexpr double kMaxPixelCoordinate = 1e6;  // the annotation format's limit on a landmark coordinate

Error invalid(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, source, field, what);
}

// The checks pose_face() would make, and those of the annotation format, with the field named.
Status check_edit(const face::FaceTemplate& t, const FaceEdit& e, const std::string& source) {
  const int n = t.vertex_count();
  const schema::Pose& p = e.state.pose;
  if (!p.rotation.coeffs().allFinite() || std::abs(p.rotation.norm() - 1.0) > 1e-6) {
    return invalid(source, "pose.rotation", "expected a unit quaternion (|q| = 1 within 1e-6)");
  }
  if (!p.translation.allFinite()) return invalid(source, "pose.translation", "not finite");
  if (!std::isfinite(p.scale) || p.scale <= 0) return invalid(source, "pose.scale", "expected a finite number > 0, found " + std::to_string(p.scale));
  const schema::Camera& c = e.state.camera;
  if (!std::isfinite(c.focal_px) || c.focal_px <= 0)
    return invalid(source, "camera.focal_px", "expected a finite number > 0, found " + std::to_string(c.focal_px));
  if (!c.principal_px.allFinite()) return invalid(source, "camera.principal_px", "not finite");
  for (const auto& [name, w] : e.state.weights) {
    if (!t.manifest.find_blendshape(name))
      return invalid(source, "weights." + name, "template \"" + t.manifest.id + "\" has no blendshape of that name");
    if (!std::isfinite(w) || std::abs(w) > 100) return invalid(source, "weights." + name, "expected a finite weight within [-100, 100]");
  }
  int previous = -1;
  for (std::size_t k = 0; k < e.state.offsets.size(); ++k) {
    const schema::VertexOffset& o = e.state.offsets[k];
    const std::string f = "offsets[" + std::to_string(k) + "]";
    if (o.vertex < 0 || o.vertex >= n) return invalid(source, f, "vertex " + std::to_string(o.vertex) + " is outside 0.." + std::to_string(n - 1));
    if (o.vertex <= previous)
      return invalid(
          source, f,
          "offsets must be sorted by vertex, each vertex once (vertex " + std::to_string(o.vertex) + " after " + std::to_string(previous) + ")");
    if (!o.delta.allFinite()) return invalid(source, f, "offset is not finite");
    previous = o.vertex;
  }
  for (const auto& [v, visible] : e.visibility_marks) {
    if (v < 0 || v >= n) return invalid(source, "visibility_marks", "vertex " + std::to_string(v) + " is outside 0.." + std::to_string(n - 1));
  }
  if (!std::isfinite(e.edit_seconds) || e.edit_seconds < 0) return invalid(source, "edit_seconds", "expected a finite number >= 0");
  return Ok{};
}

// w(d) = (1 - (d / r)^2)^2 for d < r, else 0; r = 0 gives 1 at d = 0 only.
double falloff(double d, double radius) {
  if (d == 0) return 1;
  if (d >= radius) return 0;
  const double q = 1 - (d / radius) * (d / radius);
  return q * q;
}

struct Source {
  int vertex = 0;
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();  // template units and axes
  bool mirrored = false;
};

const char* group_label(schema::BlendshapeGroup g) {
  switch (g) {
    case schema::BlendshapeGroup::kAnthropometric: return "Anthropometric";
    case schema::BlendshapeGroup::kExpression: return "Expression (FACS AU)";
    case schema::BlendshapeGroup::kFap: return "MPEG-4 FAP";
    case schema::BlendshapeGroup::kCaricature: return "Caricature";
  }
  return "";
}

void put_weight(face::Weights& w, const std::string& name, double value) {
  if (value == 0) {
    w.erase(name);
  } else {
    w[name] = value;
  }
}

}  // namespace

bool FaceEdit::operator==(const FaceEdit& o) const {
  return state.pose == o.state.pose && state.camera == o.state.camera && state.weights == o.state.weights && state.offsets == o.state.offsets &&
         visibility_marks == o.visibility_marks && flipped_from == o.flipped_from && origin == o.origin && edit_seconds == o.edit_seconds;
}

Result<FaceEdit> edit_from_face(const face::FaceTemplate& t, const schema::AnnotatedFace& f) {
  const int n = t.vertex_count();
  if (f.landmarks.rows() != n) {
    return invalid("", "landmarks",
                   "expected " + std::to_string(n) + " landmarks (template \"" + t.manifest.id + "\"), found " + std::to_string(f.landmarks.rows()));
  }
  if (f.visible.size() != static_cast<std::size_t>(n)) {
    return invalid("", "landmarks", "expected " + std::to_string(n) + " visibility flags, found " + std::to_string(f.visible.size()));
  }
  FaceEdit e;
  e.state.pose = f.pose;
  e.state.camera = f.camera;
  e.state.weights = f.weights;
  e.state.offsets = f.offsets;
  e.flipped_from = f.flipped_from;
  e.origin = f.origin;
  e.edit_seconds = f.edit_seconds;
  if (Status s = check_edit(t, e, ""); !s) return s.error();
  auto posed = face::pose_face(t, e.state);
  if (!posed) return posed.error();
  for (int i = 0; i < n; ++i) {
    if (f.visible[i] != posed->visible[i]) e.visibility_marks[i] = f.visible[i];
  }
  return e;
}

Result<schema::AnnotatedFace> to_annotated_face(const face::FaceTemplate& t, const FaceEdit& e) {
  if (Status s = check_edit(t, e, ""); !s) return s.error();
  auto posed = face::pose_face(t, e.state);
  if (!posed) return posed.error();
  for (Eigen::Index i = 0; i < posed->landmarks.rows(); ++i) {
    if (!posed->landmarks.row(i).allFinite() || posed->landmarks.row(i).cwiseAbs().maxCoeff() > kMaxPixelCoordinate) {
      return invalid("", "landmarks[" + std::to_string(i) + "]", "the posed vertex projects outside +-1e6 pixels (at or behind the camera?)");
    }
  }
  schema::AnnotatedFace f;
  f.landmarks = std::move(posed->landmarks);
  f.visible = std::move(posed->visible);
  for (const auto& [v, visible] : e.visibility_marks) f.visible[v] = visible;
  f.pose = e.state.pose;
  f.camera = e.state.camera;
  f.weights = e.state.weights;
  f.offsets = e.state.offsets;
  f.flipped_from = e.flipped_from;
  f.origin = e.origin;
  f.edit_seconds = e.edit_seconds;
  return f;
}

Result<FaceEdit> drag_vertices(const face::FaceTemplate& t, const FaceEdit& e, const std::vector<int>& vertices, const Eigen::Vector2d& image_delta,
                               const DragOptions& options) {
  const std::string source = "drag_vertices";
  const int n = t.vertex_count();
  if (vertices.empty()) return invalid(source, "vertices", "no vertex to drag");
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    if (vertices[k] < 0 || vertices[k] >= n) {
      return invalid(source, "vertices[" + std::to_string(k) + "]",
                     "vertex " + std::to_string(vertices[k]) + " is outside 0.." + std::to_string(n - 1));
    }
  }
  if (!image_delta.allFinite()) return invalid(source, "image_delta", "not finite");
  if (!std::isfinite(options.radius) || options.radius < 0)
    return invalid(source, "options.radius", "expected a finite number >= 0, found " + std::to_string(options.radius));
  if (Status s = check_edit(t, e, source); !s) return s.error();
  auto posed = face::pose_face(t, e.state, {.backface_test = false, .depth_test = false});
  if (!posed) return posed.error();

  // Image delta -> camera-space delta in the image plane at the vertex's depth -> template axes.
  const schema::Pose& pose = e.state.pose;
  const schema::Camera& cam = e.state.camera;
  const Eigen::Matrix3d to_template = pose.rotation.normalized().toRotationMatrix().transpose() / pose.scale;
  const std::set<int> dragged(vertices.begin(), vertices.end());
  std::vector<Source> sources;
  for (int v : dragged) {
    double per_px = 1.0 / cam.focal_px;  // camera units per pixel
    if (cam.model == schema::CameraModel::kPinhole) {
      const double depth = -posed->camera_points(v, 2);
      if (!(depth > 0)) return invalid(source, "vertices", "vertex " + std::to_string(v) + " is at or behind the camera plane");
      per_px = depth / cam.focal_px;
    }
    const Eigen::Vector3d camera_delta(image_delta.x() * per_px, -image_delta.y() * per_px, 0);  // image y down, camera y up
    sources.push_back({v, to_template * camera_delta, false});
  }
  const auto& sym = t.manifest.symmetry;
  const bool symmetric = options.symmetric && static_cast<int>(sym.size()) == n;
  if (symmetric) {
    const std::size_t own = sources.size();
    for (std::size_t k = 0; k < own; ++k) {
      const std::optional<int> partner = sym[sources[k].vertex];
      if (!partner || *partner == sources[k].vertex || dragged.count(*partner)) continue;
      const Eigen::Vector3d d = sources[k].delta;
      sources.push_back({*partner, Eigen::Vector3d(-d.x(), d.y(), d.z()), true});
    }
  }

  // Each vertex takes the delta of its nearest source, weighted by the falloff (ties: the dragged
  // vertex, listed first, wins).
  std::map<int, Eigen::Vector3d> added;
  if (options.radius == 0) {
    for (const Source& s : sources) added.emplace(s.vertex, s.delta);
  } else {
    const Eigen::MatrixX3d& shape = posed->shape;
    for (int i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      const Source* nearest = nullptr;
      for (const Source& s : sources) {
        const double d = (shape.row(i) - shape.row(s.vertex)).norm();
        if (d < best) {
          best = d;
          nearest = &s;
        }
      }
      const double w = falloff(best, options.radius);
      if (w > 0) added.emplace(i, w * nearest->delta);
    }
  }
  if (symmetric) {
    for (auto& [v, d] : added) {
      if (sym[v] && *sym[v] == v) d.x() = 0;  // the midline stays on the midline
    }
  }

  // Accumulate onto the existing offsets, sorted by vertex and unique.
  std::map<int, Eigen::Vector3d> merged;
  for (const schema::VertexOffset& o : e.state.offsets) merged[o.vertex] = o.delta;
  for (const auto& [v, d] : added) {
    if (d.isZero(0)) continue;
    auto [it, inserted] = merged.emplace(v, d);
    if (!inserted) it->second += d;
  }
  FaceEdit out = e;
  out.state.offsets.clear();
  for (const auto& [v, d] : merged) out.state.offsets.push_back({v, d});
  return out;
}

FaceEdit clear_offsets(const FaceEdit& e, const std::vector<int>& vertices) {
  FaceEdit out = e;
  if (vertices.empty()) {
    out.state.offsets.clear();
    return out;
  }
  const std::set<int> cleared(vertices.begin(), vertices.end());
  std::erase_if(out.state.offsets, [&](const schema::VertexOffset& o) { return cleared.count(o.vertex) > 0; });
  return out;
}

FaceEdit mark_visibility(const FaceEdit& e, const std::vector<int>& vertices, std::optional<bool> visible) {
  FaceEdit out = e;
  for (int v : vertices) {
    if (visible) {
      out.visibility_marks[v] = *visible;
    } else {
      out.visibility_marks.erase(v);
    }
  }
  return out;
}

std::optional<int> pick_vertex(const schema::AnnotatedFace& posed, const Eigen::Vector2d& image_point, double max_distance_px, bool include_hidden) {
  std::optional<int> best;
  double best_d2 = max_distance_px * max_distance_px;
  for (Eigen::Index i = 0; i < posed.landmarks.rows(); ++i) {
    if (!include_hidden && static_cast<std::size_t>(i) < posed.visible.size() && !posed.visible[i]) continue;
    const double d2 = (posed.landmarks.row(i).transpose() - image_point).squaredNorm();
    if (d2 <= best_d2) {
      if (best && d2 == best_d2) continue;  // the lower index wins a tie
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::vector<ShapeGroupControls> shape_controls(const face::FaceTemplate& t) {
  std::vector<ShapeGroupControls> out;
  for (schema::BlendshapeGroup g : {schema::BlendshapeGroup::kAnthropometric, schema::BlendshapeGroup::kExpression, schema::BlendshapeGroup::kFap,
                                    schema::BlendshapeGroup::kCaricature}) {
    ShapeGroupControls group;
    group.group = g;
    group.label = group_label(g);
    const face::WeightBounds bounds = face::default_bounds(g);
    for (const schema::BlendshapeInfo& b : t.manifest.blendshapes) {
      if (b.group != g) continue;
      ShapeControl c;
      c.name = b.name;
      if (schema::blendshape_side(b.name) != schema::Side::kNone) {
        const std::string mirror = schema::mirror_blendshape_name(b.name);
        if (t.manifest.find_blendshape(mirror)) c.partner = mirror;
      }
      c.lower = bounds.lower;
      c.upper = bounds.upper;
      group.controls.push_back(std::move(c));
    }
    if (!group.controls.empty()) out.push_back(std::move(group));
  }
  return out;
}

FaceEdit set_weight(const face::FaceTemplate& t, const FaceEdit& e, const std::string& name, double weight, bool linked) {
  const schema::BlendshapeInfo* info = t.manifest.find_blendshape(name);
  if (!info || !std::isfinite(weight)) return e;
  FaceEdit out = e;
  const face::WeightBounds b = face::default_bounds(info->group);
  put_weight(out.state.weights, name, std::clamp(weight, b.lower, b.upper));
  if (linked && schema::blendshape_side(name) != schema::Side::kNone) {
    const std::string mirror = schema::mirror_blendshape_name(name);
    if (const schema::BlendshapeInfo* partner = t.manifest.find_blendshape(mirror)) {
      const face::WeightBounds pb = face::default_bounds(partner->group);
      put_weight(out.state.weights, mirror, std::clamp(weight, pb.lower, pb.upper));
    }
  }
  return out;
}

FaceEdit reset_group(const face::FaceTemplate& t, const FaceEdit& e, schema::BlendshapeGroup group) {
  FaceEdit out = e;
  std::erase_if(out.state.weights, [&](const auto& w) {
    const schema::BlendshapeInfo* info = t.manifest.find_blendshape(w.first);
    return info && info->group == group;
  });
  return out;
}

}  // namespace avateer::annotator
