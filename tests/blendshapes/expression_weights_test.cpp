// Expression weights (expression_weights.h) on the default template: known action-unit weights at a
// known pose are recovered from their own projection (exact and noisy), a neutral face gives zero
// weights, motion against a unit's direction gives 0 (never negative), the bounded solution meets
// the KKT conditions, and bad inputs are refused naming the field. The per-frame call is timed in
// bench/face_solvers_bench.cpp, not here.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/expression_weights.h"
#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

const FaceTemplate& tmpl() {
  static const FaceTemplate t = generate_default_template();
  return t;
}

const ExpressionBasis& basis() {
  static const ExpressionBasis b = make_expression_basis(tmpl()).value();
  return b;
}

schema::Camera pinhole() {
  schema::Camera c;
  c.focal_px = 900;
  c.principal_px = {319.5, 239.5};
  return c;
}

schema::Camera weak() {
  schema::Camera c = pinhole();
  c.model = schema::CameraModel::kWeakPerspective;
  c.focal_px = 1500;
  return c;
}

// 20 degrees of yaw, 10 of pitch, a little off-centre, 0.6 m away (pinhole) or at z = 0 (weak).
schema::Pose known_pose(const schema::Camera& cam) {
  schema::Pose p;
  p.rotation = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX());
  p.translation = {0.01, -0.015, cam.model == schema::CameraModel::kPinhole ? -0.6 : 0.0};
  return p;
}

Eigen::MatrixX2d landmarks_of(const Weights& w, const schema::Pose& pose, const schema::Camera& cam, const Weights& held = {}) {
  Weights all = held;
  for (const auto& [name, v] : w) all[name] += v;
  return project(evaluate_shape(tmpl(), all).value(), pose, cam).pixels;
}

Eigen::MatrixX2d with_noise(Eigen::MatrixX2d l, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, sigma);
  for (Eigen::Index i = 0; i < l.rows(); ++i) l.row(i) += Eigen::RowVector2d(n(rng), n(rng));
  return l;
}

