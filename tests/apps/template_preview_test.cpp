// avateer-template preview, run as a user runs it (EGL surfaceless; llvmpipe is enough): facts of
// the PNGs it writes, read back with OpenCV. The camera (preview.cpp) sits on +Z looking at the
// face with +Y up, so the face's own LEFT (+X) is the viewer's right: image columns >= width/2.
// Skips, with the program's message, when it reports that no OpenGL context can be made.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_program.h"
#include "testing.h"

namespace avateer::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kSize = 320;
constexpr int kForeground = 12;  // a pixel is face when a channel differs this much from the background
constexpr int kChanged = 20;     // grey levels: a pixel changed between two renders

// The program's exit code 3 and message for "no OpenGL context here" (not a broken picture).
bool context_unavailable(int status, const std::string& err) { return status == 3 && err.find("no OpenGL context:") != std::string::npos; }

cv::Mat grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::transform(bgr, g, cv::Matx13f(1 / 3.f, 1 / 3.f, 1 / 3.f));
  return g;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? static_cast<double>(inter) / uni : 0;
}

// Where the non-zero pixels of a mask are: how many, their centroid, the share right of centre.
struct Spread {
  int count = 0;
  double cx = 0, cy = 0, right = 0;
  cv::Rect box;
};
Spread spread(const cv::Mat& mask) {
  Spread s;
  std::vector<cv::Point> pts;
  cv::findNonZero(mask, pts);
  s.count = static_cast<int>(pts.size());
  if (pts.empty()) return s;
  int right = 0, x0 = mask.cols, y0 = mask.rows, x1 = -1, y1 = -1;
  for (const cv::Point& p : pts) {
    s.cx += p.x;
    s.cy += p.y;
    right += p.x >= mask.cols / 2;
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  }
  s.cx /= s.count;
  s.cy /= s.count;
  s.right = static_cast<double>(right) / s.count;
  s.box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  return s;
}

class TemplatePreview : public ::testing::Test {
 protected:
  void SetUp() override {
    const ProgramRun gen = run_program(AVATEER_TEMPLATE_BIN, {"generate", glb_.string()}, dir_.path());
    ASSERT_EQ(describe(gen), "exited with 0") << gen.err;
    const fs::path png = dir_ / "front.png";
    const ProgramRun run = preview(png, {"--pose", "0,0,0"});
    if (run.exited && run.status != 0 && context_unavailable(run.status, run.err)) GTEST_SKIP() << "no OpenGL context: " << run.err;
    ASSERT_EQ(describe(run), "exited with 0") << run.err;
    front_ = cv::imread(png.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(front_.empty()) << png;
    background_ = front_.at<cv::Vec3b>(0, 0);
    front_mask_ = mask(front_);
  }

  ProgramRun preview(const fs::path& png, const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"preview", glb_.string(), png.string(), "--size", std::to_string(kSize)};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_program(AVATEER_TEMPLATE_BIN, args, dir_.path());
  }

  // Renders and reads back one image; empty (with a failure recorded) when the program fails.
  cv::Mat render(const std::string& name, const std::vector<std::string>& extra) {
    const fs::path png = dir_ / (name + ".png");
    const ProgramRun run = preview(png, extra);
    EXPECT_EQ(describe(run), "exited with 0") << name << ": " << run.err;
    cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
    EXPECT_FALSE(image.empty()) << png;
    return image;
  }

  cv::Mat mask(const cv::Mat& bgr) const {
    cv::Mat diff;
    cv::absdiff(bgr, cv::Scalar(background_[0], background_[1], background_[2]), diff);
    std::vector<cv::Mat> c;
    cv::split(diff, c);
    return cv::max(cv::max(c[0], c[1]), c[2]) > kForeground;
  }

  // Pixels of the face (in either image) whose grey level differs from the front view's by > kChanged.
  cv::Mat changed_from_front(const cv::Mat& bgr) const {
    cv::Mat d;
    cv::absdiff(grey(bgr), grey(front_), d);
    return (d > kChanged) & (front_mask_ | mask(bgr));
  }

  ScratchDir dir_;
  const fs::path glb_ = dir_ / "face.glb";
  cv::Mat front_, front_mask_;
  cv::Vec3b background_;
};

TEST_F(TemplatePreview, FrontViewHasTheRequestedSizeAndAFaceInTheMiddle) {
  EXPECT_EQ(front_.cols, kSize);
  EXPECT_EQ(front_.rows, kSize);
  // A uniform dark background: all four corners alike, every channel below 60.
  for (const cv::Point c : {cv::Point(kSize - 1, 0), cv::Point(0, kSize - 1), cv::Point(kSize - 1, kSize - 1)}) {
    EXPECT_EQ(front_.at<cv::Vec3b>(c), background_) << c;
  }
  for (int k = 0; k < 3; ++k) EXPECT_LT(background_[k], 60);
  const Spread s = spread(front_mask_);
  const double coverage = static_cast<double>(s.count) / (kSize * kSize);
  std::cout << "front: coverage " << coverage << ", box " << s.box << ", centroid (" << s.cx << ", " << s.cy << ")\n";
  EXPECT_GT(coverage, 0.2);
  EXPECT_LT(coverage, 0.8);
  EXPECT_NEAR(s.cx, kSize / 2.0, 0.02 * kSize);
  EXPECT_GT(s.box.x, 0);  // the whole face is in view, not cut at the border
  EXPECT_GT(s.box.y, 0);
  EXPECT_LT(s.box.br().x, kSize);
  EXPECT_LT(s.box.br().y, kSize);
  EXPECT_GT(front_mask_.at<unsigned char>(kSize / 2, kSize / 2), 0);
}

