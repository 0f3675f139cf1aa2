// Face detection and box placement (asm_core/detect.h).
#include <gtest/gtest.h>

#include "avateer/asm_core/detect.h"

namespace avateer::asm_core {
namespace {

TEST(AsmDetect, AMissingCascadeIsAnErrorNamingTheFile) {
  DetectOptions o;
  o.cascade = "/nonexistent/haar.xml";
  Result<FaceDetector> d = FaceDetector::load(o);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().kind(), ErrorKind::kIo);
  EXPECT_NE(d.error().message().find("/nonexistent/haar.xml"), std::string::npos) << d.error().message();
  o.cascade = kDefaultCascadePath;
  o.scale_factor = 1.0;
  EXPECT_FALSE(FaceDetector::load(o));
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
