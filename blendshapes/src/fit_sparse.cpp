// The Ceres fit of the face template to sparse 2D points (fit_sparse.h). Ceres is included here
// only; every input is validated before a Ceres object is made (Ceres aborts on bad data).
#include "avateer/blendshapes/fit_sparse.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "fit_sparse", field, what); }

bool finite_positive(double v) { return std::isfinite(v) && v > 0; }

// Residual of one observed point at a given template-space position: 2 values, (projection -
// observation) in pixels times sqrt(weight), through fit_model::project_point (projection.h's formula).
struct PointResidual {
  Eigen::Vector2d observed;   // pixels, x right, y down
  double sqrt_weight = 1;
  schema::Camera camera;      // model and principal point (the focal is a parameter)

  // Parameter blocks:
  //   rotation     angle-axis (3; radians, axis * angle), template -> camera
  //   translation  (3; template units)
  //   scale        (1)
  //   focal        (1; pixels)
  //   point        the vertex in template space (3; template units): base + deltas * weights
  template <class T>
  bool operator()(const T* rotation, const T* translation, const T* scale, const T* focal, const T* point, T* residual) const {
    T pixel[2];
    fit_model::project_point(rotation, translation, scale[0], focal[0], point, camera, pixel);
    residual[0] = (pixel[0] - observed.x()) * sqrt_weight;
    residual[1] = (pixel[1] - observed.y()) * sqrt_weight;
    return true;
  }
};

// The cost of one point over the fit's parameter blocks (rotation 3, translation 3, scale 1,
// focal 1, and the K weights when K > 0). It forms the vertex x = base + D w, differentiates
// PointResidual automatically with respect to the pose, the focal and x (a fixed 11-dimensional
// derivative), and gets the weights' Jacobian by the chain rule, dr/dw = (dr/dx) D, since x is
// linear in w: the cost of a derivative does not grow with the number of shapes.
class PointCost final : public ceres::CostFunction {
 public:
  PointCost(const PointResidual& residual, const Eigen::Vector3d& base, const Eigen::Matrix<double, 3, Eigen::Dynamic>& deltas)
      : base_(base), deltas_(deltas), inner_(new PointResidual(residual)) {
    *mutable_parameter_block_sizes() = {3, 3, 1, 1};
    if (deltas_.cols() > 0) mutable_parameter_block_sizes()->push_back(static_cast<int>(deltas_.cols()));
    set_num_residuals(2);
  }

  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Index k = deltas_.cols();
    Eigen::Vector3d x = base_;
    if (k > 0) x += deltas_ * Eigen::Map<const Eigen::VectorXd>(p[4], k);
    const double* inner_p[5] = {p[0], p[1], p[2], p[3], x.data()};
    if (jacobians == nullptr) return inner_.Evaluate(inner_p, residuals, nullptr);
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jx;
    const bool want_w = k > 0 && jacobians[4] != nullptr;
    double* inner_j[5] = {jacobians[0], jacobians[1], jacobians[2], jacobians[3], want_w ? jx.data() : nullptr};
    if (!inner_.Evaluate(inner_p, residuals, inner_j)) return false;
    if (want_w) Eigen::Map<Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[4], 2, k) = jx * deltas_;
    return true;
  }

 private:
  Eigen::Vector3d base_;                              // the vertex in the held shape
  Eigen::Matrix<double, 3, Eigen::Dynamic> deltas_;   // its delta per solved shape (3 x K)
  ceres::AutoDiffCostFunction<PointResidual, 2, 3, 3, 1, 1, 3> inner_;
};

// The Gaussian prior on the weights: K values strength * (b_k - mean_k), pixels.
struct WeightPriorResidual {
  Eigen::VectorXd mean;   // K prior means
  double strength = 0;    // pixels per unit weight

  // Parameter block: p[0] weights of the solved shapes (K).
  template <class T>
  bool operator()(T const* const* p, T* residual) const {
    for (Eigen::Index k = 0; k < mean.size(); ++k) residual[k] = (p[0][k] - mean(k)) * strength;
    return true;
  }
};

struct SolvedShape {
  std::string name;
  Eigen::MatrixX3d delta;   // N x 3 (a combination: its parts' deltas, combined)
  WeightBounds bounds;
  double mean = 0;
  double start = 0;
};