TEST_F(TemplatePreview, FrontViewIsMirrorSymmetricAndThreeQuarterIsNot) {
  cv::Mat flipped;
  cv::flip(front_mask_, flipped, 1);
  const double front_iou = iou(front_mask_, flipped);
  const cv::Mat turned = render("three_quarter", {"--pose", "35,10,0"});
  ASSERT_FALSE(turned.empty());
  const cv::Mat turned_mask = mask(turned);
  cv::flip(turned_mask, flipped, 1);
  const double turned_iou = iou(turned_mask, flipped);
  const double coverage = static_cast<double>(cv::countNonZero(turned_mask)) / (kSize * kSize);
  // Shading is not symmetric: the Lambert light (render/program.h) is above and to the viewer's
  // right, so the right half of the face is the brighter.
  const cv::Mat g = grey(front_), right = front_mask_.clone();
  right(cv::Rect(0, 0, kSize / 2, kSize)) = 0;
  const double mean_right = cv::mean(g, right)[0], mean_left = cv::mean(g, front_mask_ & ~right)[0];
  std::cout << "mirror IoU: front " << front_iou << ", three-quarter " << turned_iou << "; three-quarter coverage " << coverage
            << "; front mean grey left " << mean_left << ", right " << mean_right << "\n";
  EXPECT_GT(front_iou, 0.9);
  EXPECT_GT(mean_right, mean_left + 5);
  EXPECT_LT(turned_iou, 0.9);
  EXPECT_GT(coverage, 0.15);
  EXPECT_GT(cv::countNonZero(changed_from_front(turned)), 0.2 * cv::countNonZero(front_mask_));
}

struct Expression {
  std::string name;
  std::vector<std::string> weights;
  bool lower;      // the change lies in the lower half of the face (else the upper half)
  bool left_only;  // only the face's left (+X, the viewer's right) changes
};

TEST_F(TemplatePreview, ExpressionsChangeTheirPartOfTheFace) {
  const Spread face = spread(front_mask_);
  const double middle = face.box.y + face.box.height / 2.0;
  const std::vector<Expression> expressions = {
      {"smile", {"AU12_L=1", "AU12_R=1"}, true, false},  {"jaw_drop", {"AU26=1"}, true, false},
      {"blink", {"AU45_L=1", "AU45_R=1"}, false, false}, {"brows_up", {"AU1_L=1", "AU1_R=1", "AU2_L=1", "AU2_R=1"}, false, false},
      {"wink_left", {"AU45_L=1"}, false, true},
  };
  for (const Expression& e : expressions) {
    SCOPED_TRACE(e.name);
    std::vector<std::string> args = {"--weights"};
    args.insert(args.end(), e.weights.begin(), e.weights.end());
    const cv::Mat image = render(e.name, args);
    ASSERT_FALSE(image.empty());
    ASSERT_EQ(image.size(), front_.size());
    const Spread c = spread(changed_from_front(image));
    std::cout << e.name << ": " << c.count << " pixels changed, centroid (" << c.cx << ", " << c.cy << "), " << c.right * 100
              << "% on the viewer's right; face middle row " << middle << "\n";
    EXPECT_GE(c.count, 40);
    if (c.count == 0) continue;
    if (e.lower) {
      EXPECT_GT(c.cy, middle);
    } else {
      EXPECT_LT(c.cy, middle);
    }
    if (e.left_only) {
      EXPECT_GT(c.right, 0.98);
    } else {
      EXPECT_GT(c.right, 0.3);
      EXPECT_LT(c.right, 0.7);
    }
  }
}

TEST_F(TemplatePreview, JawDropLowersTheChin) {
  const cv::Mat open = render("jaw_drop", {"--weights", "AU26=1"});
  ASSERT_FALSE(open.empty());
  const Spread closed_face = spread(front_mask_), open_face = spread(mask(open));
  std::cout << "chin row: neutral " << closed_face.box.br().y << ", AU26=1 " << open_face.box.br().y << "\n";
  EXPECT_GE(open_face.box.br().y, closed_face.box.br().y + 2);
}

TEST_F(TemplatePreview, WireframeDrawsEdgesOverTheFace) {
  const cv::Mat wire = render("wireframe", {"--wireframe"});
  ASSERT_FALSE(wire.empty());
  const int changed = cv::countNonZero(changed_from_front(wire));
  std::cout << "wireframe: " << changed << " pixels changed\n";
  EXPECT_GT(changed, 0.05 * cv::countNonZero(front_mask_));
}

}  // namespace
}  // namespace avateer::testing
