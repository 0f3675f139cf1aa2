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
#include "fit_sparse_cost.h"

namespace avateer::face {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "fit_sparse", field, what); }

bool finite_positive(double v) { return std::isfinite(v) && v > 0; }

// Solves of FitOptions::hold_bound_weights: on real faces the held set settles after one or two.
constexpr int kHoldRounds = 4;

// The cost of every point at once (no robust loss): one block of 2P residuals over the fit's
// parameter blocks (rotation 3, translation 3, scale 1, focal 1, and the K weights when K > 0),
// with fit_cost's analytic derivatives, so that the rotation is formed once per evaluation.
class AllPointsCost final : public ceres::CostFunction {
 public:
  explicit AllPointsCost(const fit_cost::Points* points) : points_(points) {
    *mutable_parameter_block_sizes() = {3, 3, 1, 1};
    if (points_->shapes() > 0) mutable_parameter_block_sizes()->push_back(static_cast<int>(points_->shapes()));
    set_num_residuals(static_cast<int>(2 * points_->size()));
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    fit_cost::evaluate(*points_, 0, points_->size(), p, residuals, jacobians);
    return true;
  }

 private:
  const fit_cost::Points* points_;  // owned by fit_sparse's frame, outlives the problem
};

// The cost of one point (with a robust loss, which applies to each point's squared error).
class OnePointCost final : public ceres::CostFunction {
 public:
  OnePointCost(const fit_cost::Points* points, Eigen::Index j) : points_(points), j_(j) {
    *mutable_parameter_block_sizes() = {3, 3, 1, 1};
    if (points_->shapes() > 0) mutable_parameter_block_sizes()->push_back(static_cast<int>(points_->shapes()));
    set_num_residuals(2);
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    fit_cost::evaluate(*points_, j_, 1, p, residuals, jacobians);
    return true;
  }

 private:
  const fit_cost::Points* points_;
  Eigen::Index j_;
};

// The Gaussian prior on the weights: K values strength_k * (b_k - mean_k), pixels. Linear, so its
// Jacobian is the constant diagonal of the strengths.
class WeightPriorCost final : public ceres::CostFunction {
 public:
  WeightPriorCost(Eigen::VectorXd mean, Eigen::VectorXd strength) : mean_(std::move(mean)), strength_(std::move(strength)) {
    mutable_parameter_block_sizes()->push_back(static_cast<int>(mean_.size()));
    set_num_residuals(static_cast<int>(mean_.size()));
  }

  // Parameter block: p[0] weights of the solved shapes (K).
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Index k = mean_.size();
    Eigen::Map<Eigen::VectorXd>(residuals, k) = (Eigen::Map<const Eigen::VectorXd>(p[0], k) - mean_).cwiseProduct(strength_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jacobians[0], k, k);
      j.setZero();
      j.diagonal() = strength_;
    }
    return true;
  }

 private:
  Eigen::VectorXd mean_;      // K prior means
  Eigen::VectorXd strength_;  // K strengths, pixels per unit weight
};

struct SolvedShape {
  std::string name;
  Eigen::MatrixX3d delta;  // P x 3: the delta at each point's vertex (a combination: its parts', combined)
  WeightBounds bounds;
  double mean = 0;
  double strength = 0;  // prior strength, pixels per unit weight
  double start = 0;
};

// Morph `name`'s deltas at `vertices` (P x 3), checked: the morph exists, has one row per template
// vertex, and is finite there. These are the only template values the fit reads, besides the neutral.
Result<Eigen::MatrixX3d> morph_at(const FaceTemplate& t, const std::string& name, const std::vector<int>& vertices) {
  const Morph* m = t.find_morph(name);
  if (!m) return invalid("template.morphs", "template \"" + t.manifest.id + "\" has no morph target \"" + name + "\"");
  if (m->deltas.rows() != t.vertex_count()) {
    return invalid("template.morphs." + name,
                   "expected " + std::to_string(t.vertex_count()) + " x 3 deltas, found " + std::to_string(m->deltas.rows()) + " rows");
  }
  Eigen::MatrixX3d d(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t j = 0; j < vertices.size(); ++j) d.row(static_cast<Eigen::Index>(j)) = m->deltas.row(vertices[j]);
  if (!d.allFinite()) return invalid("template.morphs." + name, "non-finite delta at an observed vertex");
  return d;
}

