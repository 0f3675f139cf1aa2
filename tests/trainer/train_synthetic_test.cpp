// train() and fit() end to end on rendered synthetic faces: shapes generated from known modes,
// drawn with OpenCV, learned, and a held-out shape recovered from its own image.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "avateer/asm_core/search.h"
#include "avateer/trainer/train.h"
#include "synthetic_faces.h"

namespace avateer::trainer {
namespace {

using namespace synthetic;

// The classic profile search (the regression cascade has its own test, train_cascade_test.cpp).
TrainOptions synthetic_options() {
  TrainOptions o;
  o.search = SearchKind::kProfiles;
  o.levels = 3;
  o.landmarks = synthetic_landmarks();
  o.detector_cascade.clear();  // no real faces: place by shape bounds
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
  EXPECT_EQ(calls, 32);  // 16 samples and their flips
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
    const double start_error = numerics::rms_distance(asm_core::place_in_box(*model, box), held_out.shape);
    Result<asm_core::FitResult> r = asm_core::fit(*model, held_out.image, box);
    ASSERT_TRUE(r) << r.error().message();
    const double error = numerics::rms_distance(r->shape, held_out.shape);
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
    EXPECT_LT(numerics::rms_distance(again->shape, held_out.shape), 2.0);
  }
  EXPECT_LT(sum_error / 5, 1.5);
}

TEST(TrainSynthetic, TrainingIsDeterministic) {
  std::mt19937 rng(11);
  std::vector<TrainingSample> samples;
  for (int k = 0; k < 6; ++k) samples.push_back(random_face(rng));
  TrainOptions o = synthetic_options();
  o.max_profile_samples = 8;  // exercises the seeded subset too
  o.seed = 5;
  Result<asm_core::AsmModel> a = train(samples, o);
  Result<asm_core::AsmModel> b = train(samples, o);
  ASSERT_TRUE(a) << a.error().message();
  ASSERT_TRUE(b);
  EXPECT_TRUE(*a == *b);
  o.seed = 6;
  Result<asm_core::AsmModel> c = train(samples, o);
  ASSERT_TRUE(c);
  EXPECT_TRUE(a->shape == c->shape);  // the seed only picks the profile subset
  EXPECT_FALSE(a->levels == c->levels);
}

TEST(TrainSynthetic, TwoDimensionalDescriptorsTrainAndSearch) {
  std::mt19937 rng(9);
  std::vector<TrainingSample> samples;
  for (int k = 0; k < 12; ++k) samples.push_back(random_face(rng));
  TrainOptions o = synthetic_options();
  o.patch_landmarks.assign(kN, false);
  for (int i = kOuter; i < kN; ++i) o.patch_landmarks[static_cast<std::size_t>(i)] = true;  // eyes and mouth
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
  EXPECT_LT(numerics::rms_distance(r->shape, held_out.shape), 1.5);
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
