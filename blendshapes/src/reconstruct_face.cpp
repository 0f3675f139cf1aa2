// The paper's Algorithm 2 (reconstruct_face.h): 2D landmarks -> 3D face vertices and texture
// coordinates. Each step is one function, in the order of the algorithm.
#include "avateer/blendshapes/reconstruct_face.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace avateer::face {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "reconstruct_face", field, what); }

// A spread below this fraction of the coordinates' magnitude is rounding noise (the mean of equal
// values is not exactly that value), not a shape.
constexpr double kMinRelativeSpread = 1e-9;

// Population standard deviation (divided by N) of one column; 0 when it is rounding noise.
double standard_deviation(const Eigen::VectorXd& v) {
  const double mean = v.mean();
  const double sd = std::sqrt((v.array() - mean).square().mean());
  return sd > kMinRelativeSpread * v.cwiseAbs().maxCoeff() ? sd : 0.0;
}

Status check_size(int width, int height) {
  if (width < 1) return invalid("width", "expected >= 1 pixel, found " + std::to_string(width));
  if (height < 1) return invalid("height", "expected >= 1 pixel, found " + std::to_string(height));
  return Ok{};
}

}  // namespace

// Step 1.
Eigen::MatrixX2d texture_coordinates(const Eigen::MatrixX2d& landmarks, int width, int height) {
  Eigen::MatrixX2d c(landmarks.rows(), 2);
  c.col(0) = landmarks.col(0) / static_cast<double>(width);
  c.col(1) = (1.0 - landmarks.col(1).array() / static_cast<double>(height)).matrix();
  return c;
}

// Decision (a).
Result<Eigen::MatrixX2d> frontal_template_shape(const FaceTemplate& t, int width, int height) {
  if (Status s = check_size(width, height); !s) return s.error();
  if (t.neutral.rows() == 0) return invalid("neutral", "the template has no vertices");
  if (!t.neutral.allFinite()) return invalid("neutral", "not finite");
  const Eigen::Vector3d lo = t.neutral.colwise().minCoeff(), hi = t.neutral.colwise().maxCoeff();
  const double extent_x = hi.x() - lo.x(), extent_y = hi.y() - lo.y();
  if (!(extent_x > 0) || !(extent_y > 0)) return invalid("neutral", "the template is flat in x or y: no frontal shape");
  const double w = width, h = height;
  const double k = kFrontalFill * std::min(w / extent_x, h / extent_y);
  const double x_mid = 0.5 * (lo.x() + hi.x()), y_mid = 0.5 * (lo.y() + hi.y());
  Eigen::MatrixX2d f(t.neutral.rows(), 2);
  f.col(0) = ((t.neutral.col(0).array() - x_mid) * k + 0.5 * w).matrix();
  f.col(1) = (0.5 * h - (t.neutral.col(1).array() - y_mid) * k).matrix();  // template y up -> image y down
  return f;
}

// Step 3 (decision (b): the y flip).
Eigen::MatrixX3d pseudo_3d(const Eigen::MatrixX2d& aligned, int width, int height, const Eigen::VectorXd& z) {
  Eigen::MatrixX3d p(aligned.rows(), 3);
  p.col(0) = (aligned.col(0).array() / static_cast<double>(width) - 0.5).matrix();
  p.col(1) = (0.5 - aligned.col(1).array() / static_cast<double>(height)).matrix();
  p.col(2) = z;
  return p;
}

// Step 4's factors (decision (c)).
Result<Eigen::Vector3d> template_scale_factors(const Eigen::MatrixX3d& pseudo, const Eigen::MatrixX3d& neutral) {
  if (pseudo.rows() != neutral.rows() || pseudo.rows() == 0) {
    return invalid("pseudo",
                   "expected " + std::to_string(neutral.rows()) + " points (one per template vertex), found " + std::to_string(pseudo.rows()));
  }
  Eigen::Vector3d f = Eigen::Vector3d::Ones();
  for (int d = 0; d < 2; ++d) {
    const char* axis = d == 0 ? "x" : "y";
    const double model = standard_deviation(neutral.col(d));
    const double asm_sd = standard_deviation(pseudo.col(d));
    if (!(model > 0)) return invalid("neutral", std::string("the template has no spread in ") + axis);
    if (!(asm_sd > 0)) return invalid("landmarks", std::string("the aligned landmarks have no spread in ") + axis);
    f(d) = model / asm_sd;
  }
  return f;
}

Result<ReconstructedFace> reconstruct_face(const Eigen::MatrixX2d& landmarks, int width, int height, const FaceTemplate& t,
                                           const ReconstructOptions& options) {
  const int n = t.vertex_count();
  if (landmarks.rows() != n) {
    return invalid("landmarks", "expected " + std::to_string(n) + " landmarks (one per vertex of template \"" + t.manifest.id + "\"), found " +
                                    std::to_string(landmarks.rows()));
  }
  for (int i = 0; i < n; ++i) {
    if (!landmarks.row(i).allFinite()) return invalid("landmarks[" + std::to_string(i) + "]", "not finite");
  }
  if (Status s = check_size(width, height); !s) return s.error();
  if (!t.manifest.chin_anchor) return invalid("manifest.chin_anchor", "template \"" + t.manifest.id + "\" has no chin anchor");
  const int anchor = *t.manifest.chin_anchor;
  if (anchor < 0 || anchor >= n) return invalid("manifest.chin_anchor", "vertex " + std::to_string(anchor) + " out of range");
  if (options.anchor_position && !options.anchor_position->allFinite()) return invalid("options.anchor_position", "not finite");

  ReconstructedFace r;
  r.texcoords = texture_coordinates(landmarks, width, height);  // step 1
  auto frontal = frontal_template_shape(t, width, height);
  if (!frontal) return frontal.error();
  auto alignment = numerics::fit_similarity_2d(landmarks, *frontal, options.alignment_weights);  // step 2
  if (!alignment) {
    const Error& e = alignment.error();
    const std::string field = e.field() == "from" ? "landmarks" : e.field() == "weights" ? "options.alignment_weights" : e.field();
    return Error(e.kind(), "reconstruct_face", field, e.what());
  }
  r.alignment = *alignment;
  const Eigen::MatrixX3d pseudo = pseudo_3d(r.alignment.apply(landmarks), width, height, t.neutral.col(2));  // step 3
  auto factors = template_scale_factors(pseudo, t.neutral);                                                  // step 4
  if (!factors) return factors.error();
  r.scale = *factors;
  Eigen::MatrixX3d v = pseudo * r.scale.asDiagonal();
  const Eigen::Vector3d target = options.anchor_position ? *options.anchor_position : Eigen::Vector3d(t.neutral.row(anchor).transpose());
  r.translation = target - v.row(anchor).transpose();  // step 5
  r.vertices = v.rowwise() + r.translation.transpose();
  return r;
}

}  // namespace avateer::face
