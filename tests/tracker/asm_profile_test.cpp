// Profile sampling, the pyramid, the face region and the iBUG 68 tables (asm_core/profile.h),
// on hand-computable images.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "avateer/asm_core/profile.h"

namespace avateer::asm_core {
namespace {

cv::Mat vertical_step(int width, int height, int edge_x, float low, float high) {
  cv::Mat m(height, width, CV_32F, cv::Scalar(low));
  m(cv::Rect(edge_x, 0, width - edge_x, height)).setTo(high);
  return m;
}

TEST(AsmProfile, AVerticalStepGivesAProfilePeakedAtTheCentreAlongX) {
  const cv::Mat img = vertical_step(40, 30, 20, 0, 100);  // columns 0..19 dark, 20.. bright
  ProfileLevel level;
  level.half_length = 3;
  // Halfway between columns 19 and 20: d_0 = (I(20.5) - I(18.5)) / 2 = 50, d_+-1 = 25, else 0.
  const Eigen::VectorXd g = sample_descriptor(img, ProfileKind::kNormal1d, level, {19.5, 15}, {1, 0});
  ASSERT_EQ(g.size(), 7);
  Eigen::VectorXd expected(7);
  expected << 0, 0, 0.25, 0.5, 0.25, 0, 0;
  EXPECT_LT((g - expected).cwiseAbs().maxCoeff(), 1e-6) << g.transpose();
  // Along the edge (the normal pointing in y) nothing changes: all zeros, finite.
  const Eigen::VectorXd flat = sample_descriptor(img, ProfileKind::kNormal1d, level, {19.5, 15}, {0, 1});
  EXPECT_LT(flat.cwiseAbs().maxCoeff(), 1e-12);
  // The normal reversed reverses the profile and flips its sign.
  const Eigen::VectorXd back = sample_descriptor(img, ProfileKind::kNormal1d, level, {19.5, 15}, {-1, 0});
  EXPECT_LT((back + g.reverse()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(AsmProfile, TheNormalOfAHorizontalContourIsVertical) {
  LandmarkInfo info;
  info.neighbours = {{0, 1}, {0, 2}, {1, 2}, {-1, -1}};
  info.model_normals = Eigen::MatrixX2d::Zero(4, 2);
  info.model_normals.row(3) << 1, 0;
  Eigen::MatrixX2d shape(4, 2);
  shape << 0, 5, 1, 5, 2, 5, 1, 8;
  const std::vector<ProfileKind> kinds(4, ProfileKind::kNormal1d);
  Eigen::MatrixX2d dirs;
  landmark_directions(info, kinds, shape, numerics::Similarity2d{}, dirs);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(dirs(i, 0), 0, 1e-15);
    EXPECT_NEAR(dirs(i, 1), 1, 1e-15);  // n = (-t.y, t.x): down in the image for a left-to-right contour
  }
  EXPECT_NEAR(dirs(3, 0), 1, 1e-15);  // the model normal under the identity pose
  // A pose turned 90 degrees (and scaled) turns the model normal and a patch's axis with it.
  const numerics::Similarity2d turned{0, 2, {3, 4}};
  std::vector<ProfileKind> mixed = kinds;
  mixed[0] = ProfileKind::kPatch2d;
  landmark_directions(info, mixed, shape, turned, dirs);
  EXPECT_NEAR(dirs(3, 0), 0, 1e-15);
  EXPECT_NEAR(dirs(3, 1), 1, 1e-15);
  EXPECT_NEAR(dirs(0, 0), 0, 1e-15);
  EXPECT_NEAR(dirs(0, 1), 1, 1e-15);
}

TEST(AsmProfile, APointOnLevelZeroIsAtPOverTwoToTheLOnLevelL) {
  // A smooth blob centred on (40, 24): its intensity centroid on level l is (40, 24) / 2^l.
  cv::Mat img(96, 128, CV_8UC1);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const double r2 = (x - 40.0) * (x - 40.0) + (y - 24.0) * (y - 24.0);
      img.at<uchar>(y, x) = static_cast<uchar>(std::lround(250 * std::exp(-r2 / (2 * 36.0))));
    }
  }
  Result<Pyramid> p = build_pyramid(img, 4);
  ASSERT_TRUE(p) << p.error().message();
  ASSERT_EQ(p->level_count(), 4);
  for (int l = 0; l < 4; ++l) {
    const cv::Mat& m = p->levels[static_cast<std::size_t>(l)];
    EXPECT_EQ(m.type(), CV_32FC1);
    EXPECT_EQ(m.cols, (128 + (1 << l) - 1) >> l);
    cv::Moments mo = cv::moments(m);
    EXPECT_NEAR(mo.m10 / mo.m00, 40.0 * level_scale(l), 0.02) << "level " << l;
    EXPECT_NEAR(mo.m01 / mo.m00, 24.0 * level_scale(l), 0.02) << "level " << l;
  }
  EXPECT_DOUBLE_EQ(level_scale(3), 0.125);
  EXPECT_FALSE(build_pyramid(cv::Mat(), 3));
  EXPECT_FALSE(build_pyramid(img, 0));
}

TEST(AsmProfile, CandidatesEqualDescriptorsSampledAtTheirOffsets) {
  cv::Mat noise(64, 64, CV_8UC1);
  cv::RNG(5).fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2);
  const cv::Mat img = build_pyramid(noise, 1)->levels[0];
  ProfileLevel level;
  level.half_length = 3;
  level.patch_half_size = 2;
  const Eigen::Vector2d p(30.3, 31.7), u(std::cos(0.4), std::sin(0.4));
  for (ProfileKind kind : {ProfileKind::kNormal1d, ProfileKind::kPatch2d}) {
    ProfileSampler s;
    s.sample(img, kind, level, p, u, 3);
    ASSERT_EQ(s.candidate_count(), kind == ProfileKind::kNormal1d ? 7 : 49);
    EXPECT_EQ(s.descriptor(0).size(), descriptor_size(kind, level));
    for (int c = 0; c < s.candidate_count(); ++c) {
      const Eigen::VectorXd direct = sample_descriptor(img, kind, level, p + s.image_offset(c), u);
      EXPECT_LT((direct - s.descriptor(c)).cwiseAbs().maxCoeff(), 1e-9) << "candidate " << c;
      EXPECT_NEAR(s.descriptor(c).cwiseAbs().sum(), 1.0, 1e-6);  // L1-normalised
    }
  }
  EXPECT_EQ(descriptor_size(ProfileKind::kPatch2d, level), 50);
}

TEST(AsmProfile, MahalanobisWithTheIdentityIsTheSquaredDistance) {
  ProfileModel m;
  m.mean = Eigen::Vector3d(1, 2, 3);
  m.inv_covariance = Eigen::Matrix3d::Identity();
  Eigen::VectorXd scratch;
  EXPECT_DOUBLE_EQ(mahalanobis(m, Eigen::Vector3d(1, 4, 0), scratch), 13.0);
  m.inv_covariance(1, 1) = 0.25;
  EXPECT_DOUBLE_EQ(mahalanobis(m, Eigen::Vector3d(1, 4, 0), scratch), 10.0);
}

TEST(AsmProfile, TheFaceRegionHasTheModelsFaceSize) {
  cv::Mat img(400, 600, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::circle(img, cv::Point(420, 180), 6, cv::Scalar(255, 255, 255), cv::FILLED);
  RegionScratch scratch;
  cv::Mat region;
  // A face of radius 256 around (400, 200) seen at radius 64: a quarter, through two pyrDowns.
  Result<FaceRegion> r = extract_face_region(img, {400, 200}, 256, 64, scratch, region);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_DOUBLE_EQ(r->scale, 0.25);
  EXPECT_EQ(region.cols, region_side(64));
  EXPECT_EQ(region.type(), CV_8UC1);
  const double c = 0.5 * (region_side(64) - 1);
  Eigen::MatrixX2d centre(1, 2);
  centre << 400, 200;
  EXPECT_LT((r->to_region(centre).row(0) - Eigen::RowVector2d(c, c)).norm(), 1e-9);
  EXPECT_LT((r->to_image(r->to_region(centre)) - centre).norm(), 1e-9);
  // The dot at (420, 180) lands at its mapped position.
  cv::Mat f;
  region.convertTo(f, CV_32F);
  const cv::Moments mo = cv::moments(f);
  Eigen::MatrixX2d dot(1, 2);
  dot << 420, 180;
  const Eigen::RowVector2d at = r->to_region(dot).row(0);
  EXPECT_NEAR(mo.m10 / mo.m00, at.x(), 0.1);
  EXPECT_NEAR(mo.m01 / mo.m00, at.y(), 0.1);
  EXPECT_FALSE(extract_face_region(img, {400, 200}, 0, 64, scratch, region));
  EXPECT_FALSE(extract_face_region(cv::Mat(), {400, 200}, 10, 64, scratch, region));
}

TEST(AsmProfile, Ibug68TablesAreConsistent) {
  const LandmarkInfo info = ibug68_landmark_info();
  ASSERT_EQ(info.mirror.size(), 68u);
  ASSERT_EQ(info.neighbours.size(), 68u);
  for (int i = 0; i < 68; ++i) {
    const auto nb = info.neighbours[static_cast<std::size_t>(i)];
    EXPECT_NE(nb[0], nb[1]) << i;
    EXPECT_TRUE(nb[0] == i - 1 || nb[0] == i || nb[1] == i + 1 || nb[1] == i) << i;
    EXPECT_EQ(info.mirror[static_cast<std::size_t>(info.mirror[static_cast<std::size_t>(i)])], i);
  }
  // Closed loops: the eye's first point follows its last.
  EXPECT_EQ(info.neighbours[36][0], 41);
  EXPECT_EQ(info.neighbours[41][1], 36);
  EXPECT_EQ(info.neighbours[48][0], 59);
  EXPECT_EQ(info.neighbours[60][0], 67);
  // Open chains: the jaw's ends use themselves.
  EXPECT_EQ(info.neighbours[0][0], 0);
  EXPECT_EQ(info.neighbours[16][1], 16);
  EXPECT_EQ(info.neighbours[17][0], 17);
  // Mirror partners' contours run in opposite directions, so their normals mirror each other.
  for (int i = 0; i < 68; ++i) {
    if (i >= 27 && i <= 30) continue;  // the nose bridge: on the midline and vertical
    const int m = info.mirror[static_cast<std::size_t>(i)];
    const auto nb = info.neighbours[static_cast<std::size_t>(i)];
    const auto nm = info.neighbours[static_cast<std::size_t>(m)];
    EXPECT_EQ(info.mirror[static_cast<std::size_t>(nb[0])], nm[1]) << i;
    EXPECT_EQ(info.mirror[static_cast<std::size_t>(nb[1])], nm[0]) << i;
  }
}

}  // namespace
}  // namespace avateer::asm_core
