// The regression cascade on real faces (label: data): trained on a small subset of
// ../shared/data/faces68-large (120 HELEN training crops and their mirrors), then searched on the
// 21 photos of ../shared/data/faces68 it never saw, each face from the model's own detector (a
// miss counts against it). Beside it, the classic profile search trained on the same faces: the
// issue's Must is a 40% lower mean NME than the profile search's. And the off-face test on the
// same held-out photos: fits from deliberately wrong boxes are called off the face, good fits not.
// The full-scale figures (5-fold on all 1,166 faces, beside dlib's trainer) are the README's,
// from avateer-eval and bench_dlib_peer; this test keeps the trained path honest in CI.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "avateer/asm_core/landmarker.h"
#include "avateer/trainer/cascade_training.h"
#include "avateer/trainer/evaluation.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

namespace fs = std::filesystem;

constexpr int kTrainFaces = 120;

std::vector<TrainingSample> training_subset(const fs::path& helen_train) {
  auto data = load_labelled_data({helen_train});
  EXPECT_TRUE(data) << data.error().message();
  if (!data) return {};
  std::vector<LabelledFace> faces = data->faces;
  if (faces.size() > static_cast<std::size_t>(kTrainFaces)) faces.resize(kTrainFaces);
  auto samples = read_samples(faces);
  EXPECT_TRUE(samples) << samples.error().message();
  return samples ? std::move(samples).value() : std::vector<TrainingSample>{};
}

struct Scored {
  std::vector<FaceOutcome> outcomes;
  int good_rejected = 0, good = 0, wrong_kept = 0, wrong = 0;
};

// Each test photo read and its face's detector box matched to the truth, once: both models were
// trained for the same detector (their placements differ, each fit places its own mean).
struct TestFace {
  cv::Mat image;
  Eigen::MatrixX2d truth68;
  std::optional<asm_core::FaceBox> box;
};

std::vector<TestFace> detect_test_faces(const asm_core::AsmModel& model, const std::vector<LabelledFace>& test) {
  std::vector<TestFace> out;
  auto lm = asm_core::Landmarker::create(model);
  EXPECT_TRUE(lm) << lm.error().message();
  if (!lm) return out;
  for (const LabelledFace& f : test) {
    TestFace t{cv::imread(f.image.string(), cv::IMREAD_COLOR), f.truth68, std::nullopt};
    auto boxes = lm->detect(t.image);
    EXPECT_TRUE(boxes) << boxes.error().message();
    if (boxes) {
      if (const auto m = asm_core::match_box(*boxes, f.truth68)) t.box = (*boxes)[*m];
    }
    out.push_back(std::move(t));
  }
  return out;
}

Scored score(const asm_core::AsmModel& model, const std::vector<TestFace>& test) {
  Scored out;
  auto lm = asm_core::Landmarker::create(model);
  EXPECT_TRUE(lm) << lm.error().message();
  if (!lm) return out;
  for (const TestFace& f : test) {
    if (!f.box) {
      out.outcomes.push_back(std::nullopt);
      continue;
    }
    auto fit = lm->fit(f.image, *f.box);
    EXPECT_TRUE(fit) << fit.error().message();
    if (!fit) continue;
    auto e = face_error(fit->points68, f.truth68);
    out.outcomes.push_back(*e);
    if (!model.cascade) continue;
    if (e->nme <= kOffFaceNme) {
      ++out.good;
      out.good_rejected += fit->fit.quality < 0.5;
    }
    // A box moved two widths to the side: off the face.
    asm_core::FaceBox wrong = *f.box;
    wrong.x += (wrong.x + 2.5 * wrong.width < f.image.cols ? 2.0 : -2.0) * wrong.width;
    auto w = lm->fit(f.image, wrong);
    EXPECT_TRUE(w) << w.error().message();
    if (!w) continue;
    if (face_error(w->points68, f.truth68)->nme > kOffFaceNme) {
      ++out.wrong;
      out.wrong_kept += w->fit.quality >= 0.5;
    }
  }
  return out;
}

TEST(TrainCascadeData, BeatsTheProfileSearchOnPhotosItNeverSaw) {
  AVATEER_REQUIRE_DATA(helen_train, "faces68-large/helen_train");
  AVATEER_REQUIRE_DATA(faces68, "faces68");
  const std::vector<TrainingSample> samples = training_subset(helen_train);
  ASSERT_EQ(samples.size(), static_cast<std::size_t>(kTrainFaces));
  auto test = load_labelled_faces({faces68});
  ASSERT_TRUE(test) << test.error().message();
  ASSERT_EQ(test->size(), 21u);

  TrainOptions cascade;  // the defaults: the regression cascade, dlib's detector
  cascade.flip = true;
  cascade.cascade.starts = 4;
  Result<asm_core::AsmModel> c = train(samples, cascade);
  ASSERT_TRUE(c) << c.error().message();
  ASSERT_TRUE(c->cascade);
  TrainOptions profiles = cascade;
  profiles.search = SearchKind::kProfiles;
  profiles.clamp_sigmas = 1.5;  // the profile search's best settings on faces68 (train_faces68_data_test.cpp)
  profiles.shrinkage = 0.5;
  Result<asm_core::AsmModel> p = train(samples, profiles);
  ASSERT_TRUE(p) << p.error().message();

  const std::vector<TestFace> faces = detect_test_faces(*c, *test);
  const Scored sc = score(*c, faces), sp = score(*p, faces);
  const EvaluationSummary a = summarize(sc.outcomes), b = summarize(sp.outcomes);
  std::cout << "cascade:  " << a.report() << "\nprofiles: " << b.report() << "\noff-face test: " << sc.good_rejected << " of " << sc.good
            << " good fits rejected, " << sc.wrong_kept << " of " << sc.wrong << " wrong-box fits kept\n";
  EXPECT_EQ(a.found, b.found);  // one detector's boxes
  EXPECT_GE(a.found, 17);       // dlib's HOG detector with the upsampling rule finds 17 of the 21 (detect.h)
  EXPECT_LT(a.mean_nme, 0.6 * b.mean_nme) << "the Must: at least 40% lower than the profile search";
  EXPECT_LT(a.mean_nme, 7.0);
  EXPECT_GT(sc.wrong, 15);
  EXPECT_LE(sc.wrong_kept, 1);
  EXPECT_LE(sc.good_rejected, 2);
}

}  // namespace
}  // namespace avateer::trainer
