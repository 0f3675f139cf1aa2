// The users of asm-core's detector on real photos (label: data): the tracker's dlib landmark
// source detects exactly as asm_core::FaceDetector's default (dlib's detector is included from one
// place), and the trainer learns its box placement for dlib's HOG detector by default and names
// it, or for a Haar cascade given by path.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "avateer/asm_core/detect.h"
#include "avateer/tracker/landmark_source.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "testing.h"

namespace avateer {
namespace {

TEST(AsmDetectSourcesData, TheDlibLandmarkSourceDetectsAsAsmCore) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  if (!std::filesystem::is_regular_file(tracker::kDlibPredictorPath)) GTEST_SKIP() << "libdlib-data missing: " << tracker::kDlibPredictorPath;
  auto source = tracker::dlib_landmark_source();
  ASSERT_TRUE(source) << source.error().message();
  Result<asm_core::FaceDetector> d = asm_core::FaceDetector::load();
  ASSERT_TRUE(d) << d.error().message();
  for (const char* name : {"lfpw/image_0002.png", "helen/3854178896_1.jpg"}) {
    const cv::Mat image = cv::imread((root / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << name;
    auto from_source = (*source)->detect(image);
    auto from_core = d->detect(image);
    ASSERT_TRUE(from_source && from_core) << name;
    EXPECT_FALSE(from_core->empty()) << name;
    EXPECT_EQ(*from_source, *from_core) << name;
  }
}

TEST(AsmDetectSourcesData, TheTrainerLearnsThePlacementForDlibByDefault) {
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  auto faces = trainer::load_labelled_faces({lfpw});
  ASSERT_TRUE(faces) << faces.error().message();
  auto samples = trainer::read_samples(*faces);
  ASSERT_TRUE(samples) << samples.error().message();
  const trainer::TrainOptions defaults;
  EXPECT_EQ(defaults.detector_cascade, asm_core::kDlibHogName);
  Result<trainer::PlacementResult> dlib = trainer::learn_box_placement(*samples, defaults.detector_cascade, defaults.detect, true);
  ASSERT_TRUE(dlib) << dlib.error().message();
  EXPECT_EQ(dlib->placement.detector, asm_core::kDlibHogName);
  EXPECT_EQ(dlib->tried, static_cast<int>(samples->size()));
  EXPECT_EQ(dlib->matched, dlib->tried) << "dlib finds every LFPW face of faces68";
  EXPECT_EQ(dlib->placement.dx, 0.0) << "symmetric";
  EXPECT_GT(dlib->placement.scale, 0.2);
  EXPECT_LT(dlib->placement.scale, 0.6);

  // The placement maps each matched box onto its face: the mean shape's centroid lands within
  // a tenth of the box width of the true centroid on average (in-sample).
  Result<asm_core::FaceDetector> d = asm_core::FaceDetector::load();
  ASSERT_TRUE(d);
  double off = 0;
  for (const trainer::TrainingSample& s : *samples) {
    auto boxes = d->detect(s.image);
    ASSERT_TRUE(boxes);
    const auto m = asm_core::match_box(*boxes, s.shape);
    ASSERT_TRUE(m);
    const asm_core::FaceBox& b = (*boxes)[*m];
    const Eigen::Vector2d placed = asm_core::box_pose(dlib->placement, b).t;
    off += (placed - s.shape.colwise().mean().transpose()).norm() / b.width;
  }
  EXPECT_LT(off / static_cast<double>(samples->size()), 0.1);

  Result<trainer::PlacementResult> haar = trainer::learn_box_placement(*samples, std::string(asm_core::kDefaultCascadePath), defaults.detect, true);
  ASSERT_TRUE(haar) << haar.error().message();
  EXPECT_EQ(haar->placement.detector, "haarcascade_frontalface_alt2");
  EXPECT_NE(haar->placement.scale, dlib->placement.scale) << "learnt per detector";
  Result<trainer::PlacementResult> bounds = trainer::learn_box_placement(*samples, "", defaults.detect, true);
  ASSERT_TRUE(bounds);
  EXPECT_EQ(bounds->placement.detector, asm_core::kShapeBoundsName);
}

}  // namespace
}  // namespace avateer