// The shapes solved for, in manifest order, with their deltas, bounds, prior means and starts.
Result<std::vector<SolvedShape>> select_shapes(const FaceTemplate& t, const FitOptions& o) {
  const schema::TemplateManifest& m = t.manifest;
  std::set<std::string> chosen;
  for (std::size_t i = 0; i < o.shapes.size(); ++i) {
    if (!m.find_blendshape(o.shapes[i])) {
      return invalid("options.shapes[" + std::to_string(i) + "]", "template \"" + m.id + "\" has no blendshape \"" + o.shapes[i] + "\"");
    }
    chosen.insert(o.shapes[i]);
  }
  for (const schema::BlendshapeInfo& b : m.blendshapes) {
    if (std::find(o.groups.begin(), o.groups.end(), b.group) != o.groups.end()) chosen.insert(b.name);
  }
  for (const auto& [name, w] : o.initial_weights) {
    if (!m.find_blendshape(name)) return invalid("options.initial_weights." + name, "template \"" + m.id + "\" has no blendshape of that name");
    if (!std::isfinite(w)) return invalid("options.initial_weights." + name, "not finite");
  }
  for (const auto& [name, b] : o.bounds) {
    if (!chosen.count(name)) return invalid("options.bounds." + name, "not a shape solved for");
  }
  for (const auto& [name, mu] : o.prior.mean) {
    if (!chosen.count(name)) return invalid("options.prior.mean." + name, "not a shape solved for");
  }
  std::vector<SolvedShape> out;
  for (const schema::BlendshapeInfo& b : m.blendshapes) {
    if (!chosen.count(b.name)) continue;
    SolvedShape s;
    s.name = b.name;
    s.delta = Eigen::MatrixX3d::Zero(t.vertex_count(), 3);
    if (b.combination.empty()) {
      s.delta = t.find_morph(b.name)->deltas;   // validate(t): every non-combination shape has one
    } else {
      for (const auto& [part, c] : b.combination) {
        if (chosen.count(part)) {
          return invalid("options.shapes", "\"" + b.name + "\" is a combination of \"" + part +
                                               "\", which is also solved for: the two are not separable");
        }
        s.delta += c * t.find_morph(part)->deltas;
      }
    }
    s.bounds = default_bounds(b.group);
    if (auto it = o.bounds.find(b.name); it != o.bounds.end()) s.bounds = it->second;
    if (auto it = o.prior.mean.find(b.name); it != o.prior.mean.end()) s.mean = it->second;
    if (auto it = o.initial_weights.find(b.name); it != o.initial_weights.end()) s.start = it->second;
    if (o.bounded) s.start = std::clamp(s.start, s.bounds.lower, s.bounds.upper);
    out.push_back(std::move(s));
  }
  return out;
}

Status validate_points(const std::vector<SparsePoint>& points, int vertex_count) {
  if (points.empty()) return invalid("points", "no points");
  for (std::size_t j = 0; j < points.size(); ++j) {
    const SparsePoint& p = points[j];
    const std::string f = "points[" + std::to_string(j) + "]";
    if (p.vertex < 0 || p.vertex >= vertex_count) {
      return invalid(f + ".vertex", "vertex " + std::to_string(p.vertex) + " out of range 0.." + std::to_string(vertex_count - 1));
    }
    if (!p.pixel.allFinite()) return invalid(f + ".pixel", "not finite (" + std::to_string(p.pixel.x()) + ", " + std::to_string(p.pixel.y()) + ")");
    if (!finite_positive(p.weight)) return invalid(f + ".weight", "expected a finite value > 0, found " + std::to_string(p.weight));
  }
  return Ok{};
}

Status validate_pose(const schema::Pose& pose) {
  if (!pose.rotation.coeffs().allFinite() || !(pose.rotation.norm() > 0)) return invalid("options.initial_pose.rotation", "expected a finite, non-zero quaternion");
  if (!pose.translation.allFinite()) return invalid("options.initial_pose.translation", "not finite");
  if (!finite_positive(pose.scale)) return invalid("options.initial_pose.scale", "expected a finite value > 0");
  return Ok{};
}

// Per-point pixels of `shape` under a pose and camera, and the RMS distance to the observations.
struct Evaluation {
  Eigen::MatrixX2d projected;
  Eigen::VectorXd residuals;
  double rms = 0;
  int behind = 0;
};

Evaluation evaluate(const Eigen::MatrixX3d& shape, const std::vector<SparsePoint>& points, const schema::Pose& pose,
                    const schema::Camera& camera) {
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixX3d x(n, 3);
  for (Eigen::Index j = 0; j < n; ++j) x.row(j) = shape.row(points[static_cast<std::size_t>(j)].vertex);
  const Projection proj = project(x, pose, camera);
  Evaluation e;
  e.projected = proj.pixels;
  e.residuals.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    e.residuals(j) = (proj.pixels.row(j) - points[static_cast<std::size_t>(j)].pixel.transpose()).norm();
    if (!proj.in_front[static_cast<std::size_t>(j)]) ++e.behind;
  }
  e.rms = std::sqrt(e.residuals.squaredNorm() / static_cast<double>(n));
  return e;
}

