// The Haar detector on a real photo of ../shared/data/faces68 (label: data).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "avateer/asm_core/detect.h"
#include "avateer/data_schema/ibug_pts.h"
#include "testing.h"

namespace avateer::asm_core {
namespace {

TEST(AsmDetectData, FindsTheFaceInAFaces68Photo) {
  AVATEER_REQUIRE_DATA(image_path, "faces68/helen/2086996835_5.jpg");
  const cv::Mat img = cv::imread(image_path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  Result<Eigen::MatrixX2d> pts = schema::read_pts(std::filesystem::path(image_path).replace_extension(".pts"));
  ASSERT_TRUE(pts) << pts.error().message();
  Result<FaceDetector> d = FaceDetector::load();
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->name(), "haarcascade_frontalface_alt2");
  Result<std::vector<FaceBox>> boxes = d->detect(img);
  ASSERT_TRUE(boxes) << boxes.error().message();
  ASSERT_FALSE(boxes->empty());
  for (std::size_t k = 1; k < boxes->size(); ++k) {
    EXPECT_GE((*boxes)[k - 1].width * (*boxes)[k - 1].height, (*boxes)[k].width * (*boxes)[k].height);
  }
  EXPECT_TRUE(match_box(*boxes, *pts).has_value());
}

}  // namespace
}  // namespace avateer::asm_core
