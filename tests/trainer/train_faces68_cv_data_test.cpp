// The profile-search ASM on the real photos of ../shared/data/faces68 (label: data): 7-fold
// cross-validation by group, each held-out face started from the default detector's box. Release
// build only (NO_SANITIZE): seven trainings and dlib's detector under ASan exceed the per-test limit;
// the same code runs under ASan in the overfit test and the unit tests.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>

#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/search.h"
#include "avateer/trainer/folds.h"
#include "faces68_photos.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

using namespace faces68;

TEST(TrainFaces68Data, CrossValidatesSevenFoldsByGroup) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  std::vector<Face> faces = load_faces68(root);
  ASSERT_EQ(faces.size(), 21u);
  std::vector<std::string> groups;
  for (const Face& f : faces) groups.push_back(fold_group_of(f.relative));
  Result<std::vector<int>> folds = assign_folds(groups, 7, 1);
  ASSERT_TRUE(folds) << folds.error().message();
  Result<asm_core::FaceDetector> detector = asm_core::FaceDetector::load();
  ASSERT_TRUE(detector) << detector.error().message();
  const TrainOptions options = faces68_options();
  double sum_all = 0, sum_detected = 0, sum_start = 0, fit_seconds = 0;
  int detected = 0, missed = 0, fits = 0;
  std::vector<double> errors;
  const auto t0 = std::chrono::steady_clock::now();
  for (int fold = 0; fold < 7; ++fold) {
    std::vector<TrainingSample> train_set;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      if ((*folds)[i] != fold) train_set.push_back(faces[i].sample);
    }
    Result<asm_core::AsmModel> model = train(train_set, options);
    ASSERT_TRUE(model) << model.error().message();
    Result<asm_core::Searcher> searcher = asm_core::Searcher::create(*model, faces68_search());
    ASSERT_TRUE(searcher) << searcher.error().message();
    for (std::size_t i = 0; i < faces.size(); ++i) {
      if ((*folds)[i] != fold) continue;
      const TrainingSample& s = faces[i].sample;
      Result<std::vector<asm_core::FaceBox>> boxes = detector->detect(s.image);
      ASSERT_TRUE(boxes) << boxes.error().message();
      const std::optional<std::size_t> m = asm_core::match_box(*boxes, s.shape);
      const asm_core::FaceBox box = m ? (*boxes)[*m] : asm_core::box_for_shape(model->box, s.shape);
      sum_start += nme(asm_core::place_in_box(*model, box), s.shape);
      const auto f0 = std::chrono::steady_clock::now();
      Status ok = searcher->fit(s.image, box);
      fit_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
      ++fits;
      ASSERT_TRUE(ok) << ok.error().message();
      const double e = nme(searcher->result().shape, s.shape);
      std::cout << "  fold " << fold << " " << faces[i].relative << (m ? "" : " (detector missed: GT box)") << " NME " << 100 * e << "%  quality "
                << searcher->result().quality << "\n";
      sum_all += e;
      errors.push_back(e);
      if (m) {
        sum_detected += e;
        ++detected;
      } else {
        ++missed;
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::sort(errors.begin(), errors.end());
  std::cout << "faces68 7-fold CV: mean NME " << 100 * sum_all / 21 << "% over 21 (median " << 100 * errors[10] << "%); " << detected
            << " detected (mean NME " << (detected ? 100 * sum_detected / detected : 0) << "%), " << missed
            << " missed (GT box); the start (mean in the box) " << 100 * sum_start / 21 << "%; fit " << 1000 * fit_seconds / fits
            << " ms per face; total " << seconds << " s\n";
  EXPECT_LT(sum_all / 21, 0.20);  // a guard against regressions; the target is 9.82% (dlib's trainer)
}

}  // namespace
}  // namespace avateer::trainer
