// The Ceres fit to sparse points (fit_sparse.h): its projection equals projection.h's, it recovers
// a known pose and known weights from their own projection, priors and bounds do what they say,
// and malformed input is refused naming the field.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <iostream>
#include <random>

#include "avateer/blendshapes/face_template.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

constexpr int kGridX = 11, kGridY = 13;  // 143 vertices

double gauss(double x, double y, double cx, double cy, double sx, double sy) {
  return std::exp(-0.5 * ((x - cx) * (x - cx) / (sx * sx) + (y - cy) * (y - cy) / (sy * sy)));
}

// A deterministic face-like mesh in metres: an 11 x 13 grid over x in [-0.07, 0.07], y in
// [-0.09, 0.09] on an ellipsoidal cap (4 cm deep) with a 2.5 cm nose, and six smooth, local
// blendshapes (four expressions, two anthropometric) plus one FAP combining the two AU12s.
FaceTemplate synthetic_face() {
  FaceTemplate t;
  const int n = kGridX * kGridY;
  t.manifest.id = "synthetic";
  t.manifest.mesh_file = "synthetic.glb";
  t.manifest.vertex_count = n;
  t.manifest.units = "m";
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  t.manifest.groups = {{"face", all}};
  using G = schema::BlendshapeGroup;
  t.manifest.blendshapes = {
      {"AU26", G::kExpression, {"face"}, {}},
      {"AU12_L", G::kExpression, {"face"}, {}},
      {"AU12_R", G::kExpression, {"face"}, {}},
      {"AU1", G::kExpression, {"face"}, {}},
      {"face_width", G::kAnthropometric, {"face"}, {}},
      {"nose_depth", G::kAnthropometric, {"face"}, {}},
      {"smile", G::kFap, {"face"}, {{"AU12_L", 0.5}, {"AU12_R", 0.5}}},
  };
  t.neutral.resize(n, 3);
  Eigen::MatrixX3d au26 = Eigen::MatrixX3d::Zero(n, 3), au12l = au26, au12r = au26, au1 = au26, width = au26, nose = au26;
  for (int j = 0; j < kGridY; ++j) {
    for (int i = 0; i < kGridX; ++i) {
      const int v = j * kGridX + i;
      const double x = -0.07 + 0.014 * i, y = -0.09 + 0.015 * j;
      const double cap = 0.04 * std::max(0.0, 1 - (x / 0.09) * (x / 0.09) - (y / 0.11) * (y / 0.11));
      const double g_nose = gauss(x, y, 0, 0, 0.012, 0.012);
      t.neutral.row(v) << x, y, cap + 0.025 * g_nose;
      au26.row(v) << 0, -0.015 * std::clamp((-0.03 - y) / 0.06, 0.0, 1.0), 0;
      au12l.row(v) = gauss(x, y, 0.035, -0.045, 0.015, 0.015) * Eigen::RowVector3d(0.004, 0.008, 0);
      au12r.row(v) = gauss(x, y, -0.035, -0.045, 0.015, 0.015) * Eigen::RowVector3d(-0.004, 0.008, 0);
      au1.row(v) = gauss(x, y, 0, 0.05, 0.04, 0.012) * Eigen::RowVector3d(0, 0.01, 0.002);
      width.row(v) << 0.15 * x * std::exp(-0.5 * y * y / (0.05 * 0.05)), 0, 0;
      nose.row(v) << 0, 0, 0.015 * g_nose;
    }
  }
  t.morphs = {{"AU26", au26}, {"AU12_L", au12l}, {"AU12_R", au12r}, {"AU1", au1}, {"face_width", width}, {"nose_depth", nose}};
  t.triangles.resize(2 * (kGridX - 1) * (kGridY - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < kGridY; ++j) {
    for (int i = 0; i + 1 < kGridX; ++i) {
      const int v = j * kGridX + i;
      t.triangles.row(f++) << v, v + 1, v + 1 + kGridX;
      t.triangles.row(f++) << v, v + 1 + kGridX, v + kGridX;
    }
  }
  return t;
}

const Weights kTrueWeights = {{"AU26", 0.4}, {"AU12_L", 0.6}, {"AU12_R", 0.2}, {"AU1", 0.3}, {"face_width", -0.3}, {"nose_depth", 0.5}};

schema::Pose true_pose(schema::CameraModel model) {
  schema::Pose p;
  const Eigen::Vector3d aa(0.15, 0.35, -0.1);  // 22 degrees, mostly yaw
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(aa.norm(), aa.normalized()));
  if (model == schema::CameraModel::kPinhole) {
    p.translation = {0.02, -0.015, -0.55};
  } else {
    p.translation = {0.02, -0.015, 0.0};  // the fit holds t.z at 0 (fit_sparse.h)
    p.scale = 1.1;
  }
  return p;
}

