// The detectors on real photos of ../shared/data/faces68 (label: data): dlib's HOG detector finds
// the faces, its upsampling rule on a photo resized below and above 800 px and on a small face in
// a large image, boxes in the input's pixels; the Haar cascade still finds a face. Recall on the
// whole of faces68 and faces68-large: bench/detect_bench.cpp (bench_detect --recall).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/asm_core/detect.h"
#include "avateer/data_schema/ibug_pts.h"
#include "testing.h"

namespace avateer::asm_core {
namespace {

namespace fs = std::filesystem;

struct Photo {
  cv::Mat image;
  Eigen::MatrixX2d truth;  // 68 x 2, 0-based pixels
};

// A faces68 photo and its points (read with OpenCV; Debian's dlib::load_image decodes JPEGs wrongly).
Photo read_photo(const fs::path& image) {
  Photo p{cv::imread(image.string(), cv::IMREAD_COLOR), {}};
  Result<Eigen::MatrixX2d> pts = schema::read_pts(fs::path(image).replace_extension(".pts"));
  EXPECT_FALSE(p.image.empty()) << image;
  EXPECT_TRUE(pts) << pts.error().message();
  if (pts) p.truth = *pts;
  return p;
}

// The photo scaled by s (cv::resize maps pixel centre x to (x + 0.5) s - 0.5).
Photo scaled(const Photo& p, double s) {
  Photo out;
  cv::resize(p.image, out.image, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  out.truth = ((p.truth.array() + 0.5) * s - 0.5).matrix();
  return out;
}

FaceDetector dlib_detector(const DetectOptions& o = {}) {
  Result<FaceDetector> d = FaceDetector::load(o);
  EXPECT_TRUE(d) << d.error().message();
  return std::move(d).value();
}

void expect_largest_first(const std::vector<FaceBox>& boxes) {
  for (std::size_t k = 1; k < boxes.size(); ++k) {
    EXPECT_GE(boxes[k - 1].width * boxes[k - 1].height, boxes[k].width * boxes[k].height);
  }
}

TEST(AsmDetectData, HaarFindsTheFaceInAFaces68Photo) {
  AVATEER_REQUIRE_DATA(image_path, "faces68/helen/2086996835_5.jpg");
  const Photo p = read_photo(image_path);
  DetectOptions o;
  o.kind = DetectorKind::kHaarCascade;
  Result<FaceDetector> d = FaceDetector::load(o);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->name(), "haarcascade_frontalface_alt2");
  Result<std::vector<FaceBox>> boxes = d->detect(p.image);
  ASSERT_TRUE(boxes) << boxes.error().message();
  ASSERT_FALSE(boxes->empty());
  expect_largest_first(*boxes);
  EXPECT_TRUE(match_box(*boxes, p.truth).has_value());
}

// A subset of faces68 across its sources and sizes (412 x 600 to 1864 x 1529; the 2x pass and the
// 1x pass). On all 21 photos dlib's rule finds 17 (bench_detect --recall).
TEST(AsmDetectData, DlibFindsTheFacesOfFaces68Photos) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  FaceDetector d = dlib_detector();
  for (const char* name : {"lfpw/image_0001.png", "lfpw/image_0002.png", "lfpw/image_0003.png", "lfpw/image_0004.png", "helen/2086996835_5.jpg",
                           "helen/3854178896_1.jpg", "helen/9545523490_2.jpg"}) {
    SCOPED_TRACE(name);
    const Photo p = read_photo(root / name);
    Result<std::vector<FaceBox>> boxes = d.detect(p.image);
    ASSERT_TRUE(boxes) << boxes.error().message();
    expect_largest_first(*boxes);
    EXPECT_TRUE(match_box(*boxes, p.truth).has_value()) << boxes->size() << " boxes, none on the annotated face";
    const bool small = std::min(p.image.cols, p.image.rows) < 800;
    EXPECT_EQ(d.last_passes(), (DetectPasses{!small, small})) << "found at the first pass the rule runs";
  }
}

// The same face below and above 800 px: 2x only, then 1x only; the boxes, in input pixels, sit on
// the scaled ground truth, and the 1x box agrees with the always-2x box of the same image.
TEST(AsmDetectData, TheUpsamplingRuleAndBoxesInInputPixels) {
  AVATEER_REQUIRE_DATA(image_path, "faces68/lfpw/image_0004.png");  // 728 x 1023, face about 220 px
  const Photo p = read_photo(image_path);
  FaceDetector d = dlib_detector();
  const Photo below = scaled(p, 0.7);  // 510 x 716
  Result<std::vector<FaceBox>> b = d.detect(below.image);
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_EQ(d.last_passes(), (DetectPasses{false, true}));
  const auto mb = match_box(*b, below.truth);
  ASSERT_TRUE(mb);

  const Photo above = scaled(p, 1.2);  // 874 x 1228
  Result<std::vector<FaceBox>> a = d.detect(above.image);
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(d.last_passes(), (DetectPasses{true, false}));
  const auto ma = match_box(*a, above.truth);
  ASSERT_TRUE(ma);
  // The same face: box centre and width scale with the image (dlib's boxes step in scale, ~10%).
  const FaceBox& fb = (*b)[*mb];
  const FaceBox& fa = (*a)[*ma];
  const double s = 1.2 / 0.7;
  EXPECT_NEAR(fa.centre().x(), (fb.centre().x() + 0.5) * s - 0.5, 0.1 * fa.width);
  EXPECT_NEAR(fa.centre().y(), (fb.centre().y() + 0.5) * s - 0.5, 0.1 * fa.width);
  EXPECT_NEAR(fa.width / (fb.width * s), 1.0, 0.2);

  DetectOptions twice;
  twice.upsampling = Upsampling::kAlways;
  FaceDetector d2 = dlib_detector(twice);
  Result<std::vector<FaceBox>> a2 = d2.detect(above.image);
  ASSERT_TRUE(a2) << a2.error().message();
  EXPECT_EQ(d2.last_passes(), (DetectPasses{false, true}));
  const auto ma2 = match_box(*a2, above.truth);
  ASSERT_TRUE(ma2);
  const FaceBox& f2 = (*a2)[*ma2];
  EXPECT_NEAR(f2.centre().x(), fa.centre().x(), 0.1 * fa.width) << "the 2x box is halved back into input pixels";
  EXPECT_NEAR(f2.centre().y(), fa.centre().y(), 0.1 * fa.width);
  EXPECT_NEAR(f2.width / fa.width, 1.0, 0.2);
}

// A large image (800 x 800) whose only face is too small for 1x (about 33 px): 1x finds
// nothing, the 2x pass finds it, and its box is in the large image's pixels.
TEST(AsmDetectData, ALargeImageWithASmallFaceGetsThe2xPass) {
  AVATEER_REQUIRE_DATA(image_path, "faces68/lfpw/image_0004.png");
  const Photo small = scaled(read_photo(image_path), 0.12);  // 146 x 205, face about 44 px
  cv::Mat canvas(1000, 1000, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Point at(400, 300);
  small.image.copyTo(canvas(cv::Rect(at, small.image.size())));
  Eigen::MatrixX2d truth = small.truth;
  truth.col(0).array() += at.x;
  truth.col(1).array() += at.y;
  DetectOptions once;
  once.upsampling = Upsampling::kNever;
  FaceDetector d1 = dlib_detector(once);
  Result<std::vector<FaceBox>> b1 = d1.detect(canvas);
  ASSERT_TRUE(b1) << b1.error().message();
  EXPECT_TRUE(b1->empty()) << "1x alone misses a 33 px face: " << b1->size() << " boxes, first " << (b1->empty() ? 0.0 : (*b1)[0].width)
                           << " wide at " << (b1->empty() ? 0.0 : (*b1)[0].x) << "," << (b1->empty() ? 0.0 : (*b1)[0].y);
  FaceDetector d = dlib_detector();
  Result<std::vector<FaceBox>> b = d.detect(canvas);
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_EQ(d.last_passes(), (DetectPasses{true, true}));
  EXPECT_TRUE(match_box(*b, truth)) << b->size() << " boxes";
}

}  // namespace
}  // namespace avateer::asm_core