Eigen::MatrixX3d shape_at(const Eigen::MatrixX3d& base, const std::vector<SolvedShape>& shapes, const std::vector<double>& w) {
  Eigen::MatrixX3d v = base;
  for (std::size_t k = 0; k < shapes.size(); ++k) v += w[k] * shapes[k].delta;
  return v;
}

}  // namespace

WeightBounds default_bounds(schema::BlendshapeGroup g) {
  switch (g) {
    case schema::BlendshapeGroup::kExpression: return {0.0, 1.0};
    case schema::BlendshapeGroup::kAnthropometric: return {-1.0, 1.0};
    case schema::BlendshapeGroup::kFap: return {-1.0, 1.0};
    case schema::BlendshapeGroup::kCaricature: return {0.0, 1.0};
  }
  return {0.0, 1.0};
}

Status validate(const FitOptions& o) {
  if (o.max_iterations < 0) return invalid("options.max_iterations", "expected >= 0, found " + std::to_string(o.max_iterations));
  if (!finite_positive(o.function_tolerance)) return invalid("options.function_tolerance", "expected a finite value > 0");
  if (!finite_positive(o.parameter_tolerance)) return invalid("options.parameter_tolerance", "expected a finite value > 0");
  if (!finite_positive(o.gradient_tolerance)) return invalid("options.gradient_tolerance", "expected a finite value > 0");
  if (!(std::isfinite(o.prior.strength_px) && o.prior.strength_px >= 0)) {
    return invalid("options.prior.strength_px", "expected a finite value >= 0, found " + std::to_string(o.prior.strength_px));
  }
  for (const auto& [name, mu] : o.prior.mean) {
    if (!std::isfinite(mu)) return invalid("options.prior.mean." + name, "not finite");
  }
  if (o.loss != RobustLoss::kNone && !finite_positive(o.loss_scale_px)) {
    return invalid("options.loss_scale_px", "expected a finite value > 0, found " + std::to_string(o.loss_scale_px));
  }
  for (const auto& [name, b] : o.bounds) {
    if (!std::isfinite(b.lower) || !std::isfinite(b.upper) || b.lower > b.upper) {
      return invalid("options.bounds." + name, "expected finite lower <= upper, found [" + std::to_string(b.lower) + ", " + std::to_string(b.upper) + "]");
    }
  }
  if (o.initial_pose) return validate_pose(*o.initial_pose);
  return Ok{};
}

std::string FitResult::report() const {
  std::ostringstream s;
  s.precision(4);
  s << "fit_sparse: " << (converged ? "converged" : "not converged") << " after " << iterations << " iterations; RMS "
    << rms_px << " px (start " << initial_rms_px << " px) over " << residuals_px.size() << " points; " << solved.size()
    << " shapes; " << (camera.model == schema::CameraModel::kPinhole ? "pinhole" : "weak perspective") << " f "
    << camera.focal_px << " px";
  if (behind_camera > 0) s << "; " << behind_camera << " points behind the camera";
  s << "; " << termination;
  return s.str();
}