schema::Camera camera_of(schema::CameraModel model) {
  schema::Camera c;
  c.model = model;
  c.focal_px = model == schema::CameraModel::kPinhole ? 800.0 : 1500.0;  // weak: pixels per metre
  c.principal_px = {319.5, 239.5};
  return c;
}

// Every third vertex (48 points), projected with face::project from the given state.
std::vector<SparsePoint> observe(const FaceTemplate& t, const Weights& w, const schema::Pose& pose, const schema::Camera& cam) {
  const Eigen::MatrixX3d shape = evaluate_shape(t, w).value();
  const Projection p = project(shape, pose, cam);
  std::vector<SparsePoint> pts;
  for (int v = 0; v < t.vertex_count(); v += 3) pts.push_back({v, p.pixels.row(v).transpose(), 1.0});
  return pts;
}

FitOptions all_shapes(bool prior) {
  FitOptions o;
  o.groups = {schema::BlendshapeGroup::kExpression, schema::BlendshapeGroup::kAnthropometric};
  o.prior.enabled = prior;
  return o;
}

struct Errors {
  double rotation = 0, translation = 0, scale = 0, weights = 0;
  std::string worst;  // the shape with the largest weight error
};

Errors errors(const FitResult& r, const schema::Pose& pose, const Weights& w) {
  Errors e;
  e.rotation = r.pose.rotation.angularDistance(pose.rotation);
  e.translation = (r.pose.translation - pose.translation).cwiseAbs().maxCoeff();
  e.scale = std::abs(r.pose.scale - pose.scale) / pose.scale;
  for (const auto& [name, value] : w) {
    if (std::abs(r.weights.at(name) - value) > e.weights) {
      e.weights = std::abs(r.weights.at(name) - value);
      e.worst = name;
    }
  }
  return e;
}

void print(const char* what, const FitResult& r, const Errors& e) {
  std::cout << "[fit] " << what << ": rotation " << e.rotation << " rad, translation " << e.translation << ", scale " << e.scale << ", weights "
            << e.weights << " (" << e.worst << "); " << r.report() << "\n";
}

TEST(FitSparse, SyntheticShapesAreLinearlyIndependent) {
  // The Must asks for recovery on a linearly independent subset: the six deltas, stacked as
  // 3N x 6 columns, have full rank with a condition number far from singular.
  const FaceTemplate t = synthetic_face();
  ASSERT_TRUE(validate(t)) << validate(t).error().message();
  Eigen::MatrixXd d(3 * t.vertex_count(), 6);
  for (int k = 0; k < 6; ++k) d.col(k) = t.morphs[k].deltas.reshaped();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(d).singularValues();
  EXPECT_GT(sv(5) / sv(0), 1e-3) << sv.transpose();
}