double value_of(const ExpressionFit& f, const std::string& name) {
  const auto it = f.weights.find(name);
  return it == f.weights.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

// Every solved weight within `tol` of the truth (absent: 0).
void expect_weights(const ExpressionFit& f, const Weights& truth, double tol) {
  for (const auto& [name, v] : f.weights) {
    const auto it = truth.find(name);
    EXPECT_NEAR(v, it == truth.end() ? 0.0 : it->second, tol) << name;
  }
  for (const auto& [name, v] : truth) EXPECT_TRUE(f.weights.count(name)) << name;
}

const Weights kTruth = {{"AU12_L", 0.6}, {"AU26", 0.4}};

TEST(ExpressionWeights, BasisIsEveryExpressionShapeInManifestOrder) {
  const ExpressionBasis& b = basis();
  std::vector<std::string> expected;
  for (const schema::BlendshapeInfo& s : tmpl().manifest.blendshapes) {
    if (s.group == schema::BlendshapeGroup::kExpression) expected.push_back(s.name);
  }
  EXPECT_EQ(b.names, expected);
  EXPECT_GE(b.shape_count(), 20);
  EXPECT_EQ(b.vertex_count(), tmpl().vertex_count());
  EXPECT_EQ(b.base, tmpl().neutral);
  // dx/dy/dz hold the morph's columns.
  const Morph* au26 = tmpl().find_morph("AU26");
  const auto k = std::find(b.names.begin(), b.names.end(), "AU26") - b.names.begin();
  EXPECT_EQ(b.dy.col(k), au26->deltas.col(1));
}

TEST(ExpressionWeights, ExactLandmarksGiveTheWeightsBack) {
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  const Eigen::MatrixX2d l = landmarks_of(kTruth, pose, cam);
  const Result<ExpressionFit> f = solve_expression_weights(basis(), l, pose, cam);
  ASSERT_TRUE(f) << f.error().message();
  expect_weights(*f, kTruth, 0.02);
  EXPECT_GT(f->initial_rms_px, 1.0);
  EXPECT_LT(f->rms_px, 0.05);
  EXPECT_EQ(f->points, tmpl().vertex_count());

  // Without the ridge the exact answer is reached to solver precision.
  ExpressionOptions o;
  o.ridge_px = 0;
  o.max_iterations = 10;
  o.tolerance = 1e-9;
  const Result<ExpressionFit> g = solve_expression_weights(basis(), l, pose, cam, o);
  ASSERT_TRUE(g) << g.error().message();
  EXPECT_LT(g->rms_px, 1e-6);
  expect_weights(*g, kTruth, 1e-6);
}

// 0.5 px of noise per axis. The shapes moved (AU12_L, AU26) and the shapes the landmarks separate
// well stay within 0.1. Two families of the default template are nearly redundant in the image and
// trade noise between them: the upper-lid raiser AU5 against the lid closers AU43 / AU45 / AU7 (four
// shapes for the two lid margins of an eye), and the dimpler AU14 against AU12 / AU20 at the same
// lip corner; over 30 seeds they err by up to 0.22 (AU5_L) and 0.15 (AU14_L), for the default
// ridge of 1 px. Their motion is still right: the residual is the noise.
TEST(ExpressionWeights, HalfPixelNoiseStaysWithinATenth) {
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  const std::set<std::string> redundant = {"AU5_L", "AU5_R", "AU14_L", "AU14_R"};
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Eigen::MatrixX2d l = with_noise(landmarks_of(kTruth, pose, cam), 0.5, seed);
    const Result<ExpressionFit> f = solve_expression_weights(basis(), l, pose, cam);
    ASSERT_TRUE(f) << f.error().message();
    for (const auto& [name, v] : f->weights) {
      const auto it = kTruth.find(name);
      EXPECT_NEAR(v, it == kTruth.end() ? 0.0 : it->second, redundant.count(name) ? 0.3 : 0.1) << name << ", seed " << seed;
    }
    EXPECT_NEAR(value_of(*f, "AU12_L"), 0.6, 0.05) << "seed " << seed;
    EXPECT_NEAR(value_of(*f, "AU26"), 0.4, 0.05) << "seed " << seed;
    // RMS of the 2D residual: the noise's sqrt(2) * 0.5 px, and no more.
    EXPECT_NEAR(f->rms_px, std::sqrt(2.0) * 0.5, 0.03) << "seed " << seed;
    EXPECT_LE(f->rms_px, std::sqrt(2.0) * 0.5) << "seed " << seed;
  }
}

TEST(ExpressionWeights, NeutralFaceGivesZeroWeights) {
  for (const schema::Camera& cam : {pinhole(), weak()}) {
    const schema::Pose pose = known_pose(cam);
    const Result<ExpressionFit> f = solve_expression_weights(basis(), landmarks_of({}, pose, cam), pose, cam);
    ASSERT_TRUE(f) << f.error().message();
    for (Eigen::Index k = 0; k < f->values.size(); ++k) EXPECT_NEAR(f->values(k), 0.0, 1e-9) << f->names[static_cast<std::size_t>(k)];
    EXPECT_LT(f->rms_px, 1e-9);
  }
}

TEST(ExpressionWeights, MotionAgainstAUnitGivesZeroNeverNegative) {
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  for (const std::string name : {"AU12_L", "AU26", "AU1_R", "AU45_L"}) {
    const Eigen::MatrixX2d l = landmarks_of({{name, -0.5}}, pose, cam);  // the shape run backwards
    const Result<ExpressionFit> f = solve_expression_weights(basis(), l, pose, cam);
    ASSERT_TRUE(f) << f.error().message();
    EXPECT_EQ(value_of(*f, name), 0.0) << name;
    EXPECT_GE(f->values.minCoeff(), 0.0) << name;
    EXPECT_LE(f->values.maxCoeff(), 1.0) << name;
  }
}