Result<FitResult> fit_sparse(const FaceTemplate& t, const std::vector<SparsePoint>& points, const schema::Camera& camera,
                             const FitOptions& options) {
  // --- Validation: nothing below reaches Ceres unchecked.
  if (Status s = validate(t); !s) return s.error();
  if (Status s = validate(options); !s) return s.error();
  if (Status s = validate_points(points, t.vertex_count()); !s) return s.error();
  if (!finite_positive(camera.focal_px)) return invalid("camera.focal_px", "expected a finite value > 0, found " + std::to_string(camera.focal_px));
  if (!camera.principal_px.allFinite()) return invalid("camera.principal_px", "not finite");
  const bool pinhole = camera.model == schema::CameraModel::kPinhole;
  if (options.solve_focal && !pinhole) {
    return invalid("options.solve_focal", "a weak-perspective focal length is not separable from the scale");
  }
  auto selected = select_shapes(t, options);
  if (!selected) return selected.error();
  const std::vector<SolvedShape>& shapes = *selected;
  const int k_count = static_cast<int>(shapes.size());
  const int unknowns = 6 + k_count + (options.solve_focal ? 1 : 0);
  if (2 * static_cast<int>(points.size()) < unknowns) {
    return invalid("points", std::to_string(points.size()) + " points give " + std::to_string(2 * points.size()) + " residuals, fewer than the " +
                                 std::to_string(unknowns) + " unknowns (6 pose, " + std::to_string(k_count) + " weights" +
                                 (options.solve_focal ? ", focal" : "") + ")");
  }
  Weights held = options.initial_weights;
  for (const SolvedShape& s : shapes) held.erase(s.name);
  auto base_shape = evaluate_shape(t, held);
  if (!base_shape) return base_shape.error().with_source("fit_sparse");
  const Eigen::MatrixX3d& base = *base_shape;

  // --- The start.
  std::vector<double> w(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k) w[k] = shapes[k].start;
  schema::Pose start;
  if (options.initial_pose) {
    start = *options.initial_pose;
    start.rotation.normalize();
  } else {
    auto estimate = estimate_initial_pose(shape_at(base, shapes, w), points, camera, 1.0);
    if (!estimate) return estimate.error().with_source("fit_sparse");
    start = *estimate;
  }
  const Eigen::AngleAxisd aa0(start.rotation);
  Eigen::Vector3d aa_start = aa0.angle() * aa0.axis();
  if (!aa_start.allFinite()) aa_start.setZero();
  double rotation[3] = {aa_start.x(), aa_start.y(), aa_start.z()};
  double translation[3] = {start.translation.x(), start.translation.y(), start.translation.z()};
  double scale = start.scale, focal = camera.focal_px;

  // --- The problem. Problem owns the cost functions, the (shared) loss and the manifold.
  ceres::Problem problem;
  ceres::LossFunction* loss = nullptr;
  if (options.loss == RobustLoss::kHuber) loss = new ceres::HuberLoss(options.loss_scale_px);
  if (options.loss == RobustLoss::kCauchy) loss = new ceres::CauchyLoss(options.loss_scale_px);
  std::vector<double*> blocks = {rotation, translation, &scale, &focal};
  if (k_count > 0) blocks.push_back(w.data());
  for (const SparsePoint& p : points) {
    Eigen::Matrix<double, 3, Eigen::Dynamic> deltas(3, k_count);
    for (int k = 0; k < k_count; ++k) deltas.col(k) = shapes[static_cast<std::size_t>(k)].delta.row(p.vertex).transpose();
    const PointResidual residual{p.pixel, std::sqrt(p.weight), camera};
    problem.AddResidualBlock(new PointCost(residual, base.row(p.vertex).transpose(), deltas), loss, blocks);
  }
  if (k_count > 0 && options.prior.enabled && options.prior.strength_px > 0) {
    auto functor = std::make_unique<WeightPriorResidual>();
    functor->mean.resize(k_count);
    for (int k = 0; k < k_count; ++k) functor->mean(k) = shapes[static_cast<std::size_t>(k)].mean;
    functor->strength = options.prior.strength_px;
    auto* cost = new ceres::DynamicAutoDiffCostFunction<WeightPriorResidual, 4>(functor.release());
    cost->AddParameterBlock(k_count);
    cost->SetNumResiduals(k_count);
    problem.AddResidualBlock(cost, nullptr, w.data());
  }
  if (pinhole) {
    problem.SetParameterBlockConstant(&scale);   // not observable with the depth free
  } else {
    problem.SetManifold(translation, new ceres::SubsetManifold(3, {2}));   // t.z changes nothing
    problem.SetParameterLowerBound(&scale, 0, 1e-6 * scale);
  }
  if (options.solve_focal) {
    problem.SetParameterLowerBound(&focal, 0, 1e-3 * focal);
  } else {
    problem.SetParameterBlockConstant(&focal);
  }
  if (options.bounded) {
    for (int k = 0; k < k_count; ++k) {
      problem.SetParameterLowerBound(w.data(), k, shapes[static_cast<std::size_t>(k)].bounds.lower);
      problem.SetParameterUpperBound(w.data(), k, shapes[static_cast<std::size_t>(k)].bounds.upper);
    }
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  if (std::string why; !so.IsValid(&why)) return invalid("options", why);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return invalid("", "the solver failed: " + summary.message);

  // --- The result, measured with projection.h itself.
  FitResult r;
  const Eigen::Vector3d aa = Eigen::Map<const Eigen::Vector3d>(rotation);
  const double angle = aa.norm();
  r.pose.rotation = angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa / angle)) : Eigen::Quaterniond::Identity();
  r.pose.rotation.normalize();
  r.pose.translation = Eigen::Map<const Eigen::Vector3d>(translation);
  r.pose.scale = scale;
  r.camera = camera;
  r.camera.focal_px = focal;
  r.weights = held;
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    r.weights[shapes[k].name] = w[k];
    r.solved.push_back(shapes[k].name);
  }
  r.initial_pose = start;
  std::vector<double> w0(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k) w0[k] = shapes[k].start;
  const Evaluation before = evaluate(shape_at(base, shapes, w0), points, start, camera);
  const Evaluation after = evaluate(shape_at(base, shapes, w), points, r.pose, r.camera);
  r.projected = after.projected;
  r.residuals_px = after.residuals;
  r.rms_px = after.rms;
  r.initial_rms_px = before.rms;
  r.behind_camera = after.behind;
  r.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  return r;
}

}  // namespace avateer::face