TEST(FitSparse, ProjectionEqualsProjectionH) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto model : {schema::CameraModel::kPinhole, schema::CameraModel::kWeakPerspective}) {
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::Vector3d aa(u(rng), u(rng), u(rng));
      if (trial % 4 == 0) aa *= 1e-9;  // the first-order branch, |aa|^2 < machine epsilon
      if (trial % 4 == 1) aa *= 3.0;   // large angles, up to ~5 rad
      schema::Pose pose;
      const double angle = aa.norm();
      pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa / angle));
      pose.translation = {0.1 * u(rng), 0.1 * u(rng), -0.6 + 0.1 * u(rng)};
      pose.scale = 1 + 0.3 * u(rng);
      schema::Camera cam;
      cam.model = model;
      cam.focal_px = 900 + 200 * u(rng);
      cam.principal_px = {320 + 10 * u(rng), 240 + 10 * u(rng)};
      Eigen::MatrixX3d p(1, 3);
      p << 0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng);
      const Eigen::RowVector2d expected = project(p, pose, cam).pixels.row(0);
      const double point[3] = {p(0, 0), p(0, 1), p(0, 2)};
      double pixel[2];
      fit_model::project_point(aa.data(), pose.translation.data(), pose.scale, cam.focal_px, point, cam, pixel);
      ASSERT_NEAR(pixel[0], expected(0), 1e-12) << trial;
      ASSERT_NEAR(pixel[1], expected(1), 1e-12) << trial;
    }
  }
}

TEST(FitSparse, ClosedFormStartIsExactForWeakPerspective) {
  // Weak perspective with exact correspondences is an affine camera: both candidates are exact for a
  // pure roll (the similarity), and the affine one for any rotation facing the camera; so the start
  // pose is the true pose up to rounding.
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kWeakPerspective);
  for (const Eigen::Vector3d& aa : {Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0.15, 0.35, -0.1)}) {
    schema::Pose pose = true_pose(cam.model);
    pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(aa.norm(), aa.normalized()));
    const std::vector<SparsePoint> pts = observe(t, {}, pose, cam);
    const schema::Pose start = estimate_initial_pose(t.neutral, pts, cam).value();
    EXPECT_LT(start.rotation.angularDistance(pose.rotation), 1e-9);
    EXPECT_LT((start.translation - pose.translation).norm(), 1e-9);
    EXPECT_NEAR(start.scale, pose.scale, 1e-9);
  }
}

TEST(FitSparse, RecoversPoseAndWeightsWithPriorsOff) {
  const FaceTemplate t = synthetic_face();
  for (auto model : {schema::CameraModel::kPinhole, schema::CameraModel::kWeakPerspective}) {
    const schema::Camera cam = camera_of(model);
    const schema::Pose pose = true_pose(model);
    const std::vector<SparsePoint> pts = observe(t, kTrueWeights, pose, cam);
    auto r = fit_sparse(t, pts, cam, all_shapes(false));  // from the closed-form start, weights 0
    ASSERT_TRUE(r) << r.error().message();
    const Errors e = errors(*r, pose, kTrueWeights);
    print(model == schema::CameraModel::kPinhole ? "pinhole, priors off" : "weak, priors off", *r, e);
    EXPECT_TRUE(r->converged) << r->report();
    EXPECT_LT(e.rotation, 1e-3);
    EXPECT_LT(e.translation, 1e-3);
    EXPECT_LT(e.scale, 1e-3);
    EXPECT_LT(e.weights, 1e-3);
    EXPECT_LT(r->rms_px, 1e-3);
    EXPECT_EQ(r->solved.size(), 6u);
    if (model == schema::CameraModel::kWeakPerspective) {
      EXPECT_EQ(r->pose.translation.z(), 0.0);
    } else {
      EXPECT_EQ(r->pose.scale, 1.0);
    }
  }
}

