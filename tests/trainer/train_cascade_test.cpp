// The regression cascade (trainer/cascade_training.h, asm_core/cascade.h) end to end on rendered
// synthetic faces: trained, then held-out faces found from boxes that are off, tracked, and the
// training's determinism and its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avateer/asm_core/cascade.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/asm_core/search.h"
#include "avateer/trainer/train.h"
#include "synthetic_faces.h"

namespace avateer::trainer {
namespace {

using namespace synthetic;

TrainOptions cascade_options() {
  TrainOptions o;
  o.search = SearchKind::kCascade;
  o.landmarks = synthetic_landmarks();
  o.detector_cascade.clear();  // no real faces: place by shape bounds
  o.variance_share = 0.99;
  o.cascade.quality = false;  // the off-face test needs the 68-point scheme (train_cascade_data_test.cpp)
  o.cascade.stages = {{24, 0.5}, {24, 0.4}, {32, 0.3}};
  o.cascade.starts = 8;
  o.cascade.start_shift = 0.08;
  o.cascade.start_log_scale = 0.08;
  return o;
}

std::vector<TrainingSample> faces(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<TrainingSample> out;
  for (int k = 0; k < count; ++k) out.push_back(random_face(rng));
  return out;
}

TEST(TrainCascade, FindsHeldOutFacesFromBoxesThatAreOff) {
  const std::vector<TrainingSample> train_set = faces(24, 3);
  int calls = 0, last_done = 0, last_total = 0;
  Result<asm_core::AsmModel> model = train(train_set, cascade_options(), [&](int done, int total) {
    ++calls;
    EXPECT_GE(done, last_done);
    last_done = done;
    last_total = total;
  });
  ASSERT_TRUE(model) << model.error().message();
  ASSERT_TRUE(model->cascade);
  EXPECT_TRUE(model->levels.empty());
  EXPECT_EQ(last_done, last_total);
  EXPECT_GT(calls, 3);
  EXPECT_EQ(model->cascade->stages.size(), 3u);
  EXPECT_EQ(static_cast<int>(model->cascade->feature_landmarks.size()), kN);  // not 68 points: every landmark read
  // Saved and read back as a version-2 file, identical.
  auto bytes = asm_core::encode_model(*model);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = asm_core::decode_model(*bytes, "trained");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_TRUE(*back == *model);

  const std::vector<TrainingSample> held_out = faces(6, 99);
  double sum_start = 0, sum_error = 0;
  for (std::size_t k = 0; k < held_out.size(); ++k) {
    const TrainingSample& f = held_out[k];
    asm_core::FaceBox box = asm_core::box_for_shape(model->box, f.shape);
    box.x += 0.07 * box.width;
    box.y -= 0.05 * box.width;
    box.width *= 1.08;
    box.height *= 1.08;
    const double start_error = numerics::rms_distance(asm_core::place_in_box(*model, box), f.shape);
    Result<asm_core::FitResult> r = asm_core::fit(*model, f.image, box);
    ASSERT_TRUE(r) << r.error().message();
    const double error = numerics::rms_distance(r->shape, f.shape);
    sum_start += start_error;
    sum_error += error;
    // 2 px is 4% of the eye distance (about 50 px).
    EXPECT_LT(error, 2.0) << "face " << k << ": RMS error " << error << " px from a start " << start_error << " px off";
    EXPECT_EQ(r->quality, 1.0);  // no off-face test in this model
    // Tracking from the answer stays there.
    Result<asm_core::FitResult> again = asm_core::fit_from(*model, f.image, r->shape);
    ASSERT_TRUE(again);
    EXPECT_LT(numerics::rms_distance(again->shape, f.shape), 2.0);
  }
  EXPECT_LT(sum_error, 0.3 * sum_start) << "mean start error " << sum_start / 6 << " px, mean fit error " << sum_error / 6 << " px";
}

TEST(TrainCascade, TrainingIsDeterministicAndIndependentOfThreads) {
  const std::vector<TrainingSample> train_set = faces(6, 5);
  TrainOptions o = cascade_options();
  o.cascade.stages = {{24, 0.5}, {24, 0.35}};
  o.cascade.starts = 3;
  o.cascade.threads = 1;
  Result<asm_core::AsmModel> a = train(train_set, o);
  o.cascade.threads = 2;
  Result<asm_core::AsmModel> b = train(train_set, o);
  ASSERT_TRUE(a) << a.error().message();
  ASSERT_TRUE(b) << b.error().message();
  // The dual system's sums run over samples in one order whatever the threads: bit for bit.
  EXPECT_TRUE(*a == *b);
  o.cascade.seed = 2;
  Result<asm_core::AsmModel> c = train(train_set, o);
  ASSERT_TRUE(c);
  EXPECT_TRUE(a->shape == c->shape);  // the seed moves the starts only
  EXPECT_FALSE(a->cascade == c->cascade);
}

TEST(TrainCascade, RefusesBadOptions) {
  const std::vector<TrainingSample> train_set = faces(3, 1);
  TrainOptions o = cascade_options();
  o.cascade.stages.clear();
  Result<asm_core::AsmModel> r = train(train_set, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("options.stages"), std::string::npos) << r.error().message();
  o = cascade_options();
  o.cascade.ridge = 0;
  r = train(train_set, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("options.ridge"), std::string::npos) << r.error().message();
  o = cascade_options();
  o.cascade.feature_landmarks = {0, 1, 1};
  r = train(train_set, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("options.feature_landmarks"), std::string::npos) << r.error().message();
  o = cascade_options();
  o.cascade.quality = true;  // 40 synthetic points: no 68-point map for the off-face test
  r = train(train_set, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("ibug68"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace avateer::trainer