// The shapes solved for, in manifest order, with their deltas at `vertices`, bounds, prior means,
// strengths and starts.
Result<std::vector<SolvedShape>> select_shapes(const FaceTemplate& t, const FitOptions& o, const std::vector<int>& vertices) {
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
    if (b.combination.empty()) {
      auto d = morph_at(t, b.name, vertices);
      if (!d) return d.error();
      s.delta = std::move(d).value();
    } else {
      s.delta = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(vertices.size()), 3);
      for (const auto& [part, c] : b.combination) {
        if (chosen.count(part)) {
          return invalid("options.shapes",
                         "\"" + b.name + "\" is a combination of \"" + part + "\", which is also solved for: the two are not separable");
        }
        auto d = morph_at(t, part, vertices);
        if (!d) return d.error();
        s.delta += c * *d;
      }
    }
    s.bounds = default_bounds(b.group);
    if (auto it = o.bounds.find(b.name); it != o.bounds.end()) s.bounds = it->second;
    if (auto it = o.prior.mean.find(b.name); it != o.prior.mean.end()) s.mean = it->second;
    s.strength = o.prior.strength_px;
    if (auto it = o.prior.group_strength_px.find(b.group); it != o.prior.group_strength_px.end()) s.strength = it->second;
    if (auto it = o.initial_weights.find(b.name); it != o.initial_weights.end()) s.start = it->second;
    if (o.bounded) s.start = std::clamp(s.start, s.bounds.lower, s.bounds.upper);
    out.push_back(std::move(s));
  }
  return out;
}