TEST(FitSparse, ConvergesFromTheClosedFormStartOverARangeOfPoses) {
  // Rolls to 60 degrees, yaws to 40, pitch with yaw, and a face far off the optical axis: the
  // closed-form start (weights 0) is close enough for the solver to land on the truth. (The roll has
  // a little yaw and pitch: under a pure roll a weak-perspective image ignores z, so nose_depth,
  // which moves z only, would be unobservable; the fit then matches the points exactly with any
  // nose_depth, as it did here, RMS 3e-13 px.)
  const FaceTemplate t = synthetic_face();
  struct Case {
    Eigen::Vector3d angle_axis;
    Eigen::Vector3d translation;  // pinhole
  };
  const Case cases[] = {
      {{0.08, 0.12, 1.05}, {0.0, 0.0, -0.5}}, {{0, 0.7, 0}, {-0.03, 0.02, -0.6}},    {{0.44, -0.52, 0}, {0.02, -0.01, -0.45}},
      {{0.1, 0.35, -0.8}, {0.0, 0.03, -0.7}}, {{-0.2, 0.3, 0.2}, {0.15, 0.1, -0.5}},  // 17 and 11 degrees off axis
  };
  for (auto model : {schema::CameraModel::kPinhole, schema::CameraModel::kWeakPerspective}) {
    const schema::Camera cam = camera_of(model);
    for (const Case& c : cases) {
      schema::Pose pose = true_pose(model);
      pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(c.angle_axis.norm(), c.angle_axis.normalized()));
      if (model == schema::CameraModel::kPinhole) pose.translation = c.translation;
      auto r = fit_sparse(t, observe(t, kTrueWeights, pose, cam), cam, all_shapes(false));
      ASSERT_TRUE(r) << r.error().message();
      const Errors e = errors(*r, pose, kTrueWeights);
      print(model == schema::CameraModel::kPinhole ? "pinhole, range" : "weak, range", *r, e);
      EXPECT_TRUE(r->converged) << r->report();
      EXPECT_LT(e.rotation, 1e-3) << c.angle_axis.transpose();
      EXPECT_LT(e.translation, 1e-3) << c.angle_axis.transpose();
      EXPECT_LT(e.scale, 1e-3) << c.angle_axis.transpose();
      EXPECT_LT(e.weights, 1e-3) << c.angle_axis.transpose();
    }
  }
}

TEST(FitSparse, RecoversWithAWeakPriorOn) {
  // Bias of a prior of strength lambda on exact data, linearised: b - mu = (A + lambda^2 I)^-1 A (b_true - mu),
  // so b - b_true = -lambda^2 (A + lambda^2 I)^-1 (b_true - mu), with A = J_b^T P J_b (the shapes'
  // pixel information once the pose has absorbed what it can; P projects out the pose columns).
  // Each shape moves a point by at most 0.015 m * 800 px / 0.53 m ~ 23 px per unit weight, over 48
  // points: ||A|| <= 48 * 23^2 ~ 2.5e4 px^2. The pull is of order lambda^2 |b_true| / a_min, a_min
  // the smallest eigenvalue of A: the weakest shape here is nose_depth (z only, seen through the
  // 22-degree yaw at the few sampled points near the nose), with a_min of a few tens of px^2: at
  // lambda = 0.5 px the pull measured 3e-3 (pinhole) and 4.4e-3 (weak). It scales with lambda^2, so
  // at lambda = 0.1 px it is 25 times smaller, ~2e-4.
  const FaceTemplate t = synthetic_face();
  for (auto model : {schema::CameraModel::kPinhole, schema::CameraModel::kWeakPerspective}) {
    const schema::Camera cam = camera_of(model);
    const schema::Pose pose = true_pose(model);
    FitOptions o = all_shapes(true);
    o.prior.strength_px = 0.1;
    auto r = fit_sparse(t, observe(t, kTrueWeights, pose, cam), cam, o);
    ASSERT_TRUE(r) << r.error().message();
    const Errors e = errors(*r, pose, kTrueWeights);
    print(model == schema::CameraModel::kPinhole ? "pinhole, prior 0.1 px" : "weak, prior 0.1 px", *r, e);
    EXPECT_TRUE(r->converged) << r->report();
    EXPECT_LT(e.rotation, 1e-3);
    EXPECT_LT(e.translation, 1e-3);
    EXPECT_LT(e.scale, 1e-3);
    EXPECT_LT(e.weights, 1e-3);
  }
}

