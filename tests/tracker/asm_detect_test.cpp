// Face detection and box placement (asm_core/detect.h): options, image checks, the dlib
// upsampling rule on blank images (no data needed), placement.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "avateer/asm_core/detect.h"

namespace avateer::asm_core {
namespace {

DetectOptions haar() {
  DetectOptions o;
  o.kind = DetectorKind::kHaarCascade;
  return o;
}

TEST(AsmDetect, AMissingCascadeIsAnErrorNamingTheFile) {
  DetectOptions o = haar();
  o.cascade = "/nonexistent/haar.xml";
  Result<FaceDetector> d = FaceDetector::load(o);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().kind(), ErrorKind::kIo);
  EXPECT_NE(d.error().message().find("/nonexistent/haar.xml"), std::string::npos) << d.error().message();
  o.cascade = kDefaultCascadePath;
  o.scale_factor = 1.0;
  EXPECT_FALSE(FaceDetector::load(o));
}

TEST(AsmDetect, TheDefaultIsDlibsHogDetectorAndHaarIsAnOption) {
  Result<FaceDetector> d = FaceDetector::load();
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->name(), kDlibHogName);
  EXPECT_EQ(d->last_passes(), DetectPasses{});
  Result<FaceDetector> h = FaceDetector::load(haar());
  ASSERT_TRUE(h) << h.error().message();
  EXPECT_EQ(h->name(), "haarcascade_frontalface_alt2");
  EXPECT_EQ(detector_name(DetectOptions{}), kDlibHogName);
  EXPECT_EQ(detector_name(haar()), "haarcascade_frontalface_alt2");
}

TEST(AsmDetect, DlibOptionsOutOfRangeAreErrorsNamingTheField) {
  const std::vector<std::pair<std::string, std::function<void(DetectOptions&)>>> cases = {
      {"options.upsample_below_side", [](DetectOptions& o) { o.upsample_below_side = -1; }},
      {"options.hog_threshold", [](DetectOptions& o) { o.hog_threshold = std::nan(""); }},
      {"options.max_upsampled_side", [](DetectOptions& o) { o.max_upsampled_side = 10; }},
      {"options.upsampling", [](DetectOptions& o) { o.upsampling = static_cast<Upsampling>(7); }},
      {"options.kind", [](DetectOptions& o) { o.kind = static_cast<DetectorKind>(5); }},
  };
  for (const auto& [field, change] : cases) {
    DetectOptions o;
    change(o);
    Result<FaceDetector> d = FaceDetector::load(o);
    ASSERT_FALSE(d) << field;
    EXPECT_EQ(d.error().kind(), ErrorKind::kInvalid);
    EXPECT_NE(d.error().message().find(field), std::string::npos) << d.error().message();
  }
}

TEST(AsmDetect, AnEmptyOrUnsupportedImageIsInvalidForBothDetectors) {
  for (const DetectOptions& o : {DetectOptions{}, haar()}) {
    Result<FaceDetector> d = FaceDetector::load(o);
    ASSERT_TRUE(d) << d.error().message();
    for (const cv::Mat& bad : {cv::Mat(), cv::Mat(100, 100, CV_16UC1, cv::Scalar(0)), cv::Mat(100, 100, CV_8UC2, cv::Scalar(0)),
                               cv::Mat(100, 100, CV_32FC3, cv::Scalar(0))}) {
      Result<std::vector<FaceBox>> r = d->detect(bad);
      ASSERT_FALSE(r) << d->name() << " type " << bad.type();
      EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
      EXPECT_NE(r.error().message().find("image"), std::string::npos) << r.error().message();
    }
    for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4}) {
      Result<std::vector<FaceBox>> r = d->detect(cv::Mat(120, 160, type, cv::Scalar::all(128)));
      ASSERT_TRUE(r) << d->name() << ": " << r.error().message();
      EXPECT_TRUE(r->empty()) << "a blank image has no face";
    }
  }
}

