// fit_annotation (fit_annotation.h): staged fit_sparse, then the thin-plate-spline landing.
#include "avateer/blendshapes/fit_annotation.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "avateer/blendshapes/posing.h"
#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "fit_annotation", field, what); }

// The thin-plate spline kernel U(r) = r^2 log r (0 at r = 0), of the squared distance.
double tps_kernel(double r2) { return r2 > 0 ? 0.5 * r2 * std::log(r2) : 0.0; }

// A 2D -> 2D thin-plate spline through (centres_j -> values_j), coordinates divided by `unit`.
struct Spline {
  Eigen::MatrixX2d centres;       // K x 2, in units
  Eigen::MatrixX2d w;             // K x 2 kernel weights
  Eigen::Matrix<double, 3, 2> a;  // affine part: [1 x y] a
  double unit = 1;

  // The spline at each row of p_px (N x 2 pixels), and each row's squared distance to its nearest
  // centre (pixels^2, into nearest2_px). One centre at a time over all rows, so that the kernel's
  // logarithm runs vectorised over an N-array (U = r2 log(max(r2, DBL_MIN)) / 2 is exactly 0 at
  // r2 = 0) and nothing of N x K size is allocated.
  Eigen::MatrixX2d operator()(const Eigen::MatrixX2d& p_px, Eigen::VectorXd& nearest2_px) const {
    const Eigen::Index n = p_px.rows();
    const Eigen::ArrayXd x = p_px.col(0).array() / unit, y = p_px.col(1).array() / unit;
    Eigen::ArrayXd r2(n), u(n), nearest = Eigen::ArrayXd::Constant(n, std::numeric_limits<double>::infinity());
    Eigen::ArrayXd vx = a(0, 0) + x * a(1, 0) + y * a(2, 0), vy = a(0, 1) + x * a(1, 1) + y * a(2, 1);
    for (Eigen::Index j = 0; j < centres.rows(); ++j) {
      r2 = (x - centres(j, 0)).square() + (y - centres(j, 1)).square();
      nearest = nearest.min(r2);
      u = 0.5 * r2 * r2.max(std::numeric_limits<double>::min()).log();
      vx += u * w(j, 0);
      vy += u * w(j, 1);
    }
    nearest2_px = nearest.matrix() * (unit * unit);
    Eigen::MatrixX2d v(n, 2);
    v.col(0) = vx.matrix();
    v.col(1) = vy.matrix();
    return v;
  }
};

Result<Spline> fit_spline(const Eigen::MatrixX2d& centres_px, const Eigen::MatrixX2d& values, double unit, double smoothing_px2) {
  const Eigen::Index k = centres_px.rows();
  if (k < 3) return invalid("points", "the landing spline needs at least 3 distinct points, found " + std::to_string(k));
  Spline s;
  s.unit = unit;
  s.centres = centres_px / unit;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(k + 3, k + 3);
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) m(i, j) = tps_kernel((s.centres.row(i) - s.centres.row(j)).squaredNorm());
    m(i, i) += smoothing_px2 / (unit * unit);
    m(i, k) = 1;
    m(i, k + 1) = s.centres(i, 0);
    m(i, k + 2) = s.centres(i, 1);
    m(k, i) = 1;
    m(k + 1, i) = s.centres(i, 0);
    m(k + 2, i) = s.centres(i, 1);
  }
  Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(k + 3, 2);
  rhs.topRows(k) = values;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
  if (lu.rank() < k + 3) return invalid("points", "the landing spline is singular: the points lie on one line");
  const Eigen::MatrixX2d x = lu.solve(rhs);
  s.w = x.topRows(k);
  s.a = x.bottomRows(3);
  return s;
}

// The face's size in the image: the RMS distance of the points from their centroid, pixels.
double face_size_px(const std::vector<SparsePoint>& points) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const SparsePoint& p : points) centroid += p.pixel;
  centroid /= static_cast<double>(points.size());
  double sum = 0;
  for (const SparsePoint& p : points) sum += (p.pixel - centroid).squaredNorm();
  return std::sqrt(sum / static_cast<double>(points.size()));
}

FitOptions stage_options(const FitAnnotationOptions& o, double face_px) {
  FitOptions f;
  f.prior.group_strength_px[schema::BlendshapeGroup::kAnthropometric] = o.identity_prior * face_px;
  f.prior.group_strength_px[schema::BlendshapeGroup::kExpression] = o.expression_prior * face_px;
  f.initial_pose = o.initial_pose;
  f.initial_weights = o.initial_weights;
  f.max_iterations = o.max_iterations;
  f.function_tolerance = o.function_tolerance;
  f.parameter_tolerance = o.function_tolerance;
  f.hold_bound_weights = true;
  return f;
}

}  // namespace

