// The regression search's pieces (asm_core/cascade.h): the HAT descriptor, the update basis, the
// normalised frame, the fitter's state and update, and the Searcher's use of a cascade model.
// Trained cascades are judged in tests/trainer/train_cascade_*.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "avateer/asm_core/cascade.h"
#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/asm_core/search.h"

namespace avateer::asm_core {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kN = 12;

// A ring of 12 points (unit RMS radius) with one mode (an ellipse's aspect) and a 2-stage cascade
// of zero regressors reading 4 landmarks.
AsmModel ring_cascade_model() {
  AsmModel m;
  Eigen::VectorXd mean(2 * kN), mode(2 * kN);
  for (int i = 0; i < kN; ++i) {
    const double t = 2 * kPi * i / kN;
    mean[2 * i] = std::cos(t), mean[2 * i + 1] = std::sin(t);
    mode[2 * i] = std::cos(t), mode[2 * i + 1] = -std::sin(t);
  }
  m.shape.mean = mean;
  m.shape.eigenvectors = mode.normalized();
  m.shape.eigenvalues = Eigen::VectorXd::Constant(1, 0.01);
  m.landmarks.mirror.resize(kN);
  for (int i = 0; i < kN; ++i) m.landmarks.mirror[static_cast<std::size_t>(i)] = (kN + 6 - i) % kN;
  m.landmarks.neighbours.assign(kN, {-1, -1});
  m.landmarks.model_normals = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(mean.data(), kN, 2);
  m.landmarks.weights = Eigen::VectorXd::Ones(kN);
  m.box = {"shape_bounds", 0, 0, 0.35};
  RegressionCascade c;
  c.feature_landmarks = {0, 3, 6, 9};
  c.hat = {2, 4};
  const Eigen::Index u = update_count(m.shape);
  for (int s = 0; s < 2; ++s) c.stages.push_back({24.0 + 8 * s, 0.4, Eigen::MatrixXf::Zero(4 * 16 + 1, u)});
  m.cascade = c;
  return m;
}

TEST(AsmCascade, HatOfAVerticalEdgeSitsInTheHorizontalGradientBins) {
  cv::Mat img(64, 64, CV_8UC1, cv::Scalar(20));
  img.colRange(32, 64).setTo(200);  // bright on the right: gradient +x, direction 0
  cv::Mat gx, gy, mag, dir;
  cv::Sobel(img, gx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(img, gy, CV_32F, 0, 1, 1, 0.5);
  cv::cartToPolar(gx, gy, mag, dir, false);
  const HatLayout layout{2, 8};
  std::vector<float> d(static_cast<std::size_t>(layout.size()));
  hat_descriptor(mag, dir, layout, Eigen::Vector2d(31.5, 31.5), 10, d.data());
  double norm = 0, bin0 = 0;
  for (int k = 0; k < layout.size(); ++k) {
    norm += d[static_cast<std::size_t>(k)] * d[static_cast<std::size_t>(k)];
    if (k % 8 == 0 || k % 8 == 7) bin0 += d[static_cast<std::size_t>(k)] * d[static_cast<std::size_t>(k)];
  }
  EXPECT_NEAR(norm, 1.0, 1e-5);
  EXPECT_GT(bin0 / norm, 0.95);  // direction 0 (and its neighbour across the wrap)
  for (float v : d) EXPECT_LE(v, 1.0f + 1e-6f);

  // A flat image: no gradient, all zeros (not NaN).
  cv::Mat flat_mag = cv::Mat::zeros(64, 64, CV_32F), flat_dir = cv::Mat::zeros(64, 64, CV_32F);
  hat_descriptor(flat_mag, flat_dir, layout, Eigen::Vector2d(31, 31), 10, d.data());
  for (float v : d) EXPECT_EQ(v, 0.0f);
  // A patch wholly outside the image reads nothing.
  hat_descriptor(mag, dir, layout, Eigen::Vector2d(-100, -100), 10, d.data());
  for (float v : d) EXPECT_EQ(v, 0.0f);
}

TEST(AsmCascade, HatTurnsWithTheGradient) {
  // The same edge turned by 90 degrees (bright below: gradient +y, direction pi/2 in y-down axes).
  cv::Mat img(64, 64, CV_8UC1, cv::Scalar(20));
  img.rowRange(32, 64).setTo(200);
  cv::Mat gx, gy, mag, dir;
  cv::Sobel(img, gx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(img, gy, CV_32F, 0, 1, 1, 0.5);
  cv::cartToPolar(gx, gy, mag, dir, false);
  const HatLayout layout{1, 8};
  std::vector<float> d(8);
  hat_descriptor(mag, dir, layout, Eigen::Vector2d(31.5, 31.5), 10, d.data());
  EXPECT_GT(d[2], 0.9f);  // bin 2 of 8 = pi / 2
}

TEST(AsmCascade, UpdateTowardIsTheInverseOfTheUpdate) {
  const AsmModel m = ring_cascade_model();
  auto f = CascadeFitter::create(m);
  ASSERT_TRUE(f) << f.error().message();
  ASSERT_EQ(f->update_count(), 5);
  const numerics::Similarity2d pose{40 * std::cos(0.2), 40 * std::sin(0.2), {100, 90}};
  const numerics::Similarity2d target{44 * std::cos(0.25), 44 * std::sin(0.25), {103, 88}};
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(1, 0.05), target_b = Eigen::VectorXd::Constant(1, -0.1);
  const Eigen::VectorXd u = update_toward(pose, b, target, target_b);
  f->set_state(pose, b);
  f->update(u);
  EXPECT_NEAR(f->pose().a, target.a, 1e-9);
  EXPECT_NEAR(f->pose().b, target.b, 1e-9);
  EXPECT_LT((f->pose().t - target.t).norm(), 1e-9);
  EXPECT_NEAR(f->b()[0], -0.1, 1e-12);
  // The shape is the state's: pose(mean + P b).
  Eigen::VectorXd z = m.shape.mean + m.shape.eigenvectors * f->b();
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(f->shape()(i, 0), target.a * z[2 * i] - target.b * z[2 * i + 1] + target.t.x(), 1e-9);
    EXPECT_NEAR(f->shape()(i, 1), target.b * z[2 * i] + target.a * z[2 * i + 1] + target.t.y(), 1e-9);
  }
  // b is clamped to +-clamp_sigmas sqrt(lambda) = 3 * 0.1, and a collapsing similarity is limited.
  Eigen::VectorXd big = Eigen::VectorXd::Zero(5);
  big[0] = -5;
  big[4] = 10;
  f->update(big);
  EXPECT_NEAR(f->b()[0], 0.3, 1e-12);
  EXPECT_NEAR(f->pose().scale(), 0.5 * target.scale(), 1e-9);
  EXPECT_NEAR(update_similarity(big).a, 0.5, 1e-12);
}

TEST(AsmCascade, FrameMapsThePoseOfTheMeanToTheCanvasCentre) {
  const AsmModel m = ring_cascade_model();
  const CascadeStage& st = m.cascade->stages[0];
  const int half = frame_half_side(m.shape, st);
  EXPECT_EQ(half, static_cast<int>(std::ceil((1.0 + kFrameMargin + st.patch_half) * st.frame_radius)));
  const numerics::Similarity2d pose{50 * std::cos(0.3), 50 * std::sin(0.3), {200, 150}};
  const numerics::Similarity2d f = image_to_frame(pose, st, half);
  // The mean's point 0 (1, 0) goes to (half + R, half) whatever the pose.
  const Eigen::Vector2d p = pose.linear() * Eigen::Vector2d(1, 0) + pose.t;
  const Eigen::Vector2d q = f.linear() * p + f.t;
  EXPECT_NEAR(q.x(), half + st.frame_radius, 1e-9);
  EXPECT_NEAR(q.y(), half, 1e-9);
}

TEST(AsmCascade, ZeroRegressorsKeepTheConformedStart) {
  const AsmModel m = ring_cascade_model();
  auto f = CascadeFitter::create(m);
  ASSERT_TRUE(f) << f.error().message();
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar(90, 100, 110));
  cv::circle(img, {100, 100}, 40, cv::Scalar(200, 200, 200), -1);
  FaceBox box{60, 60, 80, 80};
  const Eigen::MatrixX2d start = place_in_box(m, box);
  ASSERT_TRUE(f->set_image(img, Eigen::Vector2d(100, 100), 28).ok());
  ASSERT_TRUE(f->start(start));
  const Eigen::MatrixX2d before = f->shape();
  EXPECT_LT((before - start).cwiseAbs().maxCoeff(), 1e-9);  // the mean is in the model
  f->run();
  EXPECT_LT((f->shape() - before).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(f->quality(), 1.0);  // no off-face test
  std::vector<float> phi(static_cast<std::size_t>(f->descriptor_size()));
  f->describe(1, phi.data());
  EXPECT_EQ(f->canvas().cols, 2 * frame_half_side(m.shape, m.cascade->stages[1]) + 1);
}

TEST(AsmCascade, UpdateMovesInTheFacesOwnFrame) {
  const AsmModel m = ring_cascade_model();
  auto f = CascadeFitter::create(m);
  ASSERT_TRUE(f);
  const numerics::Similarity2d pose{0, 40, {100, 100}};  // the face turned by 90 degrees, 40 px per model unit
  f->set_state(pose, Eigen::VectorXd::Zero(1));
  // tx = 0.25 model units along the face's own x axis: 10 px along the image's y axis here.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(f->update_count());
  u[2] = 0.25;
  f->update(u);
  EXPECT_NEAR(f->shape().col(0).mean(), 100, 1e-9);
  EXPECT_NEAR(f->shape().col(1).mean(), 110, 1e-9);
}

TEST(AsmCascade, SearcherRunsTheCascadeAndRefusesThePyramid) {
  const AsmModel m = ring_cascade_model();
  auto s = Searcher::create(m);
  ASSERT_TRUE(s) << s.error().message();
  cv::Mat img(200, 200, CV_8UC1, cv::Scalar(100));
  ASSERT_TRUE(s->fit(img, FaceBox{60, 60, 80, 80}).ok());
  EXPECT_EQ(s->result().shape.rows(), kN);
  EXPECT_EQ(s->result().iterations, (std::vector<int>{1, 1}));
  EXPECT_EQ(s->result().quality, 1.0);
  const Eigen::MatrixX2d prev = s->result().shape;
  ASSERT_TRUE(s->fit_from(img, prev).ok());
  EXPECT_LT((s->result().shape - prev).cwiseAbs().maxCoeff(), 1e-9);
  Pyramid p;
  p.levels.push_back(cv::Mat::zeros(10, 10, CV_32F));
  EXPECT_FALSE(s->fit_pyramid(p, prev, 0).ok());
  // Bad images are errors, not crashes.
  EXPECT_FALSE(s->fit(cv::Mat(), FaceBox{60, 60, 80, 80}).ok());
  EXPECT_FALSE(s->fit(cv::Mat(10, 10, CV_32FC1), FaceBox{0, 0, 5, 5}).ok());
}

TEST(AsmCascade, ModelFileRoundTripsAsVersion2) {
  AsmModel m = ring_cascade_model();
  m.cascade->stages[1].regressor.setRandom();
  m.cascade->quality_weights = Eigen::VectorXf::Random(4 * 16 + 1);
  m.cascade->quality_threshold = 0.25;
  auto bytes = encode_model(m);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = decode_model(*bytes, "test");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_TRUE(*back == m);
  // A cascade with a regressor of the wrong size is refused, naming it.
  AsmModel bad = m;
  bad.cascade->stages[0].regressor.resize(3, 3);
  auto e = encode_model(bad);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message().find("cascade.stages[0].regressor"), std::string::npos) << e.error().message();
  // A stage whose canvas would be huge is refused as too large.
  bad = m;
  bad.cascade->stages[0].frame_radius = 256;
  bad.cascade->stages[0].patch_half = 4;
  bad.shape.mean *= 1.0;  // r_max 1: (1 + 0.4 + 4) * 256 = 1383 px, allowed
  EXPECT_TRUE(encode_model(bad));
  bad.landmarks.weights[0] = 1;
  bad.cascade->feature_landmarks = {0, 0, 1, 2};
  EXPECT_FALSE(encode_model(bad));
}

}  // namespace
}  // namespace avateer::asm_core
