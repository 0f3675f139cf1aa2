// Identity is not read as expression: the template fit (fit_annotation, default options, as the
// annotator's auto-fit and the trainer's densification call it) on real faces, a small subset of
// what bench/template_fit_bench.cpp measures on all of them:
// - 20 faces68-large photos (every 58th crop, human 68-point ground truth) and their mirrors:
//   pitch equal, yaw and roll negated within 2 degrees, every anthropometric weight equal to its
//   mirror partner's within 0.05;
// - the 11 full-size franck frames (one person, talking, moving its head), 68 points from dlib's
//   predictor (the tracker's dlib_landmark_source): each anthropometric weight's standard
//   deviation over the 11 fits at most 0.1;
// - over all these fits, at most 2% of the anthropometric and expression weights end at a bound
//   that is not the prior's mean: -1 or +1 for the anthropometric shapes, 1 for the expressions.
//   (An expression at 0, its lower bound, is the unit off, where its prior holds it; printed.)
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/tracker/landmark_source.h"
#include "template_fit_metrics.h"
#include "testing.h"

namespace fs = std::filesystem;

namespace avateer::face {
namespace {

FittedAnnotation fit(const FaceTemplate& t, const Eigen::MatrixX2d& pts68, int width, int height) {
  auto f = fit_annotation(t, ibug68_points(t, pts68).value(), width, height);
  EXPECT_TRUE(f) << f.error().message();
  return f ? *f : FittedAnnotation{};
}

class TemplateFitData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { t_ = new FaceTemplate(generate_default_template()); }
  static void TearDownTestSuite() {
    delete t_;
    t_ = nullptr;
  }
  static FaceTemplate* t_;
};
FaceTemplate* TemplateFitData::t_ = nullptr;

TEST_F(TemplateFitData, APhotoAndItsMirrorGiveTheMirroredFit) {
  AVATEER_REQUIRE_DATA(root, "faces68-large");
  const FaceTemplate& t = *t_;
  std::vector<fs::path> files;
  for (const char* folder : {"afw", "helen_train"}) {
    for (const auto& e : fs::directory_iterator(root / folder)) {
      if (e.path().extension() == ".pts") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 20u);
  const auto groups = fit_metrics::shape_groups(t);
  const std::vector<int> mirror = fit_metrics::ibug68_mirror(t);
  fit_metrics::BoundCount bounds;
  fit_metrics::MirrorGap worst;
  double rms = 0;
  for (int i = 0; i < 20; ++i) {
    const fs::path& pts = files[static_cast<std::size_t>(i) * files.size() / 20];
    SCOPED_TRACE(pts.string());
    auto p = schema::read_pts(pts);
    ASSERT_TRUE(p) << p.error().message();
    fs::path image = pts;
    image.replace_extension(".jpg");
    const cv::Mat m = cv::imread(image.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(m.empty()) << image;
    const FittedAnnotation a = fit(t, *p, m.cols, m.rows);
    const FittedAnnotation b = fit(t, fit_metrics::mirror_points68(*p, m.cols, mirror), m.cols, m.rows);
    const fit_metrics::MirrorGap g = fit_metrics::mirror_gap(a.face.pose, a.face.weights, b.face.pose, b.face.weights, groups);
    EXPECT_LE(g.pitch, 2.0);
    EXPECT_LE(g.yaw, 2.0);
    EXPECT_LE(g.roll, 2.0);
    EXPECT_LE(g.identity, 0.05) << g.identity_shape;
    worst.pitch = std::max(worst.pitch, g.pitch);
    worst.yaw = std::max(worst.yaw, g.yaw);
    worst.roll = std::max(worst.roll, g.roll);
    worst.identity = std::max(worst.identity, g.identity);
    bounds.add(a.face.weights, groups);
    bounds.add(b.face.weights, groups);
    rms += a.fit_rms_px + b.fit_rms_px;
  }
  std::cout << std::fixed << std::setprecision(4) << "[template-fit] 20 faces68-large photos + mirrors: largest gap pitch " << worst.pitch
            << " deg, yaw " << worst.yaw << " deg, roll " << worst.roll << " deg, identity " << worst.identity << "; mean RMS " << rms / 40
            << " px; at a bound: identity " << bounds.identity_at_bound << "/" << bounds.identity << ", expression at 1 "
            << bounds.expression_at_upper << "/" << bounds.expression << " (at 0: " << bounds.expression_at_lower << ")\n";
  EXPECT_LE(bounds.fraction_saturated(), 0.02);
}

TEST_F(TemplateFitData, OnePersonsIdentityStaysPutOverAVideo) {
  AVATEER_REQUIRE_DATA(folder, "video/fgnet_talking_face");
  if (!fs::is_regular_file(tracker::kDlibPredictorPath)) GTEST_SKIP() << "dlib's predictor missing: " << tracker::kDlibPredictorPath;
  const FaceTemplate& t = *t_;
  auto source = tracker::dlib_landmark_source();
  ASSERT_TRUE(source) << source.error().message();
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.path().extension() == ".jpg" && e.path().stem().string().rfind("franck_", 0) == 0) frames.push_back(e.path());
  }
  std::sort(frames.begin(), frames.end());
  ASSERT_EQ(frames.size(), 11u);
  const auto groups = fit_metrics::shape_groups(t);
  std::vector<Weights> fits;
  fit_metrics::BoundCount bounds;
  for (const fs::path& f : frames) {
    const cv::Mat m = cv::imread(f.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(m.empty()) << f;
    auto faces = (*source)->find_faces(m);
    ASSERT_TRUE(faces) << faces.error().message();
    ASSERT_FALSE(faces->empty()) << f << ": no face";
    fits.push_back(fit(t, faces->front(), m.cols, m.rows).face.weights);
    bounds.add(fits.back(), groups);
  }
  const auto spread = fit_metrics::weight_spread(fits, groups, schema::BlendshapeGroup::kAnthropometric);
  ASSERT_EQ(spread.size(), 14u);
  std::cout << std::fixed << std::setprecision(4) << "[template-fit] franck, 11 frames, identity standard deviations:";
  for (const auto& [name, sd] : spread) {
    std::cout << " " << name << " " << sd;
    EXPECT_LE(sd, 0.1) << name;
  }
  std::cout << "\n";
  EXPECT_LE(bounds.fraction_saturated(), 0.02);
}

}  // namespace
}  // namespace avateer::face