TEST(FitSparse, AStrongPriorPullsWeightsToItsMean) {
  // With lambda = 1e4 px, lambda^2 = 1e8 against ||A|| <= 2.5e4 (above): every weight ends within
  // 2.5e-4 of its prior mean in the linearised analysis; 1e-2 leaves room beyond linearisation.
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const schema::Pose pose = true_pose(cam.model);
  const std::vector<SparsePoint> pts = observe(t, kTrueWeights, pose, cam);
  FitOptions o = all_shapes(true);
  o.prior.strength_px = 1e4;
  o.prior.mean = {{"AU1", 0.8}};
  auto r = fit_sparse(t, pts, cam, o);
  ASSERT_TRUE(r) << r.error().message();
  for (const auto& [name, w] : r->weights) EXPECT_NEAR(w, name == "AU1" ? 0.8 : 0.0, 1e-2) << name;
  // And the pull grows with the strength: the distance to the means shrinks.
  double previous = 1e9;
  for (double lambda : {0.0, 30.0, 300.0, 3000.0}) {
    o.prior.strength_px = lambda;
    o.prior.mean.clear();
    auto q = fit_sparse(t, pts, cam, o);
    ASSERT_TRUE(q) << q.error().message();
    double norm = 0;
    for (const auto& [name, w] : q->weights) norm += w * w;
    EXPECT_LT(std::sqrt(norm), previous) << "lambda " << lambda;
    previous = std::sqrt(norm);
  }
}

TEST(FitSparse, AGroupsPriorStrengthReplacesTheCommonOne) {
  // The face has no identity deviation; a strong prior on the anthropometric group alone (none on
  // the expressions) keeps those weights at 0 and leaves the expressions free: exact recovery. The
  // same strength on the expression group pulls every expression to 0 instead.
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const schema::Pose pose = true_pose(cam.model);
  const Weights truth = {{"AU26", 0.4}, {"AU12_L", 0.6}, {"AU12_R", 0.2}, {"AU1", 0.3}};
  const std::vector<SparsePoint> pts = observe(t, truth, pose, cam);
  FitOptions o = all_shapes(true);
  o.prior.strength_px = 0;
  o.prior.group_strength_px[schema::BlendshapeGroup::kAnthropometric] = 1e4;
  auto r = fit_sparse(t, pts, cam, o);
  ASSERT_TRUE(r) << r.error().message();
  for (const auto& [name, w] : r->weights) {
    EXPECT_NEAR(w, truth.count(name) ? truth.at(name) : 0.0, 1e-4) << name;
  }
  o.prior.group_strength_px = {{schema::BlendshapeGroup::kExpression, 1e4}};
  auto q = fit_sparse(t, pts, cam, o);
  ASSERT_TRUE(q) << q.error().message();
  for (const char* name : {"AU26", "AU12_L", "AU12_R", "AU1"}) EXPECT_NEAR(q->weights.at(name), 0.0, 1e-2) << name;
  EXPECT_GT(q->rms_px, r->rms_px + 0.1) << "the expressions explained the points before";
}

TEST(FitSparse, ATemplateIsCheckedWhereTheFitReadsIt) {
  // A morph target of the wrong size, or non-finite at an observed vertex, is refused naming the
  // morph (not read past its end); a problem elsewhere in the template does not stop the fit.
  const FaceTemplate good = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const std::vector<SparsePoint> pts = observe(good, {}, true_pose(cam.model), cam);
  FitOptions o;
  o.shapes = {"AU26", "smile"};
  FaceTemplate t = good;
  t.morphs[1].deltas.conservativeResize(10, 3);  // AU12_L, a part of "smile"
  auto r = fit_sparse(t, pts, cam, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "template.morphs.AU12_L") << r.error().message();
  t = good;
  t.morphs[0].deltas(pts[5].vertex, 1) = std::nan("");
  r = fit_sparse(t, pts, cam, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "template.morphs.AU26") << r.error().message();
  t = good;
  t.morphs[0].deltas(pts[5].vertex + 1, 1) = std::nan("");  // not an observed vertex (every third is)
  EXPECT_TRUE(fit_sparse(t, pts, cam, o));
  t = good;
  t.neutral.conservativeResize(t.vertex_count() - 1, 3);
  r = fit_sparse(t, pts, cam, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "template.neutral") << r.error().message();
}