TEST(ExpressionWeights, UpperBoundHoldsAndInfinityIsPlainNnls) {
  const schema::Camera cam = weak();
  const schema::Pose pose = known_pose(cam);
  const Eigen::MatrixX2d l = landmarks_of({{"AU26", 1.3}}, pose, cam);
  const Result<ExpressionFit> capped = solve_expression_weights(basis(), l, pose, cam);
  ASSERT_TRUE(capped) << capped.error().message();
  EXPECT_EQ(value_of(*capped, "AU26"), 1.0);
  ExpressionOptions o;
  o.upper = std::numeric_limits<double>::infinity();
  o.ridge_px = 0;
  const Result<ExpressionFit> free = solve_expression_weights(basis(), l, pose, cam, o);
  ASSERT_TRUE(free) << free.error().message();
  EXPECT_NEAR(value_of(*free, "AU26"), 1.3, 1e-6);
}

// Under weak perspective the problem is exactly a bounded linear least-squares problem: its
// solution must meet the KKT conditions, gradient_k = 0 inside the box, >= 0 at 0, <= 0 at 1.
TEST(ExpressionWeights, WeakPerspectiveSolutionMeetsKkt) {
  const schema::Camera cam = weak();
  const schema::Pose pose = known_pose(cam);
  const Weights truth = {{"AU12_L", 0.9}, {"AU26", 1.4}, {"AU1_L", -0.3}, {"AU4_R", 0.5}, {"AU45_R", 0.2}};
  const Eigen::MatrixX2d l = with_noise(landmarks_of(truth, pose, cam), 3.0, 42);
  ExpressionOptions o;
  o.ridge_px = 0.5;
  const Result<ExpressionFit> f = solve_expression_weights(basis(), l, pose, cam, o);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->iterations, 1);  // linear: the first step is the answer, the second would not move
  // Pixel motion per unit weight of each shape (exact: the weak projection is affine).
  const Eigen::MatrixX2d at = project(evaluate_shape(tmpl(), f->weights).value(), pose, cam).pixels;
  const Eigen::MatrixX2d r = at - l;
  const Eigen::MatrixX2d base = project(tmpl().neutral, pose, cam).pixels;
  int inside = 0, at_zero = 0, at_one = 0;
  for (int k = 0; k < basis().shape_count(); ++k) {
    const std::string& name = basis().names[static_cast<std::size_t>(k)];
    const Eigen::MatrixX2d j = project(evaluate_shape(tmpl(), {{name, 1.0}}).value(), pose, cam).pixels - base;
    const double grad = 2 * (r.array() * j.array()).sum() + 2 * o.ridge_px * o.ridge_px * f->values(k);
    const double scale = 1e-6 * (1 + 2 * j.squaredNorm());
    const double b = f->values(k);
    if (b > 0 && b < 1) {
      EXPECT_NEAR(grad, 0.0, scale) << name << " = " << b;
      ++inside;
    } else if (b == 0) {
      EXPECT_GE(grad, -scale) << name;
      ++at_zero;
    } else {
      EXPECT_EQ(b, 1.0) << name;
      EXPECT_LE(grad, scale) << name;
      ++at_one;
    }
  }
  EXPECT_GT(inside, 0);
  EXPECT_GT(at_zero, 0);
  EXPECT_GT(at_one, 0);  // AU26 at 1.4 is capped
}

TEST(ExpressionWeights, HeldIdentityAndChosenShapes) {
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  const Weights identity = {{"face_width", 0.5}, {"nose_width", -0.4}};
  const Eigen::MatrixX2d l = landmarks_of(kTruth, pose, cam, identity);
  const Result<ExpressionBasis> b = make_expression_basis(tmpl(), identity);
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_EQ(b->held, identity);
  const Result<ExpressionFit> f = solve_expression_weights(*b, l, pose, cam);
  ASSERT_TRUE(f) << f.error().message();
  expect_weights(*f, kTruth, 0.02);
  EXPECT_FALSE(f->weights.count("face_width"));

  // The convenience overload gives the same.
  const Result<ExpressionFit> g = solve_expression_weights(tmpl(), identity, l, pose, cam);
  ASSERT_TRUE(g) << g.error().message();
  EXPECT_EQ(g->values, f->values);

  // A chosen list, in manifest order whatever the order given.
  const Result<ExpressionBasis> two = make_expression_basis(tmpl(), identity, {"AU26", "AU12_L"});
  ASSERT_TRUE(two) << two.error().message();
  EXPECT_EQ(two->names, (std::vector<std::string>{"AU12_L", "AU26"}));
  const Result<ExpressionFit> h = solve_expression_weights(*two, l, pose, cam);
  ASSERT_TRUE(h) << h.error().message();
  expect_weights(*h, kTruth, 0.01);
  const std::vector<schema::NamedWeight> named = h->named_weights();
  ASSERT_EQ(named.size(), 2u);
  EXPECT_EQ(named[0].name, "AU12_L");
  EXPECT_NEAR(named[0].value, 0.6f, 0.01f);
  EXPECT_EQ(named[1].name, "AU26");
}

