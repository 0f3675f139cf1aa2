// The staged fit of an annotation (fit_annotation.h) on the default template, with points made by
// posing it (so the truth is known) plus a fixed, deterministic pixel noise (so the priors matter):
// the stages are what the header says, the priors are relative to the face's size (the same face
// at twice the resolution gives the same weights), the fit of a mirrored face is the mirror of the
// fit, the priors pull their own group only, and bad options are refused naming the field.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/blendshapes/projection.h"
#include "template_fit_metrics.h"

namespace avateer::face {
namespace {

const FaceTemplate& default_template() {
  static const FaceTemplate t = generate_default_template();
  return t;
}

constexpr int kWidth = 640, kHeight = 480;

// The 68 points of the default template with a wider face and a one-sided smile, turned 12
// degrees (yaw), 6 (pitch) and -4 (roll), 0.5 m in front of a pinhole of focal max(W, H), with
// up to 1.5 px of deterministic noise.
Eigen::MatrixX2d posed_points(const FaceTemplate& t) {
  const Weights w = {{"face_width", 0.4}, {"nose_length", -0.3}, {"AU12_L", 0.5}, {"AU26", 0.3}, {"AU4_R", 0.2}};
  schema::Pose pose;
  pose.rotation = Eigen::AngleAxisd(12 * M_PI / 180, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(6 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(-4 * M_PI / 180, Eigen::Vector3d::UnitZ());
  pose.translation = {0.01, -0.02, -0.5};
  schema::Camera cam;
  cam.focal_px = std::max(kWidth, kHeight);
  cam.principal_px = {(kWidth - 1) / 2.0, (kHeight - 1) / 2.0};
  const Projection p = project(evaluate_shape(t, w).value(), pose, cam);
  Eigen::MatrixX2d pts(68, 2);
  for (int k = 0; k < 68; ++k) {
    pts.row(k) = p.pixels.row(t.manifest.ibug68[static_cast<std::size_t>(k)]);
    pts(k, 0) += 1.5 * std::sin(1.7 * k + 0.3);
    pts(k, 1) += 1.5 * std::cos(2.3 * k + 1.1);
  }
  return pts;
}

FittedAnnotation fit(const Eigen::MatrixX2d& pts, int w, int h, const FitAnnotationOptions& o = {}) {
  const FaceTemplate& t = default_template();
  auto f = fit_annotation(t, ibug68_points(t, pts).value(), w, h, o);
  EXPECT_TRUE(f) << f.error().message();
  return f ? *f : FittedAnnotation{};
}

double group_max(const Weights& w, schema::BlendshapeGroup g) {
  const auto groups = fit_metrics::shape_groups(default_template());
  double m = 0;
  for (const auto& [name, v] : w) {
    if (groups.at(name) == g) m = std::max(m, std::abs(v));
  }
  return m;
}

TEST(FitAnnotation, PoseThenIdentityAndExpressionsTogether) {
  const FittedAnnotation f = fit(posed_points(default_template()), kWidth, kHeight);
  ASSERT_EQ(f.stages.size(), 2u);
  EXPECT_TRUE(f.stages[0].solved.empty());
  const auto groups = fit_metrics::shape_groups(default_template());
  int identity = 0, expression = 0;
  for (const std::string& s : f.stages[1].solved) {
    identity += groups.at(s) == schema::BlendshapeGroup::kAnthropometric;
    expression += groups.at(s) == schema::BlendshapeGroup::kExpression;
  }
  EXPECT_EQ(identity, 14);
  EXPECT_EQ(expression, 30);
  EXPECT_LE(f.stages[1].final_cost, f.stages[0].final_cost * (1 + 1e-9));
  EXPECT_GT(f.face_px, 0);
  EXPECT_LT(f.landed_rms_px, 1e-6);
  // The truth is found in direction: the wider face, the shorter nose, the left smile (the default
  // priors shrink weakly observed shapes toward 0: face_width 0.4 came out 0.08).
  EXPECT_GT(f.face.weights.at("face_width"), 0.05);
  EXPECT_LT(f.face.weights.at("nose_length"), 0.0);
  EXPECT_GT(f.face.weights.at("AU12_L"), f.face.weights.at("AU12_R") + 0.1);
  // With weak priors the truth itself comes back, to the noise's effect (weaker still, the 1.5 px
  // noise is fitted: AU12_L came out 0.76 at 0.001).
  FitAnnotationOptions weak;
  weak.identity_prior = weak.expression_prior = 0.02;
  const FittedAnnotation g = fit(posed_points(default_template()), kWidth, kHeight, weak);
  for (const auto& [name, w] : Weights{{"face_width", 0.4}, {"nose_length", -0.3}, {"AU12_L", 0.5}, {"AU26", 0.3}, {"AU4_R", 0.2}}) {
    std::cout << "[fit-annotation] " << name << ": true " << w << ", default priors " << f.face.weights.at(name) << ", weak priors "
              << g.face.weights.at(name) << "\n";
  }
  EXPECT_NEAR(g.face.weights.at("face_width"), 0.4, 0.15);
  EXPECT_NEAR(g.face.weights.at("AU12_L"), 0.5, 0.15);
}

TEST(FitAnnotation, PriorsAreRelativeToTheFaceSoResolutionDoesNotMatter) {
  // Twice the resolution: pixel centres map as x' = 2 x + 0.5, the image is 2W x 2H, the focal
  // doubles with it. The residuals double and so does face_px, hence every prior: the same optimum.
  const Eigen::MatrixX2d pts = posed_points(default_template());
  const FittedAnnotation a = fit(pts, kWidth, kHeight);
  const FittedAnnotation b = fit((2 * pts).array() + 0.5, 2 * kWidth, 2 * kHeight);
  EXPECT_NEAR(b.face_px, 2 * a.face_px, 1e-9 * a.face_px);
  EXPECT_NEAR(b.fit_rms_px, 2 * a.fit_rms_px, 1e-4 * a.fit_rms_px);
  for (const auto& [name, w] : a.face.weights) EXPECT_NEAR(b.face.weights.at(name), w, 1e-4) << name;
  const auto x = fit_metrics::head_angles(a.face.pose), y = fit_metrics::head_angles(b.face.pose);
  EXPECT_NEAR(x.pitch, y.pitch, 1e-3);
  EXPECT_NEAR(x.yaw, y.yaw, 1e-3);
  EXPECT_NEAR(x.roll, y.roll, 1e-3);
}

TEST(FitAnnotation, TheFitOfAMirroredFaceIsTheMirroredFit) {
  const FaceTemplate& t = default_template();
  const Eigen::MatrixX2d pts = posed_points(t);
  const FittedAnnotation a = fit(pts, kWidth, kHeight);
  const FittedAnnotation b = fit(fit_metrics::mirror_points68(pts, kWidth, fit_metrics::ibug68_mirror(t)), kWidth, kHeight);
  const fit_metrics::MirrorGap g = fit_metrics::mirror_gap(a.face.pose, a.face.weights, b.face.pose, b.face.weights, fit_metrics::shape_groups(t));
  EXPECT_LT(g.pitch, 1e-3);
  EXPECT_LT(g.yaw, 1e-3);
  EXPECT_LT(g.roll, 1e-3);
  EXPECT_LT(g.identity, 1e-4) << g.identity_shape;
  EXPECT_LT(g.expression, 1e-4);
  EXPECT_NEAR(a.fit_rms_px, b.fit_rms_px, 1e-6);
  EXPECT_GT(std::abs(fit_metrics::head_angles(a.face.pose).yaw), 5.0) << "the test face is turned";
}

TEST(FitAnnotation, EachPriorPullsItsOwnGroup) {
  const Eigen::MatrixX2d pts = posed_points(default_template());
  FitAnnotationOptions o;
  o.identity_prior = 1e3;
  const FittedAnnotation a = fit(pts, kWidth, kHeight, o);
  EXPECT_LT(group_max(a.face.weights, schema::BlendshapeGroup::kAnthropometric), 1e-3);
  EXPECT_GT(group_max(a.face.weights, schema::BlendshapeGroup::kExpression), 0.1);
  o = {};
  o.expression_prior = 1e3;
  const FittedAnnotation b = fit(pts, kWidth, kHeight, o);
  EXPECT_LT(group_max(b.face.weights, schema::BlendshapeGroup::kExpression), 1e-3);
  EXPECT_GT(group_max(b.face.weights, schema::BlendshapeGroup::kAnthropometric), 0.05);
  // Weaker priors fit the points more closely.
  o = {};
  const FittedAnnotation c = fit(pts, kWidth, kHeight, o);
  o.identity_prior = o.expression_prior = 0.01;
  const FittedAnnotation d = fit(pts, kWidth, kHeight, o);
  EXPECT_LT(d.fit_rms_px, c.fit_rms_px);
}

TEST(FitAnnotation, AWarmStartSolvesTheExpressionsAndHoldsTheIdentity) {
  const Eigen::MatrixX2d pts = posed_points(default_template());
  const FittedAnnotation cold = fit(pts, kWidth, kHeight);
  FitAnnotationOptions o;
  o.initial_pose = cold.face.pose;
  o.initial_weights = cold.face.weights;
  o.pose_stage = false;
  o.anthropometric = false;
  o.max_iterations = 10;
  const FittedAnnotation warm = fit(pts, kWidth, kHeight, o);
  ASSERT_EQ(warm.stages.size(), 1u);
  const auto groups = fit_metrics::shape_groups(default_template());
  for (const std::string& s : warm.stages[0].solved) EXPECT_EQ(groups.at(s), schema::BlendshapeGroup::kExpression) << s;
  for (const auto& [name, w] : cold.face.weights) {
    if (groups.at(name) != schema::BlendshapeGroup::kAnthropometric) continue;
    EXPECT_EQ(warm.face.weights.at(name), w) << name;
  }
  EXPECT_LE(warm.fit_rms_px, cold.fit_rms_px + 0.05);
}

TEST(FitAnnotation, BadOptionsAndInputsAreRefusedNamingTheField) {
  const FaceTemplate& t = default_template();
  const std::vector<SparsePoint> pts = ibug68_points(t, posed_points(t)).value();
  const auto field = [&](const FaceTemplate& tt, const std::vector<SparsePoint>& p, const FitAnnotationOptions& o) {
    auto f = fit_annotation(tt, p, kWidth, kHeight, o);
    return f ? std::string("<ok>") : f.error().field();
  };
  FitAnnotationOptions o;
  o.identity_prior = -1;
  EXPECT_EQ(field(t, pts, o), "options.identity_prior");
  o = {};
  o.expression_prior = std::nan("");
  EXPECT_EQ(field(t, pts, o), "options.expression_prior");
  o = {};
  o.function_tolerance = 0;
  EXPECT_EQ(field(t, pts, o), "options.function_tolerance");
  std::vector<SparsePoint> bad = pts;
  bad[3].pixel.x() = std::nan("");
  EXPECT_EQ(field(t, bad, {}), "points[3].pixel");
  EXPECT_EQ(field(t, {}, {}), "points");
  FaceTemplate broken = t;
  broken.triangles(5, 1) = t.vertex_count();
  EXPECT_EQ(field(broken, pts, {}), "template.triangles");
}

}  // namespace
}  // namespace avateer::face
