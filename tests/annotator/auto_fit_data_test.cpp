// The annotator's auto-fit and flip on real photos: dlib's sparse points (it saw LFPW in training:
// its figure here is a reference, not a held-out score), and an avateer model trained on other
// photos, each followed by the template fit; then the index-invariant flip of the result.
#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "avateer/annotator/auto_fit.h"
#include "avateer/annotator/flip_folder.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/trainer/folds.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/ibug_pts.h"
#include "testing.h"

namespace avateer::annotator {
namespace {

namespace fs = std::filesystem;

double nme(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& truth) {
  return (a - truth).rowwise().norm().mean() / (truth.row(36) - truth.row(45)).norm();
}

TEST(AutoFitData, DlibPointsThenTheTemplateOnLfpwPhotos) {
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  const face::FaceTemplate t = face::generate_default_template();
  auto source = dlib_sparse_source();
  ASSERT_TRUE(source) << source.error().message();
  double sparse_sum = 0, template_sum = 0;
  int n = 0;
  for (const char* name : {"image_0001", "image_0002", "image_0003", "image_0004", "image_0005", "image_0010"}) {
    auto r = auto_fit_image(lfpw / (std::string(name) + ".png"), t, **source);
    ASSERT_TRUE(r) << r.error().message();
    ASSERT_GE(r->annotation.faces.size(), 1u) << name;
    EXPECT_TRUE(schema::validate(r->annotation)) << name;
    auto truth = schema::read_pts(lfpw / (std::string(name) + ".pts"));
    ASSERT_TRUE(truth);
    Eigen::MatrixX2d on_template(68, 2);
    for (int k = 0; k < 68; ++k) on_template.row(k) = r->annotation.faces[0].landmarks.row(t.manifest.ibug68[k]);
    const double s = nme(r->faces[0].sparse, *truth), f = nme(on_template, *truth);
    std::cout << "[auto-fit dlib] " << name << ": sparse NME " << 100 * s << "%, template's 68 vertices " << 100 * f << "%\n";
    EXPECT_LT(f - s, 0.005) << name << ": the template adds at most half a point (its landing puts the vertices on the points)";
    sparse_sum += s;
    template_sum += f;
    ++n;
  }
  std::cout << "[auto-fit dlib] mean: sparse " << 100 * sparse_sum / n << "%, template " << 100 * template_sum / n << "%\n";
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
    auto source = asm_sparse_source(file);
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
      std::cout << "[auto-fit held-out] " << f.image.filename().string() << ": sparse NME " << 100 * s << "%, template's 68 vertices " << 100 * v << "%\n";
      sparse_sum += s;
      template_sum += v;
      worst_added = std::max(worst_added, v - s);
      ++found;
    }
  }
  ASSERT_GT(found, 10);
  std::cout << "[auto-fit held-out] " << found << " of " << faces->size() << " found; mean sparse NME " << 100 * sparse_sum / found
            << "%, template " << 100 * template_sum / found << "%, largest addition " << 100 * worst_added << " points\n";
  EXPECT_LT(worst_added, 0.005) << "the template fit adds at most half a point";
}

TEST(AutoFitData, FlipOfAnAutoFittedPhotoIsItsMirror) {
  AVATEER_REQUIRE_DATA(photo, "faces68/lfpw/image_0001.png");
  const face::FaceTemplate t = face::generate_default_template();
  testing::ScratchDir dir;
  const fs::path image = dir / "p.png";
  fs::copy_file(photo, image);
  auto source = dlib_sparse_source();
  ASSERT_TRUE(source) << source.error().message();
  auto r = auto_fit_image(image, t, **source);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_TRUE(schema::write_annotation(dir / "p.avateer.json", r->annotation));
  auto o = flip_photo(image, t);
  ASSERT_TRUE(o) << o.error().message();
  EXPECT_EQ(*o, FlipOutcome::kWritten);
  EXPECT_EQ(*flip_photo(image, t), FlipOutcome::kExists) << "kept without force";
  EXPECT_EQ(*flip_photo(dir / "p_flip.png", t), FlipOutcome::kIsFlip);
  auto flipped = schema::read_annotation(dir / "p_flip.avateer.json");
  ASSERT_TRUE(flipped) << flipped.error().message();
  const cv::Mat a = cv::imread(image.string()), b = cv::imread((dir / "p_flip.png").string());
  cv::Mat back;
  cv::flip(b, back, 1);
  EXPECT_EQ(cv::norm(a, back, cv::NORM_INF), 0.0) << "the mirrored image is the photo flipped";
  const int w = a.cols;
  const auto& f0 = r->annotation.faces[0];
  const auto& f1 = flipped->faces[0];
  for (int i = 0; i < t.vertex_count(); ++i) {
    const int j = *t.manifest.symmetry[i];
    ASSERT_NEAR(f1.landmarks(i, 0), w - 1 - f0.landmarks(j, 0), 1e-9) << "vertex " << i;
    ASSERT_EQ(f1.landmarks(i, 1), f0.landmarks(j, 1));
  }
}

}  // namespace
}  // namespace avateer::annotator
