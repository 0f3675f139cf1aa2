// The Ceres fit on the real shape set of the default template (not only on fit_sparse_test.cpp's
// synthetic face): a known pose and known weights of a linearly independent subset of its
// generated shapes are recovered from their own projection to within 1e-3, with the prior off and
// with a weak prior on, through a pinhole and a weak-perspective camera.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <iostream>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

// One shape per region and family: brows, lids, lip corner, jaw, and three of identity.
const Weights kTrue = {{"AU2_L", 0.4},      {"AU45_R", 0.3},      {"AU12_L", 0.6},      {"AU26", 0.35},
                       {"face_width", 0.5}, {"nose_width", -0.4}, {"brow_height", 0.25}};

schema::Camera camera_of(schema::CameraModel m) {
  schema::Camera c;
  c.model = m;
  c.focal_px = m == schema::CameraModel::kPinhole ? 900 : 2500;
  c.principal_px = {319.5, 239.5};
  return c;
}

schema::Pose true_pose(schema::CameraModel m) {
  schema::Pose p;
  p.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.12, Eigen::Vector3d::UnitX()) *
               Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ());
  p.translation = {0.01, -0.015, m == schema::CameraModel::kPinhole ? -0.6 : 0.0};
  return p;
}

FitOptions options(bool prior) {
  FitOptions o;
  for (const auto& [name, value] : kTrue) o.shapes.push_back(name);
  o.prior.enabled = prior;
  o.prior.strength_px = 0.1;
  return o;
}

// Every second vertex as an observation.
std::vector<SparsePoint> observe(const FaceTemplate& t, const schema::Pose& pose, const schema::Camera& cam) {
  const Projection p = project(evaluate_shape(t, kTrue).value(), pose, cam);
  std::vector<SparsePoint> pts;
  for (int v = 0; v < t.vertex_count(); v += 2) pts.push_back({v, p.pixels.row(v).transpose(), 1.0});
  return pts;
}

TEST(FitDefaultTemplate, ChosenShapesAreLinearlyIndependent) {
  const FaceTemplate t = generate_default_template();
  Eigen::MatrixXd a(3 * t.vertex_count(), static_cast<Eigen::Index>(kTrue.size()));
  int k = 0;
  for (const auto& [name, value] : kTrue) {
    const Eigen::MatrixX3d d = evaluate_shape(t, {{name, 1.0}}).value() - t.neutral;
    a.col(k++) = Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(d).data(), d.size());
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a);
  const Eigen::VectorXd s = svd.singularValues();
  EXPECT_GT(s(s.size() - 1) / s(0), 1e-2) << "condition of the shape subset: " << s.transpose();
}

TEST(FitDefaultTemplate, RecoversPoseAndWeightsPriorsOffAndOn) {
  const FaceTemplate t = generate_default_template();
  for (auto model : {schema::CameraModel::kPinhole, schema::CameraModel::kWeakPerspective}) {
    for (bool prior : {false, true}) {
      SCOPED_TRACE(std::string(model == schema::CameraModel::kPinhole ? "pinhole" : "weak") + (prior ? ", prior 0.1 px" : ", prior off"));
      const schema::Camera cam = camera_of(model);
      const schema::Pose pose = true_pose(model);
      auto r = fit_sparse(t, observe(t, pose, cam), cam, options(prior));
      ASSERT_TRUE(r) << r.error().message();
      EXPECT_TRUE(r->converged) << r->report();
      double weight_error = 0;
      for (const auto& [name, value] : kTrue) weight_error = std::max(weight_error, std::abs(r->weights.at(name) - value));
      const double rotation_error = r->pose.rotation.angularDistance(pose.rotation);
      const double translation_error = (r->pose.translation - pose.translation).cwiseAbs().maxCoeff();
      const double scale_error = std::abs(r->pose.scale - pose.scale) / pose.scale;
      std::cout << "[fit-default-template] " << (model == schema::CameraModel::kPinhole ? "pinhole" : "weak") << (prior ? ", prior" : ", no prior")
                << ": rotation " << rotation_error << " rad, translation " << translation_error << " m, scale " << scale_error << ", weights "
                << weight_error << "; " << r->report() << "\n";
      EXPECT_LT(rotation_error, 1e-3);
      EXPECT_LT(translation_error, 1e-3);
      EXPECT_LT(scale_error, 1e-3);
      EXPECT_LT(weight_error, 1e-3);
    }
  }
}

}  // namespace
}  // namespace avateer::face
