// train() and fit() end to end on rendered synthetic faces: shapes generated from known modes,
// drawn with OpenCV, learned, and a held-out shape recovered from its own image.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <iostream>

#include "avateer/asm_core/search.h"
#include "avateer/trainer/train.h"

namespace avateer::trainer {
namespace {

constexpr int kOuter = 24, kEye = 4, kMouth = 8, kN = kOuter + 2 * kEye + kMouth;
constexpr int kEyeA = kOuter, kEyeB = kOuter + kEye, kMouthAt = kOuter + 2 * kEye;
constexpr double kPi = 3.14159265358979323846;

// A "face", symmetric about x = 0, y down: a head outline (24 points), two diamond eyes (top,
// right, bottom, left) and a wide elliptic mouth (8 points); three symmetric modes (head width,
// mouth height on the face, eye spacing).
Eigen::MatrixX2d generated_shape(const Eigen::Vector3d& b) {
  Eigen::MatrixX2d s(kN, 2);
  for (int i = 0; i < kOuter; ++i) {
    const double t = 2 * kPi * i / kOuter;
    s.row(i) << (0.8 + 0.08 * b[0]) * std::sin(t), -std::cos(t);
  }
  const double ex = 0.35 + 0.04 * b[2];
  for (int e = 0; e < 2; ++e) {
    const double cx = e == 0 ? -ex : ex, cy = -0.2;
    const int at = e == 0 ? kEyeA : kEyeB;
    s.row(at + 0) << cx, cy - 0.07;
    s.row(at + 1) << cx + 0.14, cy;
    s.row(at + 2) << cx, cy + 0.07;
    s.row(at + 3) << cx - 0.14, cy;
  }
  for (int i = 0; i < kMouth; ++i) {
    const double t = 2 * kPi * i / kMouth;
    s.row(kMouthAt + i) << 0.32 * std::sin(t), 0.45 + 0.06 * b[1] - 0.09 * std::cos(t);
  }
  return s;
}

asm_core::LandmarkInfo synthetic_landmarks() {
  asm_core::LandmarkInfo info;
  info.mirror.resize(kN);
  info.neighbours.resize(kN);
  auto loop = [&info](int first, int count) {
    for (int i = 0; i < count; ++i) {
      info.neighbours[static_cast<std::size_t>(first + i)] = {first + (i + count - 1) % count, first + (i + 1) % count};
    }
  };
  loop(0, kOuter);
  loop(kEyeA, kEye);
  loop(kEyeB, kEye);
  loop(kMouthAt, kMouth);
  for (int i = 0; i < kOuter; ++i) info.mirror[static_cast<std::size_t>(i)] = (kOuter - i) % kOuter;
  const int eye_mirror[4] = {0, 3, 2, 1};   // top, right, bottom, left -> top, left, bottom, right
  for (int k = 0; k < kEye; ++k) {
    info.mirror[static_cast<std::size_t>(kEyeA + k)] = kEyeB + eye_mirror[k];
    info.mirror[static_cast<std::size_t>(kEyeB + k)] = kEyeA + eye_mirror[k];
  }
  for (int i = 0; i < kMouth; ++i) info.mirror[static_cast<std::size_t>(kMouthAt + i)] = kMouthAt + (kMouth - i) % kMouth;
  info.model_normals = Eigen::MatrixX2d::Zero(kN, 2);
  info.weights = Eigen::VectorXd::Ones(kN);
  return info;
}

cv::Mat render(const Eigen::MatrixX2d& shape, std::uint64_t noise_seed) {
  cv::Mat image(240, 240, CV_8UC1);
  cv::RNG noise(noise_seed);   // never cv::theRNG(): tests must not depend on each other's order
  noise.fill(image, cv::RNG::NORMAL, 110, 25);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 4);
  auto poly = [&shape](int first, int count) {
    std::vector<cv::Point> p;
    for (int i = first; i < first + count; ++i) p.emplace_back(cvRound(shape(i, 0) * 16), cvRound(shape(i, 1) * 16));
    return std::vector<std::vector<cv::Point>>{p};
  };
  cv::fillPoly(image, poly(0, kOuter), cv::Scalar(180), cv::LINE_AA, 4);
  cv::polylines(image, poly(0, kOuter), true, cv::Scalar(230), 2, cv::LINE_AA, 4);
  cv::fillPoly(image, poly(kEyeA, kEye), cv::Scalar(40), cv::LINE_AA, 4);
  cv::fillPoly(image, poly(kEyeB, kEye), cv::Scalar(40), cv::LINE_AA, 4);
  cv::fillPoly(image, poly(kMouthAt, kMouth), cv::Scalar(70), cv::LINE_AA, 4);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  return image;
}

// A random face: modes ~ N(0, 1), then a similarity into a 240 x 240 image.
TrainingSample random_face(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d b(g(rng), g(rng), g(rng));
  const double scale = 70 + 10 * u(rng), angle = 0.04 * u(rng);
  const asm_core::Similarity t{scale * std::cos(angle), scale * std::sin(angle), {120 + 10 * u(rng), 120 + 10 * u(rng)}};
  TrainingSample s;
  s.shape = t.apply(generated_shape(b));
  s.image = render(s.shape, rng());
  return s;
}

TrainOptions synthetic_options() {
  TrainOptions o;
  o.levels = 3;
  o.landmarks = synthetic_landmarks();
  o.detector_cascade.clear();   // no real faces: place by shape bounds
  o.variance_share = 0.99;
  return o;
}

TEST(TrainSynthetic, RecoversAHeldOutShapeFromItsImage) {
  std::mt19937 rng(7);
  std::vector<TrainingSample> samples;
  for (int k = 0; k < 16; ++k) samples.push_back(random_face(rng));
  int calls = 0, last_done = 0, last_total = 0;
  // 2D descriptors for the eyes and mouth at levels 0-1: they pin the face's position and turn,
  // which the outline's 1D profiles cannot (its points slide along it). With 1D profiles only,
  // 2 of 5 held-out faces end 2-6 px off (rotation and x shift not corrected).
  TrainOptions options = synthetic_options();
  options.patch_landmarks.assign(kN, false);
  for (int i = kOuter; i < kN; ++i) options.patch_landmarks[static_cast<std::size_t>(i)] = true;
  options.patch_max_level = 2;
  Result<asm_core::AsmModel> model = train(samples, options, [&](int done, int total) {
    ++calls;
    EXPECT_GE(done, last_done);
    last_done = done;
    last_total = total;
  });
  ASSERT_TRUE(model) << model.error().message();
  EXPECT_EQ(last_done, last_total);
  EXPECT_EQ(calls, 32);   // 16 samples and their flips
  EXPECT_EQ(model->box.detector, "shape_bounds");
  EXPECT_GE(model->shape.mode_count(), 3);
  double sum_error = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const TrainingSample held_out = random_face(rng);
    // Start from a box 6% off in position and 8% in size.
    asm_core::FaceBox box = asm_core::box_for_shape(model->box, held_out.shape);
    box.x += 0.06 * box.width;
    box.y -= 0.04 * box.width;
    box.width *= 1.08;
    box.height *= 1.08;
    const double start_error = asm_core::rms_distance(asm_core::place_in_box(*model, box), held_out.shape);
    Result<asm_core::FitResult> r = asm_core::fit(*model, held_out.image, box);
    ASSERT_TRUE(r) << r.error().message();
    const double error = asm_core::rms_distance(r->shape, held_out.shape);
    sum_error += error;
    // 2 px is 4% of the eye distance (about 50 px): the starts are 11-14 px off.
    EXPECT_LT(error, 2.0) << "trial " << trial << ": RMS error " << error << " px from a start " << start_error << " px off";
    EXPECT_GT(r->quality, 0.0);
    EXPECT_LE(r->quality, 1.0);
    ASSERT_EQ(r->iterations.size(), 3u);
    EXPECT_GE(r->iterations[0], 1);
    // Tracking from the answer stays there.
    Result<asm_core::FitResult> again = asm_core::fit_from(*model, held_out.image, r->shape);
    ASSERT_TRUE(again);
    EXPECT_LT(asm_core::rms_distance(again->shape, held_out.shape), 2.0);
  }
  EXPECT_LT(sum_error / 5, 1.5);
}