TEST(ExpressionWeights, CombinationShapeIsSolvedThroughItsParts) {
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  const Eigen::MatrixX2d l = landmarks_of({{"open_jaw", 0.5}}, pose, cam);  // FAP 3 = AU26 + 0.5 AU25
  const Result<ExpressionBasis> b = make_expression_basis(tmpl(), {}, {"open_jaw", "AU12_L"});
  ASSERT_TRUE(b) << b.error().message();
  const Result<ExpressionFit> f = solve_expression_weights(*b, l, pose, cam);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_NEAR(value_of(*f, "open_jaw"), 0.5, 0.01);
  EXPECT_NEAR(value_of(*f, "AU12_L"), 0.0, 0.01);
}

TEST(ExpressionWeights, SubsetVisibilityAndWarmStart) {
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  Eigen::MatrixX2d l = landmarks_of(kTruth, pose, cam);
  ExpressionOptions o;
  o.visible.assign(static_cast<std::size_t>(l.rows()), true);
  for (Eigen::Index i = 0; i < l.rows(); i += 3) {
    o.visible[static_cast<std::size_t>(i)] = false;
    l.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());  // unused: may be anything
  }
  const Result<ExpressionFit> f = solve_expression_weights(basis(), l, pose, cam, o);
  ASSERT_TRUE(f) << f.error().message();
  expect_weights(*f, kTruth, 0.02);
  EXPECT_LT(f->points, tmpl().vertex_count());

  o.initial = f->values;  // the previous frame
  const Result<ExpressionFit> g = solve_expression_weights(basis(), l, pose, cam, o);
  ASSERT_TRUE(g) << g.error().message();
  EXPECT_LT((g->values - f->values).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(g->initial_rms_px, f->rms_px, 1e-6);

  o.vertices = {0, 3, 4, 5};  // 0 and 3 are not visible
  const Result<ExpressionFit> h = solve_expression_weights(basis(), l, pose, cam, o);
  ASSERT_TRUE(h) << h.error().message();
  EXPECT_EQ(h->points, 2);
}