Result<FittedAnnotation> fit_annotation(const FaceTemplate& t, const std::vector<SparsePoint>& points, int width, int height,
                                        const FitAnnotationOptions& options) {
  if (width < 1) return invalid("width", "expected >= 1 pixel, found " + std::to_string(width));
  if (height < 1) return invalid("height", "expected >= 1 pixel, found " + std::to_string(height));
  for (const auto& [field, value] :
       {std::pair{"options.identity_prior", options.identity_prior}, {"options.expression_prior", options.expression_prior}}) {
    if (!(value >= 0) || !std::isfinite(value)) return invalid(field, "expected a finite value >= 0, found " + std::to_string(value));
  }
  if (!(options.function_tolerance > 0) || !std::isfinite(options.function_tolerance)) {
    return invalid("options.function_tolerance", "expected a finite value > 0");
  }
  if (!(options.falloff > 0) || !std::isfinite(options.falloff)) return invalid("options.falloff", "expected a finite value > 0");
  if (!(options.spline_smoothing >= 0) || !std::isfinite(options.spline_smoothing)) {
    return invalid("options.spline_smoothing", "expected a finite value >= 0");
  }
  schema::Camera cam;
  if (options.camera) {
    cam = *options.camera;
  } else {
    cam.model = schema::CameraModel::kPinhole;
    cam.focal_px = std::max(width, height);
    cam.principal_px = {(width - 1) / 2.0, (height - 1) / 2.0};
  }

  // Step 2: the staged fit.
  FittedAnnotation out;
  if (!options.pose_stage && !options.initial_pose) return invalid("options.pose_stage", "skipping the pose stage needs options.initial_pose");
  if (options.max_iterations < 0) return invalid("options.max_iterations", "expected >= 0");
  if (points.empty()) return invalid("points", "no points");
  for (std::size_t j = 0; j < points.size(); ++j) {
    if (!points[j].pixel.allFinite()) return invalid("points[" + std::to_string(j) + "].pixel", "not finite");
  }
  // Of the template, the fit checks what it reads (fit_sparse.h); posing also reads the triangles.
  if (t.triangles.size() > 0 && (t.triangles.minCoeff() < 0 || t.triangles.maxCoeff() >= t.vertex_count())) {
    return invalid("template.triangles", "vertex index out of range 0.." + std::to_string(t.vertex_count() - 1));
  }
  out.face_px = face_size_px(points);
  FitOptions o = stage_options(options, out.face_px);
  std::vector<std::vector<schema::BlendshapeGroup>> stages;
  if (options.pose_stage || (!options.expressions && !options.anthropometric)) stages.push_back({});
  std::vector<schema::BlendshapeGroup> shapes;
  if (options.expressions) shapes.push_back(schema::BlendshapeGroup::kExpression);
  if (options.anthropometric) shapes.push_back(schema::BlendshapeGroup::kAnthropometric);
  if (!shapes.empty()) stages.push_back(shapes);
  for (const auto& groups : stages) {
    o.groups = groups;
    auto r = fit_sparse(t, points, cam, o);
    if (!r) return r.error();
    o.initial_pose = r->pose;
    o.initial_weights = r->weights;
    out.stages.push_back(std::move(r).value());
  }
  const FitResult& fit = out.stages.back();
  out.fit_rms_px = fit.rms_px;

  FaceState state;
  state.pose = fit.pose;
  state.camera = fit.camera;
  state.weights = fit.weights;

  // Step 3: the landing, one spline centre per distinct vertex (repeated vertices: mean target).
  if (options.land_points) {
    std::map<int, std::pair<Eigen::RowVector2d, int>> target;
    for (const SparsePoint& p : points) {
      auto& [sum, count] = target.try_emplace(p.vertex, Eigen::RowVector2d::Zero(), 0).first->second;
      sum += p.pixel.transpose();
      ++count;
    }
    auto shape = evaluate_shape(t, state.weights);
    if (!shape) return shape.error();
    const Eigen::MatrixX3d cam_points = to_camera(*shape, state.pose);
    const Projection projected = project(cam_points, state.camera);
    Eigen::MatrixX2d centres(static_cast<Eigen::Index>(target.size()), 2), residuals(centres.rows(), 2);
    Eigen::Index j = 0;
    for (const auto& [v, sum_count] : target) {
      centres.row(j) = projected.pixels.row(v);
      residuals.row(j) = sum_count.first / sum_count.second - projected.pixels.row(v);
      ++j;
    }
    auto spline = fit_spline(centres, residuals, std::max(width, height), options.spline_smoothing);
    if (!spline) return spline.error();
    // Beyond the points (forehead, ears) a thin-plate spline extrapolates without bound: fade it
    // with the distance to the nearest point, exp(-(d / falloff)^2), 1 at every point.
    const double falloff = options.falloff * (centres.colwise().maxCoeff() - centres.colwise().minCoeff()).norm();
    const Eigen::Matrix3d r_inv = state.pose.rotation.toRotationMatrix().transpose();
    const bool pinhole = state.camera.model == schema::CameraModel::kPinhole;
    Eigen::VectorXd nearest2;
    const Eigen::MatrixX2d landing = (*spline)(projected.pixels, nearest2);
    for (int i = 0; i < t.vertex_count(); ++i) {
      const Eigen::RowVector2d d_px = landing.row(i) * std::exp(-nearest2(i) / (falloff * falloff));
      const double depth = pinhole ? std::max(std::abs(cam_points(i, 2)), 1e-12) : 1.0;
      const Eigen::Vector3d d_cam(d_px.x() * depth / state.camera.focal_px, -d_px.y() * depth / state.camera.focal_px, 0.0);
      const Eigen::Vector3d delta = r_inv * d_cam / state.pose.scale;
      if (delta.squaredNorm() > 0) state.offsets.push_back({i, delta});
    }
  }

  // Step 4.
  auto posed = pose_face(t, state);
  if (!posed) return posed.error();
  out.face.landmarks = posed->landmarks;
  out.face.visible = posed->visible;
  out.face.pose = state.pose;
  out.face.camera = state.camera;
  out.face.weights = state.weights;
  out.face.offsets = std::move(state.offsets);
  out.face.origin = schema::AnnotationOrigin::kAutoFit;
  double sum = 0;
  for (const SparsePoint& p : points) sum += (posed->landmarks.row(p.vertex) - p.pixel.transpose()).squaredNorm();
  out.landed_rms_px = std::sqrt(sum / static_cast<double>(points.size()));
  return out;
}

}  // namespace avateer::face
