// The annotator's auto-fit and flip on real photos: dlib's sparse points (it saw LFPW in training:
// its figure here is a reference, not a held-out score) followed by the template fit, then the
// index-invariant flip of the result. The auto-fit from an avateer model that never saw the photo
// is in auto_fit_heldout_data_test.cpp.
#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "avateer/annotator/auto_fit.h"
#include "avateer/annotator/flip_folder.h"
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
  auto source = tracker::dlib_landmark_source();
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

TEST(AutoFitData, FlipOfAnAutoFittedPhotoIsItsMirror) {
  AVATEER_REQUIRE_DATA(photo, "faces68/lfpw/image_0001.png");
  const face::FaceTemplate t = face::generate_default_template();
  testing::ScratchDir dir;
  const fs::path image = dir / "p.png";
  fs::copy_file(photo, image);
  auto source = tracker::dlib_landmark_source();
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
