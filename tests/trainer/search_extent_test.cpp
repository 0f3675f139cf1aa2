// A valid photo never fails the search: faces from 30 px to the whole image, at every border and
// corner, and boxes partly outside the image, for a profile model and a cascade model trained on
// synthetic faces (synthetic_faces.h). Regression: a 1600 x 1063 photo with an 800 px face whose
// chin touched the bottom edge made the profile search fail inside OpenCV ("pyrDown: Unsupported
// format", or "setSize" with several faces): extract_face_region kept a pointer into a vector of
// cv::Mat that it then grew, whenever a face needed two or more halvings on a searcher's first call.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "avateer/asm_core/search.h"
#include "avateer/trainer/train.h"
#include "synthetic_faces.h"

namespace avateer::trainer {
namespace {

using namespace synthetic;

const asm_core::AsmModel& trained(SearchKind kind) {
  static const asm_core::AsmModel models[2] = {[] {
                                                 std::mt19937 rng(21);
                                                 std::vector<TrainingSample> s;
                                                 for (int k = 0; k < 8; ++k) s.push_back(random_face(rng));
                                                 TrainOptions o;
                                                 o.search = SearchKind::kProfiles;
                                                 o.landmarks = synthetic_landmarks();
                                                 o.detector_cascade.clear();
                                                 return train(s, o).value();
                                               }(),
                                               [] {
                                                 std::mt19937 rng(22);
                                                 std::vector<TrainingSample> s;
                                                 for (int k = 0; k < 8; ++k) s.push_back(random_face(rng));
                                                 TrainOptions o;
                                                 o.landmarks = synthetic_landmarks();
                                                 o.detector_cascade.clear();
                                                 o.cascade.quality = false;
                                                 o.cascade.stages = {{24, 0.5}, {32, 0.3}};
                                                 o.cascade.starts = 2;
                                                 return train(s, o).value();
                                               }()};
  return models[kind == SearchKind::kProfiles ? 0 : 1];
}

// A textured 8-bit BGR photo of the given size (noise and a few shapes, so every level has edges).
cv::Mat photo(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(width) * 7919 + static_cast<std::uint64_t>(height));
  rng.fill(image, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 3);
  cv::circle(image, {width / 2, height / 2}, std::min(width, height) / 3, cv::Scalar(200, 180, 160), -1);
  return image;
}

void expect_fits(const asm_core::AsmModel& model, const cv::Mat& image, const asm_core::FaceBox& box, const std::string& what) {
  // A fresh searcher each time: the defect showed on a searcher's first call for an image.
  Result<asm_core::Searcher> s = asm_core::Searcher::create(model);
  ASSERT_TRUE(s) << s.error().message();
  Status ok = s->fit(image, box);
  ASSERT_TRUE(ok) << what << ": " << ok.error().message();
  EXPECT_TRUE(s->result().shape.allFinite()) << what;
  // And tracking from there, on the same image.
  Status again = s->fit_from(image, s->result().shape);
  ASSERT_TRUE(again) << what << " (tracking): " << again.error().message();
}

class SearchExtent : public ::testing::TestWithParam<SearchKind> {};

TEST_P(SearchExtent, FacesOfEverySizeAtEveryBorderAndCorner) {
  const asm_core::AsmModel& model = trained(GetParam());
  const cv::Mat image = photo(1600, 1063);
  for (const double width : {30.0, 60.0, 120.0, 240.0, 480.0, 800.0, 1063.0, 1600.0}) {
    // Centre, the four corners (box corner on the image corner), the four borders (box centre on
    // the border: half outside), and beyond each corner (three quarters outside).
    const double w = image.cols, h = image.rows;
    const std::vector<std::pair<double, double>> at = {{0.5 * (w - width), 0.5 * (h - width)},
                                                       {0, 0},
                                                       {w - width, 0},
                                                       {0, h - width},
                                                       {w - width, h - width},
                                                       {0.5 * (w - width), -0.5 * width},
                                                       {0.5 * (w - width), h - 0.5 * width},
                                                       {-0.5 * width, 0.5 * (h - width)},
                                                       {w - 0.5 * width, 0.5 * (h - width)},
                                                       {-0.75 * width, -0.75 * width},
                                                       {w - 0.25 * width, h - 0.25 * width},
                                                       {0.5 * (w - width), h - width}};  // the chin on the bottom edge (the reported photo)
    for (const auto& [x, y] : at) {
      expect_fits(model, image, {x, y, width, width},
                  "box " + std::to_string(width) + " px at (" + std::to_string(x) + ", " + std::to_string(y) + ")");
    }
  }
}

TEST_P(SearchExtent, TinyAndOddImages) {
  const asm_core::AsmModel& model = trained(GetParam());
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {7, 5}, {31, 17}, {64, 48}, {2000, 40}, {40, 2000}}) {
    const cv::Mat image = photo(w, h);
    expect_fits(model, image, {0, 0, static_cast<double>(w), static_cast<double>(w)}, std::to_string(w) + " x " + std::to_string(h) + " image");
    expect_fits(model, image, {-10.0 * w, -10.0 * h, 30.0 * w, 30.0 * w}, std::to_string(w) + " x " + std::to_string(h) + ", huge box");
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    expect_fits(model, grey, {0, 0, static_cast<double>(w), static_cast<double>(w)}, "grey " + std::to_string(w) + " x " + std::to_string(h));
  }
}

INSTANTIATE_TEST_SUITE_P(BothSearches, SearchExtent, ::testing::Values(SearchKind::kProfiles, SearchKind::kCascade),
                         [](const ::testing::TestParamInfo<SearchKind>& p) { return p.param == SearchKind::kProfiles ? "profiles" : "cascade"; });

}  // namespace
}  // namespace avateer::trainer