TEST(FitSparse, BoundsAreRespected) {
  // True weights outside the default expression bounds [0, 1]: AU12_L 1.4 and AU26 -0.2.
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const schema::Pose pose = true_pose(cam.model);
  Weights w = kTrueWeights;
  w["AU12_L"] = 1.4;
  w["AU26"] = -0.2;
  const std::vector<SparsePoint> pts = observe(t, w, pose, cam);
  auto r = fit_sparse(t, pts, cam, all_shapes(false));
  ASSERT_TRUE(r) << r.error().message();
  for (const auto& [name, value] : r->weights) {
    const WeightBounds b = default_bounds(t.manifest.find_blendshape(name)->group);
    EXPECT_GE(value, b.lower) << name;
    EXPECT_LE(value, b.upper) << name;
  }
  // The shapes and the pose are independent, so the truth (outside the bounds) is the only exact
  // match: inside the bounds the residual stays well above the exact fits' (< 1e-3 px).
  EXPECT_GT(r->rms_px, 1e-3);
  // Bounds wide enough for the truth (and unbounded): exact data is recovered again.
  FitOptions o = all_shapes(false);
  o.bounds = {{"AU12_L", {0.0, 2.0}}, {"AU26", {-1.0, 1.0}}};
  for (bool bounded : {true, false}) {
    o.bounded = bounded;
    auto q = fit_sparse(t, pts, cam, o);
    ASSERT_TRUE(q) << q.error().message();
    EXPECT_LT(errors(*q, pose, w).weights, 1e-3) << "bounded " << bounded;
  }
}

TEST(FitSparse, HeldBoundWeightsGiveTheBoundedOptimum) {
  // hold_bound_weights, with AU26 at -0.2 and AU12_L at 1.4 (outside [0, 1]) and a weak prior: the
  // fit ends with AU26 on 0 and AU12_L on 1 (held there: the points push them outward), converged,
  // and the other weights and the pose are the optimum with those two fixed: a fit given them as
  // held weights (no bounds to meet) lands on the same point. Started at that optimum (a tracker's
  // next frame on the same points) it converges at once.
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const schema::Pose pose = true_pose(cam.model);
  Weights w = kTrueWeights;
  w["AU12_L"] = 1.4;
  w["AU26"] = -0.2;
  const std::vector<SparsePoint> pts = observe(t, w, pose, cam);
  FitOptions o = all_shapes(true);
  o.prior.strength_px = 0.5;
  o.hold_bound_weights = true;
  auto r = fit_sparse(t, pts, cam, o);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_TRUE(r->converged) << r->report();
  EXPECT_EQ(r->weights.at("AU26"), 0.0);
  EXPECT_EQ(r->weights.at("AU12_L"), 1.0);
  FitOptions fixed = o;
  fixed.groups.clear();
  fixed.shapes = {"AU12_R", "AU1", "face_width", "nose_depth"};
  fixed.initial_weights = {{"AU26", 0.0}, {"AU12_L", 1.0}};
  fixed.bounded = false;
  auto q = fit_sparse(t, pts, cam, fixed);
  ASSERT_TRUE(q) << q.error().message();
  for (const std::string& name : fixed.shapes) EXPECT_NEAR(r->weights.at(name), q->weights.at(name), 1e-5) << name;
  EXPECT_NEAR(r->rms_px, q->rms_px, 1e-6);
  FitOptions warm = o;
  warm.initial_pose = r->pose;
  warm.initial_weights = r->weights;
  auto again = fit_sparse(t, pts, cam, warm);
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_TRUE(again->converged) << again->report();
  EXPECT_LE(again->iterations, 3) << again->report();
}

