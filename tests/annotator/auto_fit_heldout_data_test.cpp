// The annotator's auto-fit from an avateer model that never saw the photo, then the template fit.
// Release build only (NO_SANITIZE): seven cascade trainings and dlib's detector under ASan exceed
// the per-test limit; auto_fit_data_test.cpp runs the same auto-fit path under ASan with dlib's points.
#include <gtest/gtest.h>

#include <iostream>

#include "avateer/annotator/auto_fit.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/trainer/folds.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "testing.h"

namespace avateer::annotator {
namespace {

namespace fs = std::filesystem;

double nme(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& truth) {
  return (a - truth).rowwise().norm().mean() / (truth.row(36) - truth.row(45)).norm();
}

// The auto-fit from an avateer model that never saw the photo: 7 folds of faces68, a 68-point
// model trained (with flips) on the other folds is the sparse source of each held-out photo.
TEST(AutoFitData, HeldOutAvateerModelThenTheTemplateOnFaces68) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  const face::FaceTemplate t = face::generate_default_template();
  auto faces = trainer::load_labelled_faces({root});
  ASSERT_TRUE(faces) << faces.error().message();
  std::vector<std::string> groups;
  for (const auto& f : *faces) groups.push_back(f.group);
  auto folds = trainer::assign_folds(groups, 7, 1);
  ASSERT_TRUE(folds) << folds.error().message();
  testing::ScratchDir dir;
  double sparse_sum = 0, template_sum = 0, worst_added = 0;
  int found = 0;
  for (int k = 0; k < 7; ++k) {
    std::vector<trainer::LabelledFace> train;
    for (int i : trainer::items_not_in_fold(*folds, k)) train.push_back((*faces)[static_cast<std::size_t>(i)]);
    auto samples = trainer::read_samples(train);
    ASSERT_TRUE(samples) << samples.error().message();
    trainer::TrainOptions o;
    o.flip = true;
    auto model = trainer::train(*samples, o);
    ASSERT_TRUE(model) << model.error().message();
    const fs::path file = dir / ("fold" + std::to_string(k) + ".avtm");
    ASSERT_TRUE(asm_core::write_model(file, *model));
    auto source = tracker::asm_landmark_source(file);
    ASSERT_TRUE(source) << source.error().message();
    for (int i : trainer::items_in_fold(*folds, k)) {
      const trainer::LabelledFace& f = (*faces)[static_cast<std::size_t>(i)];
      auto r = auto_fit_image(f.image, t, **source);
      ASSERT_TRUE(r) << r.error().message();
      // The face of this ground truth: the detected face nearest to it.
      std::optional<std::size_t> best;
      double best_d = 0;
      for (std::size_t j = 0; j < r->faces.size(); ++j) {
        const double d = (r->faces[j].sparse.colwise().mean() - f.truth68.colwise().mean()).norm();
        if (!best || d < best_d) best = j, best_d = d;
      }
      const double iod = (f.truth68.row(36) - f.truth68.row(45)).norm();
      if (!best || best_d > iod) {
        std::cout << "[auto-fit held-out] " << f.image.filename().string() << ": no face found\n";
        continue;
      }
      Eigen::MatrixX2d on_template(68, 2);
      for (int p = 0; p < 68; ++p) on_template.row(p) = r->annotation.faces[*best].landmarks.row(t.manifest.ibug68[p]);
      const double s = nme(r->faces[*best].sparse, f.truth68), v = nme(on_template, f.truth68);
      std::cout << "[auto-fit held-out] " << f.image.filename().string() << ": sparse NME " << 100 * s << "%, template's 68 vertices " << 100 * v
                << "%\n";
      sparse_sum += s;
      template_sum += v;
      worst_added = std::max(worst_added, v - s);
      ++found;
    }
  }
  ASSERT_GT(found, 10);
  std::cout << "[auto-fit held-out] " << found << " of " << faces->size() << " found; mean sparse NME " << 100 * sparse_sum / found << "%, template "
            << 100 * template_sum / found << "%, largest addition " << 100 * worst_added << " points\n";
  EXPECT_LT(worst_added, 0.005) << "the template fit adds at most half a point";
}

}  // namespace
}  // namespace avateer::annotator
