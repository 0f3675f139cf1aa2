// Flip augmentation (trainer/flip.h) and the iBUG 68 mirror table.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>

#include "avateer/asm_core/profile.h"
#include "avateer/trainer/flip.h"

namespace avateer::trainer {
namespace {

TEST(TrainFlip, Ibug68MirrorIsAnInvolutionWithTheMidlineFixed) {
  const std::vector<int> m = asm_core::ibug68_mirror();
  ASSERT_TRUE(check_mirror(m, 68));
  for (int i : {8, 27, 28, 29, 30, 33, 51, 57, 62, 66}) EXPECT_EQ(m[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(m[36], 45);
  EXPECT_EQ(m[0], 16);
  EXPECT_EQ(m[48], 54);
  int fixed = 0;
  for (int i = 0; i < 68; ++i) fixed += m[static_cast<std::size_t>(i)] == i;
  EXPECT_EQ(fixed, 10);
}

TEST(TrainFlip, FlippingTwiceIsTheIdentity) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 99);
  TrainingSample s;
  s.image = cv::Mat(60, 100, CV_8UC3);
  cv::RNG(6).fill(s.image, cv::RNG::UNIFORM, 0, 255);
  s.shape.resize(68, 2);
  for (int i = 0; i < 68; ++i) s.shape.row(i) << u(rng), u(rng) * 0.6;
  const std::vector<int> m = asm_core::ibug68_mirror();
  Result<TrainingSample> once = flip_sample(s, m);
  ASSERT_TRUE(once) << once.error().message();
  Result<TrainingSample> twice = flip_sample(*once, m);
  ASSERT_TRUE(twice);
  EXPECT_LT((twice->shape - s.shape).cwiseAbs().maxCoeff(), 1e-12);  // (W-1) - ((W-1) - x), rounded
  EXPECT_EQ(cv::norm(twice->image, s.image, cv::NORM_INF), 0.0);
  // x' = W - 1 - x of the partner; the pixel under a landmark moves with it.
  EXPECT_DOUBLE_EQ(once->shape(36, 0), 99 - s.shape(45, 0));
  EXPECT_DOUBLE_EQ(once->shape(36, 1), s.shape(45, 1));
  EXPECT_EQ(once->image.at<cv::Vec3b>(10, 99 - 7), s.image.at<cv::Vec3b>(10, 7));
}

TEST(TrainFlip, RefusesABrokenMirrorTable) {
  std::vector<int> m = asm_core::ibug68_mirror();
  m[0] = 15;
  Status s = check_mirror(m, 68);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("involution"), std::string::npos) << s.error().message();
  EXPECT_FALSE(check_mirror(asm_core::ibug68_mirror(), 67));
}

}  // namespace
}  // namespace avateer::trainer