TEST(FitSparse, SolvesTheFocalLength) {
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const schema::Pose pose = true_pose(cam.model);
  schema::Camera guess = cam;
  guess.focal_px = 700;
  FitOptions o = all_shapes(false);
  o.solve_focal = true;
  auto r = fit_sparse(t, observe(t, kTrueWeights, pose, cam), guess, o);
  ASSERT_TRUE(r) << r.error().message();
  const Errors e = errors(*r, pose, kTrueWeights);
  print("pinhole, focal solved from 700", *r, e);
  EXPECT_NEAR(r->camera.focal_px, 800.0, 0.8);  // 1e-3 relative
  EXPECT_LT(e.rotation, 1e-3);
  EXPECT_LT(e.translation, 1e-3);
  EXPECT_LT(e.weights, 1e-3);
}

TEST(FitSparse, RobustLossResistsAnOutlier) {
  // One of 48 points moved 60 px: least squares spreads it over the pose and the weights; a Cauchy
  // loss of scale 2 px gives it the weight 1 / (1 + (60/2)^2) ~ 1e-3 near the optimum.
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const schema::Pose pose = true_pose(cam.model);
  std::vector<SparsePoint> pts = observe(t, kTrueWeights, pose, cam);
  pts[20].pixel += Eigen::Vector2d(60, -40);
  auto plain = fit_sparse(t, pts, cam, all_shapes(false));
  FitOptions o = all_shapes(false);
  o.loss = RobustLoss::kCauchy;
  auto robust = fit_sparse(t, pts, cam, o);
  ASSERT_TRUE(plain && robust);
  const Errors ep = errors(*plain, pose, kTrueWeights), er = errors(*robust, pose, kTrueWeights);
  print("outlier, least squares", *plain, ep);
  print("outlier, Cauchy 2 px", *robust, er);
  EXPECT_LT(er.weights, 0.1 * ep.weights);
  EXPECT_LT(er.rotation, 0.1 * ep.rotation);
  EXPECT_GT(robust->residuals_px(20), 50.0);  // the outlier stays an outlier
}

TEST(FitSparse, CombinationsAndHeldWeights) {
  // Solve the FAP "smile" (0.5 AU12_L + 0.5 AU12_R) with AU26 held at its true value: exact data made
  // with smile 0.6 is recovered.
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const schema::Pose pose = true_pose(cam.model);
  const Weights w = {{"smile", 0.6}, {"AU26", 0.4}};
  FitOptions o;
  o.shapes = {"smile"};
  o.initial_weights = {{"AU26", 0.4}};
  o.prior.enabled = false;
  auto r = fit_sparse(t, observe(t, w, pose, cam), cam, o);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_NEAR(r->weights.at("smile"), 0.6, 1e-3);
  EXPECT_EQ(r->weights.at("AU26"), 0.4);  // held, returned as given
  EXPECT_EQ(r->solved, std::vector<std::string>{"smile"});
  // A combination solved with one of its parts is refused.
  o.shapes = {"smile", "AU12_L"};
  auto bad = fit_sparse(t, observe(t, w, pose, cam), cam, o);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "options.shapes");
}

TEST(FitSparse, Ibug68Points) {
  FaceTemplate t = synthetic_face();
  Eigen::MatrixX2d p68(68, 2);
  for (int k = 0; k < 68; ++k) p68.row(k) << k, 2 * k;
  auto none = ibug68_points(t, p68);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().field(), "manifest.ibug68");
  for (int k = 0; k < 68; ++k) t.manifest.ibug68.push_back(2 * k);
  auto pts = ibug68_points(t, p68).value();
  ASSERT_EQ(pts.size(), 68u);
  EXPECT_EQ(pts[10].vertex, 20);
  EXPECT_EQ(pts[10].pixel, Eigen::Vector2d(10, 20));
  EXPECT_EQ(ibug68_points(t, p68.topRows(67)).error().field(), "points68");
  p68(5, 1) = std::nan("");
  EXPECT_EQ(ibug68_points(t, p68).error().field(), "points68[5]");
}