TEST(ExpressionWeights, BadInputsAreRefusedNamingTheField) {
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  const Eigen::MatrixX2d l = landmarks_of(kTruth, pose, cam);
  const auto field_of = [&](const Eigen::MatrixX2d& lm, const schema::Pose& p, const schema::Camera& c, const ExpressionOptions& o) {
    const Result<ExpressionFit> f = solve_expression_weights(basis(), lm, p, c, o);
    if (f) return std::string("(accepted)");
    EXPECT_EQ(f.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(f.error().source(), "expression_weights");
    return f.error().field();
  };
  const ExpressionOptions none;
  EXPECT_EQ(field_of(l.topRows(10), pose, cam, none), "landmarks");
  Eigen::MatrixX2d nan = l;
  nan(5, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(field_of(nan, pose, cam, none), "landmarks[5]");
  schema::Pose bad = pose;
  bad.translation.x() = std::nan("");
  EXPECT_EQ(field_of(l, bad, cam, none), "pose");
  bad = pose;
  bad.scale = 0;
  EXPECT_EQ(field_of(l, bad, cam, none), "pose.scale");
  bad = pose;
  bad.rotation.coeffs().setZero();
  EXPECT_EQ(field_of(l, bad, cam, none), "pose.rotation");
  bad = pose;
  bad.translation.z() = 0.6;  // the face behind the camera
  EXPECT_EQ(field_of(l, bad, cam, none), "pose");
  schema::Camera c = cam;
  c.focal_px = 0;
  EXPECT_EQ(field_of(l, pose, c, none), "camera.focal_px");
  c = cam;
  c.principal_px.x() = std::nan("");
  EXPECT_EQ(field_of(l, pose, c, none), "camera.principal_px");
  ExpressionOptions o;
  o.visible = {true, false};
  EXPECT_EQ(field_of(l, pose, cam, o), "options.visible");
  o = {};
  o.visible.assign(static_cast<std::size_t>(l.rows()), false);
  EXPECT_EQ(field_of(l, pose, cam, o), "options.visible");
  o = {};
  o.vertices = {1, 2, 99999};
  EXPECT_EQ(field_of(l, pose, cam, o), "options.vertices[2]");
  o.vertices = {1, 2, 1};
  EXPECT_EQ(field_of(l, pose, cam, o), "options.vertices[2]");
  o = {};
  o.upper = 0;
  EXPECT_EQ(field_of(l, pose, cam, o), "options.upper");
  o = {};
  o.ridge_px = -1;
  EXPECT_EQ(field_of(l, pose, cam, o), "options.ridge_px");
  o = {};
  o.max_iterations = 0;
  EXPECT_EQ(field_of(l, pose, cam, o), "options.max_iterations");
  o = {};
  o.tolerance = 0;
  EXPECT_EQ(field_of(l, pose, cam, o), "options.tolerance");
  o = {};
  o.initial = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(field_of(l, pose, cam, o), "options.initial");
  o.initial = Eigen::VectorXd::Constant(basis().shape_count(), std::nan(""));
  EXPECT_EQ(field_of(l, pose, cam, o), "options.initial");
  EXPECT_EQ(field_of(l, pose, cam, none), "(accepted)");

  const auto basis_field = [&](const Weights& held, const std::vector<std::string>& shapes) {
    const Result<ExpressionBasis> b = make_expression_basis(tmpl(), held, shapes);
    if (b) return std::string("(accepted)");
    EXPECT_EQ(b.error().kind(), ErrorKind::kInvalid);
    return b.error().field();
  };
  EXPECT_EQ(basis_field({}, {"AU12_L", "no_such_shape"}), "shapes[1]");
  EXPECT_EQ(basis_field({}, {"AU12_L", "AU12_L"}), "shapes[1]");
  EXPECT_EQ(basis_field({}, {"open_jaw", "AU26"}), "shapes");
  EXPECT_EQ(basis_field({{"AU26", 0.2}}, {}), "held.AU26");
  EXPECT_EQ(basis_field({{"nope", 0.2}}, {}), "held.nope");
  EXPECT_EQ(basis_field({{"face_width", std::nan("")}}, {}), "held.face_width");
  EXPECT_EQ(basis_field({{"face_width", 0.2}}, {"AU26"}), "(accepted)");
  EXPECT_EQ(solve_expression_weights(ExpressionBasis{}, l, pose, cam).error().field(), "basis.base");
}

TEST(ExpressionWeights, TemplateWithoutExpressionsGivesNoWeights) {
  DefaultTemplateOptions d;
  d.blendshapes = false;
  const FaceTemplate bare = generate_default_template(d);
  const Result<ExpressionBasis> b = make_expression_basis(bare);
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_EQ(b->shape_count(), 0);
  const schema::Camera cam = pinhole();
  const schema::Pose pose = known_pose(cam);
  const Result<ExpressionFit> f = solve_expression_weights(*b, project(bare.neutral, pose, cam).pixels, pose, cam);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_TRUE(f->weights.empty());
  EXPECT_EQ(f->iterations, 0);
  EXPECT_LT(f->rms_px, 1e-9);
}

}  // namespace
}  // namespace avateer::face
