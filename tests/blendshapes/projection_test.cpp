// Projection equals cv::projectPoints, and the y-up -> y-down convention holds.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "avateer/blendshapes/projection.h"
// OpenCV's Eigen bridge needs Eigen first.
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace avateer::face {
namespace {

schema::Pose some_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  schema::Pose p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
  p.translation = {0.05 * u(rng), 0.05 * u(rng), -0.6 + 0.1 * u(rng)};
  p.scale = 1.0 + 0.2 * u(rng);
  return p;
}

TEST(Projection, EqualsOpenCvProjectPoints) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixX3d pts(300, 3);
    for (int i = 0; i < pts.rows(); ++i) pts.row(i) << u(rng), u(rng), u(rng);
    const schema::Pose pose = some_pose(rng);
    schema::Camera cam;
    cam.focal_px = 900 + 100 * u(rng);
    cam.principal_px = {319.5, 239.5};
    const Projection ours = project(pts, pose, cam);

    // OpenCV: camera axes x right, y down, z forward = ours with y and z negated. Fold the flip and
    // the scale into rvec/tvec: X_cv = F (s R p + t), F = diag(1, -1, -1).
    const Eigen::Matrix3d f = Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Eigen::Matrix3d r_cv = f * pose.rotation.toRotationMatrix();
    const Eigen::Vector3d t_cv = f * pose.translation;
    cv::Mat r_mat, rvec, tvec;
    cv::eigen2cv(r_cv, r_mat);
    cv::Rodrigues(r_mat, rvec);
    cv::eigen2cv(t_cv, tvec);
    std::vector<cv::Point3d> obj;
    for (int i = 0; i < pts.rows(); ++i) obj.emplace_back(pts(i, 0) * pose.scale, pts(i, 1) * pose.scale, pts(i, 2) * pose.scale);
    const cv::Matx33d k(cam.focal_px, 0, cam.principal_px.x(), 0, cam.focal_px, cam.principal_px.y(), 0, 0, 1);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, rvec, tvec, k, cv::noArray(), img);
    for (int i = 0; i < pts.rows(); ++i) {
      ASSERT_NEAR(ours.pixels(i, 0), img[i].x, 1e-6) << i;
      ASSERT_NEAR(ours.pixels(i, 1), img[i].y, 1e-6) << i;
      EXPECT_TRUE(ours.in_front[i]);
    }
  }
}

TEST(Projection, TemplateUpIsImageUp) {
  // A frontal face 0.5 m in front of the camera: the point above the centre (+Y) projects to a
  // SMALLER image y (higher in the image), the point on the viewer's right (+X) to a larger x.
  Eigen::MatrixX3d pts(3, 3);
  pts << 0, 0, 0,  // centre
      0, 0.1, 0,   // up
      0.1, 0, 0;   // viewer's right
  schema::Pose pose;
  pose.translation = {0, 0, -0.5};
  schema::Camera cam;
  cam.focal_px = 500;
  cam.principal_px = {320, 240};
  const Projection p = project(pts, pose, cam);
  EXPECT_DOUBLE_EQ(p.pixels(0, 0), 320);
  EXPECT_DOUBLE_EQ(p.pixels(0, 1), 240);
  EXPECT_DOUBLE_EQ(p.pixels(1, 1), 240 - 500 * 0.1 / 0.5);  // 140: up in the image
  EXPECT_DOUBLE_EQ(p.pixels(2, 0), 320 + 500 * 0.1 / 0.5);  // 420: right in the image
}

TEST(Projection, BehindTheCameraIsFlagged) {
  Eigen::MatrixX3d pts(2, 3);
  pts << 0, 0, -1, 0, 0, 1;
  const Projection p = project(pts, schema::Camera{});
  EXPECT_TRUE(p.in_front[0]);
  EXPECT_FALSE(p.in_front[1]);
}

TEST(Projection, WeakPerspectiveIgnoresDepth) {
  Eigen::MatrixX3d pts(2, 3);
  pts << 0.1, 0.2, -5, 0.1, 0.2, 3;
  schema::Camera cam;
  cam.model = schema::CameraModel::kWeakPerspective;
  cam.focal_px = 1000;
  cam.principal_px = {50, 60};
  const Projection p = project(pts, cam);
  EXPECT_DOUBLE_EQ(p.pixels(0, 0), 150);
  EXPECT_DOUBLE_EQ(p.pixels(0, 1), -140);
  EXPECT_EQ(p.pixels.row(0), p.pixels.row(1));
}

}  // namespace
}  // namespace avateer::face