// The rule on blank images (no face anywhere): which passes run.
TEST(AsmDetect, DlibUpsamplesSmallImagesAndLargeOnesOnlyWhenNothingIsFound) {
  auto passes = [](const DetectOptions& o, int cols, int rows) {
    Result<FaceDetector> d = FaceDetector::load(o);
    EXPECT_TRUE(d) << d.error().message();
    Result<std::vector<FaceBox>> r = d->detect(cv::Mat(rows, cols, CV_8UC3, cv::Scalar(90, 110, 130)));
    EXPECT_TRUE(r && r->empty());
    return d->last_passes();
  };
  const DetectOptions rule;  // upsample_below_side 800
  EXPECT_EQ(passes(rule, 640, 480), (DetectPasses{false, true})) << "shorter side 480 < 800: 2x only";
  EXPECT_EQ(passes(rule, 800, 800), (DetectPasses{true, true})) << "800: 1x, then 2x since 1x found nothing";
  DetectOptions lower = rule;  // the same rule at a smaller (cheaper) threshold
  lower.upsample_below_side = 100;
  EXPECT_EQ(passes(lower, 200, 100), (DetectPasses{true, true}));
  EXPECT_EQ(passes(lower, 200, 99), (DetectPasses{false, true}));
  DetectOptions never = rule, always = rule, capped = rule;
  never.upsampling = Upsampling::kNever;
  always.upsampling = Upsampling::kAlways;
  EXPECT_EQ(passes(never, 320, 240), (DetectPasses{true, false}));
  always.upsample_below_side = 100;
  EXPECT_EQ(passes(always, 200, 150), (DetectPasses{false, true}));
  capped.max_upsampled_side = 600;
  EXPECT_EQ(passes(capped, 300, 200), (DetectPasses{false, true})) << "a 600 x 400 copy fits";
  EXPECT_EQ(passes(capped, 301, 200), (DetectPasses{true, false})) << "a 602 px copy would exceed 600: 1x only";
  always.max_upsampled_side = 600;
  EXPECT_EQ(passes(always, 400, 240), (DetectPasses{true, false}));
}

TEST(AsmDetect, APlacementNamesItsDetector) {
  const std::optional<DetectOptions> dlib = options_for_detector(std::string(kDlibHogName));
  ASSERT_TRUE(dlib);
  EXPECT_EQ(dlib->kind, DetectorKind::kDlibHog);
  DetectOptions base;
  base.upsampling = Upsampling::kNever;
  base.cascade = "/some/folder/x.xml";
  const std::optional<DetectOptions> h = options_for_detector("haarcascade_frontalface_alt2", base);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->kind, DetectorKind::kHaarCascade);
  EXPECT_EQ(h->cascade, std::filesystem::path("/some/folder/haarcascade_frontalface_alt2.xml"));
  EXPECT_EQ(h->upsampling, Upsampling::kNever) << "the other settings are kept";
  EXPECT_EQ(options_for_detector("haarcascade_frontalface_alt2")->cascade, std::filesystem::path(kDefaultCascadePath));
  EXPECT_FALSE(options_for_detector(std::string(kShapeBoundsName)));
  EXPECT_FALSE(options_for_detector(""));
}

TEST(AsmDetect, BoxForShapeInvertsThePlacement) {
  AsmModel m;
  m.shape.mean.resize(6);
  m.shape.mean << -1, -0.5, 1, -0.5, 0, 1;
  m.shape.mean /= std::sqrt(m.shape.mean.squaredNorm() / 3);
  m.box = {"x", 0.05, 0.12, 0.35};
  const FaceBox box{100, 50, 80, 80};
  const Eigen::MatrixX2d placed = place_in_box(m, box);
  const FaceBox back = box_for_shape(m.box, placed);
  EXPECT_NEAR(back.x, box.x, 1e-9);
  EXPECT_NEAR(back.y, box.y, 1e-9);
  EXPECT_NEAR(back.width, box.width, 1e-9);
  EXPECT_NEAR(placed.col(0).mean(), 140 + 0.05 * 80, 1e-9);
  EXPECT_NEAR(placed.col(1).mean(), 90 + 0.12 * 80, 1e-9);
  EXPECT_NEAR(std::sqrt((placed.rowwise() - placed.colwise().mean()).rowwise().squaredNorm().mean()), 0.35 * 80, 1e-9);
}

TEST(AsmDetect, MatchBoxPicksTheDetectionOfTheFace) {
  Eigen::MatrixX2d shape(3, 2);
  shape << 100, 100, 200, 100, 150, 200;
  const std::vector<FaceBox> boxes{{400, 400, 90, 90}, {105, 105, 90, 90}, {140, 140, 20, 20}};
  EXPECT_EQ(match_box(boxes, shape), std::optional<std::size_t>(1));
  EXPECT_FALSE(match_box({boxes[0], boxes[2]}, shape));
}

}  // namespace
}  // namespace avateer::asm_core