// The held shape (neutral + held weights, combinations expanded) at `vertices`, P x 3.
Result<Eigen::MatrixX3d> held_shape_at(const FaceTemplate& t, const Weights& held, const std::vector<int>& vertices) {
  Eigen::MatrixX3d x(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t j = 0; j < vertices.size(); ++j) x.row(static_cast<Eigen::Index>(j)) = t.neutral.row(vertices[j]);
  if (!x.allFinite()) return invalid("template.neutral", "non-finite vertex at an observed vertex");
  auto expanded = expand_weights(t, held);
  if (!expanded) return expanded.error().with_source("fit_sparse");
  for (const auto& [name, w] : *expanded) {
    if (w == 0) continue;
    auto d = morph_at(t, name, vertices);
    if (!d) return d.error();
    x += w * *d;
  }
  return x;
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
  if (!pose.rotation.coeffs().allFinite() || !(pose.rotation.norm() > 0))
    return invalid("options.initial_pose.rotation", "expected a finite, non-zero quaternion");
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

// `x` holds each point's vertex (P x 3, row j for point j).
Evaluation evaluate(const Eigen::MatrixX3d& x, const std::vector<SparsePoint>& points, const schema::Pose& pose, const schema::Camera& camera) {
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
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
  for (const auto& [group, strength] : o.prior.group_strength_px) {
    if (!(std::isfinite(strength) && strength >= 0)) {
      return invalid("options.prior.group_strength_px." + std::string(schema::to_string(group)),
                     "expected a finite value >= 0, found " + std::to_string(strength));
    }
  }
  for (const auto& [name, mu] : o.prior.mean) {
    if (!std::isfinite(mu)) return invalid("options.prior.mean." + name, "not finite");
  }
  if (o.loss != RobustLoss::kNone && !finite_positive(o.loss_scale_px)) {
    return invalid("options.loss_scale_px", "expected a finite value > 0, found " + std::to_string(o.loss_scale_px));
  }
  for (const auto& [name, b] : o.bounds) {
    if (!std::isfinite(b.lower) || !std::isfinite(b.upper) || b.lower > b.upper) {
      return invalid("options.bounds." + name,
                     "expected finite lower <= upper, found [" + std::to_string(b.lower) + ", " + std::to_string(b.upper) + "]");
    }
  }
  if (o.initial_pose) return validate_pose(*o.initial_pose);
  return Ok{};
}

std::string FitResult::report() const {
  std::ostringstream s;
  s.precision(4);
  s << "fit_sparse: " << (converged ? "converged" : "not converged") << " after " << iterations << " iterations; RMS " << rms_px << " px (start "
    << initial_rms_px << " px) over " << residuals_px.size() << " points; " << solved.size() << " shapes; "
    << (camera.model == schema::CameraModel::kPinhole ? "pinhole" : "weak perspective") << " f " << camera.focal_px << " px";
  if (behind_camera > 0) s << "; " << behind_camera << " points behind the camera";
  s << "; " << termination;
  return s.str();
}

Result<FitResult> fit_sparse(const FaceTemplate& t, const std::vector<SparsePoint>& points, const schema::Camera& camera, const FitOptions& options) {
  // --- Validation: nothing below reaches Ceres unchecked. Of the template, what the fit reads is
  // checked (the neutral and the morphs it uses, at the observed vertices), not all of validate(t).
  if (Status s = validate(options); !s) return s.error();
  if (t.neutral.cols() != 3 || t.manifest.vertex_count != t.vertex_count()) {
    return invalid("template.neutral", "expected " + std::to_string(t.manifest.vertex_count) + " x 3 vertices (the manifest's count), found " +
                                           std::to_string(t.neutral.rows()) + " x " + std::to_string(t.neutral.cols()));
  }
  if (Status s = validate_points(points, t.vertex_count()); !s) return s.error();
  if (!finite_positive(camera.focal_px)) return invalid("camera.focal_px", "expected a finite value > 0, found " + std::to_string(camera.focal_px));
  if (!camera.principal_px.allFinite()) return invalid("camera.principal_px", "not finite");
  const bool pinhole = camera.model == schema::CameraModel::kPinhole;
  if (options.solve_focal && !pinhole) {
    return invalid("options.solve_focal", "a weak-perspective focal length is not separable from the scale");
  }
  std::vector<int> vertices(points.size());
  std::vector<SparsePoint> local = points;  // the same points, vertex j = point j of the P x 3 arrays below
  for (std::size_t j = 0; j < points.size(); ++j) {
    vertices[j] = points[j].vertex;
    local[j].vertex = static_cast<int>(j);
  }
  auto selected = select_shapes(t, options, vertices);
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
  auto base_shape = held_shape_at(t, held, vertices);
  if (!base_shape) return base_shape.error();
  const Eigen::MatrixX3d& base = *base_shape;  // P x 3

  // --- The start.
  std::vector<double> w(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k) w[k] = shapes[k].start;
  schema::Pose start;
  if (options.initial_pose) {
    start = *options.initial_pose;
    start.rotation.normalize();
  } else {
    auto estimate = estimate_initial_pose(shape_at(base, shapes, w), local, camera, 1.0);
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
  const Eigen::Index n_points = static_cast<Eigen::Index>(points.size());
  fit_cost::Points data;
  data.base = base.transpose();
  data.deltas.resize(3 * n_points, k_count);
  for (int k = 0; k < k_count; ++k) {
    data.deltas.col(k) = shapes[static_cast<std::size_t>(k)].delta.transpose().reshaped();  // x0 y0 z0 x1 ...
  }
  data.observed.resize(2, n_points);
  data.sqrt_weight.resize(n_points);
  for (Eigen::Index j = 0; j < n_points; ++j) {
    data.observed.col(j) = points[static_cast<std::size_t>(j)].pixel;
    data.sqrt_weight(j) = std::sqrt(points[static_cast<std::size_t>(j)].weight);
  }
  data.camera = camera;
  if (loss == nullptr) {
    problem.AddResidualBlock(new AllPointsCost(&data), nullptr, blocks);
  } else {
    for (Eigen::Index j = 0; j < n_points; ++j) problem.AddResidualBlock(new OnePointCost(&data, j), loss, blocks);
  }
  if (k_count > 0 && options.prior.enabled) {
    Eigen::VectorXd mean(k_count), strength(k_count);
    for (int k = 0; k < k_count; ++k) {
      mean(k) = shapes[static_cast<std::size_t>(k)].mean;
      strength(k) = shapes[static_cast<std::size_t>(k)].strength;
    }
    if (strength.maxCoeff() > 0) problem.AddResidualBlock(new WeightPriorCost(mean, strength), nullptr, w.data());
  }
  if (pinhole) {
    problem.SetParameterBlockConstant(&scale);  // not observable with the depth free
  } else {
    problem.SetManifold(translation, new ceres::SubsetManifold(3, {2}));  // t.z changes nothing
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
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  so.max_num_iterations = options.max_iterations;
  if (std::string why; !so.IsValid(&why)) return invalid("options", why);

  // --- The solve. Bounded Levenberg-Marquardt projects each step onto the box, which crawls while
  // weights sit on a bound that the points push against (an expression held at 0 that they would
  // take below): each step is computed as if they could move, then clipped. With
  // options.hold_bound_weights, the weights on a bound that the cost's gradient pushes outward
  // are held there (a SubsetManifold) and the others solved; then the gradient at the result
  // decides again (the KKT conditions: a held weight is released when moving it inward would lower
  // the cost; a free weight that ended on a bound pushed outward is held), until the held set no
  // longer changes, in at most kHoldRounds solves sharing max_iterations.
  ceres::Solver::Summary summary;
  summary.termination_type = ceres::NO_CONVERGENCE;
  summary.message = "no iterations requested";
  double initial_cost = -1;
  int iterations = 0;
  std::vector<bool> held_on_bound(static_cast<std::size_t>(k_count), false);
  const auto on_bound = [&](int k, double b) { return std::abs(w[static_cast<std::size_t>(k)] - b) <= 1e-12 * std::max(1.0, std::abs(b)); };
  // The cost's gradient with respect to the weights (K), with every weight free.
  const auto weight_gradient = [&]() {
    problem.SetManifold(w.data(), nullptr);
    problem.SetParameterBlockVariable(w.data());
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks = {w.data()};
    std::vector<double> g;
    double cost = 0;
    problem.Evaluate(eo, &cost, nullptr, &g, nullptr);
    return g;
  };
  // Sets held_on_bound from the gradient; true when it changed.
  const auto update_held = [&]() {
    const std::vector<double> g = weight_gradient();
    bool changed = false;
    for (int k = 0; k < k_count; ++k) {
      const WeightBounds& b = shapes[static_cast<std::size_t>(k)].bounds;
      const double gk = g[static_cast<std::size_t>(k)];
      const bool hold = (on_bound(k, b.lower) && gk > 0) || (on_bound(k, b.upper) && gk < 0);
      changed = changed || hold != held_on_bound[static_cast<std::size_t>(k)];
      held_on_bound[static_cast<std::size_t>(k)] = hold;
    }
    return changed;
  };
  const bool hold = options.hold_bound_weights && options.bounded && k_count > 0;
  if (hold) update_held();
  for (int round = 0; round < (hold ? kHoldRounds : 1) && iterations < options.max_iterations; ++round) {
    if (hold) {
      std::vector<int> held_k;
      for (int k = 0; k < k_count; ++k) {
        if (held_on_bound[static_cast<std::size_t>(k)]) held_k.push_back(k);
      }
      if (static_cast<int>(held_k.size()) == k_count) {
        problem.SetParameterBlockConstant(w.data());
      } else if (!held_k.empty()) {
        problem.SetManifold(w.data(), new ceres::SubsetManifold(k_count, held_k));
      }
    }
    so.max_num_iterations = options.max_iterations - iterations;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable()) return invalid("", "the solver failed: " + summary.message);
    if (initial_cost < 0) initial_cost = summary.initial_cost;
    iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
    if (!hold || !update_held()) break;
    summary.termination_type = ceres::NO_CONVERGENCE;  // the held set changed: not a solution yet
    summary.message += " (then the weights held on their bounds changed, after " + std::to_string(round + 1) + " solves)";
  }
  if (initial_cost < 0) {  // no solve: the start
    double cost = 0;
    problem.Evaluate(ceres::Problem::EvaluateOptions{}, &cost, nullptr, nullptr, nullptr);
    initial_cost = summary.final_cost = cost;
  }
  summary.initial_cost = initial_cost;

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
  r.iterations = iterations;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  return r;
}

}  // namespace avateer::face