TEST(TrainSynthetic, TrainingIsDeterministic) {
  std::mt19937 rng(11);
  std::vector<TrainingSample> samples;
  for (int k = 0; k < 6; ++k) samples.push_back(random_face(rng));
  TrainOptions o = synthetic_options();
  o.max_profile_samples = 8;   // exercises the seeded subset too
  o.seed = 5;
  Result<asm_core::AsmModel> a = train(samples, o);
  Result<asm_core::AsmModel> b = train(samples, o);
  ASSERT_TRUE(a) << a.error().message();
  ASSERT_TRUE(b);
  EXPECT_TRUE(*a == *b);
  o.seed = 6;
  Result<asm_core::AsmModel> c = train(samples, o);
  ASSERT_TRUE(c);
  EXPECT_TRUE(a->shape == c->shape);        // the seed only picks the profile subset
  EXPECT_FALSE(a->levels == c->levels);
}

TEST(TrainSynthetic, TwoDimensionalDescriptorsTrainAndSearch) {
  std::mt19937 rng(9);
  std::vector<TrainingSample> samples;
  for (int k = 0; k < 12; ++k) samples.push_back(random_face(rng));
  TrainOptions o = synthetic_options();
  o.patch_landmarks.assign(kN, false);
  for (int i = kOuter; i < kN; ++i) o.patch_landmarks[static_cast<std::size_t>(i)] = true;   // eyes and mouth
  o.patch_max_level = 1;
  Result<asm_core::AsmModel> model = train(samples, o);
  ASSERT_TRUE(model) << model.error().message();
  EXPECT_EQ(model->levels[0].kinds[kOuter], asm_core::ProfileKind::kPatch2d);
  EXPECT_EQ(model->levels[2].kinds[kOuter], asm_core::ProfileKind::kNormal1d);
  EXPECT_EQ(model->levels[0].profiles[kOuter].mean.size(), 50);
  const TrainingSample held_out = random_face(rng);
  asm_core::FaceBox box = asm_core::box_for_shape(model->box, held_out.shape);
  box.x -= 0.05 * box.width;
  Result<asm_core::FitResult> r = asm_core::fit(*model, held_out.image, box);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_LT(asm_core::rms_distance(r->shape, held_out.shape), 1.5);
}

TEST(TrainSynthetic, RefusesBadInput) {
  std::mt19937 rng(1);
  std::vector<TrainingSample> samples{random_face(rng), random_face(rng)};
  TrainOptions o = synthetic_options();
  o.levels = 0;
  Result<asm_core::AsmModel> r = train(samples, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("options.levels"), std::string::npos) << r.error().message();
  TrainOptions no_table = synthetic_options();
  no_table.landmarks = {};
  r = train(samples, no_table);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("68"), std::string::npos) << r.error().message();
  TrainOptions bad_cascade = synthetic_options();
  bad_cascade.detector_cascade = "/nonexistent/cascade.xml";
  r = train(samples, bad_cascade);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("/nonexistent/cascade.xml"), std::string::npos) << r.error().message();
  EXPECT_FALSE(train({samples[0]}, synthetic_options()));
}

}  // namespace
}  // namespace avateer::trainer
