#include "avateer/blendshapes/face_template.h"

#include <cmath>
#include <set>

namespace avateer::face {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "face template", field, what); }

}  // namespace

const Morph* FaceTemplate::find_morph(std::string_view name) const {
  for (const Morph& m : morphs) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

bool FaceTemplate::operator==(const FaceTemplate& o) const {
  auto same = [](const auto& a, const auto& b) { return a.rows() == b.rows() && a.cols() == b.cols() && a == b; };
  return manifest == o.manifest && same(neutral, o.neutral) && same(triangles, o.triangles) && same(uvs, o.uvs) &&
         same(uv_triangles, o.uv_triangles) && morphs == o.morphs;
}

Status validate(const FaceTemplate& t) {
  if (Status s = schema::validate(t.manifest); !s) return s.error().with_source("face template manifest");
  const int n = t.vertex_count();
  if (n != t.manifest.vertex_count) {
    return invalid("neutral", "the mesh has " + std::to_string(n) + " vertices, the manifest says " + std::to_string(t.manifest.vertex_count));
  }
  if (!t.neutral.allFinite()) return invalid("neutral", "non-finite vertex position");
  if (t.triangles.size() > 0 && (t.triangles.minCoeff() < 0 || t.triangles.maxCoeff() >= n)) return invalid("triangles", "vertex index out of range");
  if (t.uv_triangles.rows() != 0) {
    if (t.uv_triangles.rows() != t.triangles.rows()) return invalid("uv_triangles", "expected one row per triangle");
    if (t.uv_triangles.minCoeff() < 0 || t.uv_triangles.maxCoeff() >= t.uvs.rows()) return invalid("uv_triangles", "uv index out of range");
  }
  if (!t.uvs.allFinite()) return invalid("uvs", "non-finite texture coordinate");
  std::set<std::string> seen;
  for (std::size_t k = 0; k < t.morphs.size(); ++k) {
    const Morph& m = t.morphs[k];
    const std::string f = "morphs[" + std::to_string(k) + "] (" + m.name + ")";
    if (m.deltas.rows() != n) return invalid(f, "expected " + std::to_string(n) + " x 3 deltas, found " + std::to_string(m.deltas.rows()) + " rows");
    if (!m.deltas.allFinite()) return invalid(f, "non-finite delta");
    if (!seen.insert(m.name).second) return invalid(f, "appears twice");
    const schema::BlendshapeInfo* info = t.manifest.find_blendshape(m.name);
    if (!info) return invalid(f, "not a blendshape of the manifest");
    if (!info->combination.empty()) return invalid(f, "a combination shape has no morph target of its own");
  }
  for (const schema::BlendshapeInfo& b : t.manifest.blendshapes) {
    if (b.combination.empty() && !seen.count(b.name)) return invalid("morphs", "blendshape \"" + b.name + "\" of the manifest has no morph target");
  }
  return Ok{};
}

Result<Weights> expand_weights(const FaceTemplate& t, const Weights& weights) {
  Weights out;
  for (const auto& [name, w] : weights) {
    if (!std::isfinite(w)) return invalid("weights." + name, "not finite");
    const schema::BlendshapeInfo* info = t.manifest.find_blendshape(name);
    if (!info) return invalid("weights." + name, "template \"" + t.manifest.id + "\" has no blendshape of that name");
    if (info->combination.empty()) {
      out[name] += w;
    } else {
      for (const auto& [part, c] : info->combination) out[part] += w * c;
    }
  }
  return out;
}

Result<Eigen::MatrixX3d> evaluate_shape(const FaceTemplate& t, const Weights& weights, const std::vector<schema::VertexOffset>& offsets) {
  auto expanded = expand_weights(t, weights);
  if (!expanded) return expanded.error();
  Eigen::MatrixX3d v = t.neutral;
  for (const auto& [name, w] : *expanded) {
    if (w == 0) continue;
    const Morph* m = t.find_morph(name);
    if (!m) return invalid("weights." + name, "no morph target");
    v += w * m->deltas;
  }
  for (const schema::VertexOffset& o : offsets) {
    if (o.vertex < 0 || o.vertex >= t.vertex_count()) return invalid("offsets", "vertex " + std::to_string(o.vertex) + " out of range");
    v.row(o.vertex) += o.delta.transpose();
  }
  return v;
}

Result<Eigen::MatrixX2d> per_vertex_uvs(const FaceTemplate& t, double tolerance) {
  const int n = t.vertex_count();
  if (t.uv_triangles.rows() == 0) {
    if (t.uvs.rows() == n) return t.uvs;
    return invalid("uvs", "no uv_triangles and not one uv per vertex");
  }
  Eigen::MatrixX2d out = Eigen::MatrixX2d::Constant(n, 2, std::nan(""));
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int v = t.triangles(f, c);
      const Eigen::RowVector2d uv = t.uvs.row(t.uv_triangles(f, c));
      if (std::isnan(out(v, 0))) {
        out.row(v) = uv;
      } else if ((out.row(v) - uv).cwiseAbs().maxCoeff() > tolerance) {
        return invalid("uvs", "vertex " + std::to_string(v) + " has different texture coordinates on different triangles (a seam)");
      }
    }
  }
  for (int v = 0; v < n; ++v) {
    if (std::isnan(out(v, 0))) out.row(v).setZero();  // a vertex on no triangle
  }
  return out;
}

}  // namespace avateer::face