TEST(FitSparse, MalformedInputIsRefusedNamingTheField) {
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  const std::vector<SparsePoint> good = observe(t, {}, true_pose(cam.model), cam);
  auto field_of = [&](const std::vector<SparsePoint>& pts, const FitOptions& o, const schema::Camera& c) {
    auto r = fit_sparse(t, pts, c, o);
    EXPECT_FALSE(r);
    return r ? std::string("<ok>") : r.error().field();
  };
  std::vector<SparsePoint> p = good;
  p[3].pixel.x() = std::nan("");
  EXPECT_EQ(field_of(p, {}, cam), "points[3].pixel");
  p = good;
  p[2].vertex = t.vertex_count();
  EXPECT_EQ(field_of(p, {}, cam), "points[2].vertex");
  p = good;
  p[4].weight = -1;
  EXPECT_EQ(field_of(p, {}, cam), "points[4].weight");
  EXPECT_EQ(field_of({}, {}, cam), "points");
  FitOptions o;
  o.shapes = {"AU99"};
  EXPECT_EQ(field_of(good, o, cam), "options.shapes[0]");
  // Too few points: 6 pose + 6 weights = 12 unknowns need 6 points; 5 give 10 residuals.
  EXPECT_EQ(field_of(std::vector<SparsePoint>(good.begin(), good.begin() + 5), all_shapes(false), cam), "points");
  EXPECT_TRUE(fit_sparse(t, std::vector<SparsePoint>(good.begin(), good.begin() + 6), cam, all_shapes(false)));
  o = all_shapes(false);
  o.bounds = {{"AU26", {1.0, 0.0}}};
  EXPECT_EQ(field_of(good, o, cam), "options.bounds.AU26");
  o.bounds = {{"smile", {0.0, 1.0}}};  // not solved for
  EXPECT_EQ(field_of(good, o, cam), "options.bounds.smile");
  o = {};
  o.initial_weights = {{"AU99", 0.1}};
  EXPECT_EQ(field_of(good, o, cam), "options.initial_weights.AU99");
  o = {};
  o.prior.strength_px = -1;
  EXPECT_EQ(field_of(good, o, cam), "options.prior.strength_px");
  o = {};
  o.prior.group_strength_px[schema::BlendshapeGroup::kAnthropometric] = -1;
  EXPECT_EQ(field_of(good, o, cam), "options.prior.group_strength_px.anthropometric");
  o = {};
  o.solve_focal = true;
  EXPECT_EQ(field_of(good, o, camera_of(schema::CameraModel::kWeakPerspective)), "options.solve_focal");
  o = {};
  o.initial_pose = schema::Pose{};
  o.initial_pose->scale = 0;
  EXPECT_EQ(field_of(good, o, cam), "options.initial_pose.scale");
  schema::Camera bad_cam = cam;
  bad_cam.focal_px = 0;
  EXPECT_EQ(field_of(good, {}, bad_cam), "camera.focal_px");
  // Every point at one pixel: no start pose.
  p = good;
  for (SparsePoint& q : p) q.pixel = {100, 100};
  EXPECT_EQ(field_of(p, {}, cam), "points");
}

TEST(FitSparse, ReportIsOneLine) {
  const FaceTemplate t = synthetic_face();
  const schema::Camera cam = camera_of(schema::CameraModel::kPinhole);
  auto r = fit_sparse(t, observe(t, {}, true_pose(cam.model), cam), cam);
  ASSERT_TRUE(r) << r.error().message();
  const std::string line = r->report();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_NE(line.find("converged"), std::string::npos);
  EXPECT_NE(line.find("48 points"), std::string::npos);
}

}  // namespace
}  // namespace avateer::face
