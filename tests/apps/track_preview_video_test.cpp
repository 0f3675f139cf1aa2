// avateer-track's preview on a real video (labels gl, data), run as a user runs it: the FGNet
// talking-face clip tracked offline for a second, its last frame's preview saved offscreen
// (--screenshot, EGL surfaceless) beside the landmark dump. The picture must show the frame with
// the 68 points where the dump puts them, and the face rebuilt by Algorithm 2 in the right half,
// textured with the frame's skin (not the blue screen behind him, not the background). Skips when
// the clip is absent, or when no OpenGL context can be made here.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "avateer/blendshapes/default_template.h"
#include "run_program.h"
#include "testing.h"
#include "track/preview.h"

namespace avateer::apps {
namespace {

namespace fs = std::filesystem;
using avateer::testing::describe;
using avateer::testing::run_program;
using avateer::testing::ScratchDir;

// Without --model the embedded default must run, whatever this machine has installed.
class NoInstalledModel : public ::testing::Environment {
 public:
  void SetUp() override { ::setenv("AVATEER_FACE_MODEL", "/nonexistent/avateer-test/face.avtm", 1); }
};
const ::testing::Environment* const kNoInstalledModel = ::testing::AddGlobalTestEnvironment(new NoInstalledModel);

constexpr int kFrameWidth = 360, kFrameHeight = 288;  // franck.mp4
constexpr int kFrames = 25;

// The last line of a landmark dump: frame, found, then x0 y0 ... x67 y67.
std::vector<double> last_dump_line(const fs::path& p, int& found) {
  std::ifstream in(p);
  std::string line, last;
  while (std::getline(in, line)) last = line;
  std::istringstream s(last);
  long long frame = 0;
  s >> frame >> found;
  std::vector<double> xy;
  for (double v; s >> v;) xy.push_back(v);
  return xy;
}

bool near(const cv::Vec3b& a, const std::array<float, 4>& rgba, int tolerance) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(a[c] - static_cast<int>(std::lround(rgba[2 - c] * 255))) > tolerance) return false;
  }
  return true;
}

// Skin, lit or in shadow: red leads blue clearly (the blue screen and the grey background do not).
bool skin(const cv::Vec3b& bgr) { return bgr[2] > bgr[0] + 20; }

TEST(TrackPreviewVideo, TheScreenshotShowsThePointsOnTheFrameAndTheTexturedFace) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  ScratchDir dir;
  const fs::path shot = dir / "preview.png", dump = dir / "dump.txt";
  const auto r = run_program(AVATEER_TRACK_BIN,
                             {"--video", video.string(), "--offline", "--quiet", "--max-frames", std::to_string(kFrames), "--screenshot",
                              shot.string(), "--dump-landmarks", dump.string()},
                             dir.path());
  ASSERT_TRUE(r.exited) << describe(r);
  if (r.status != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no OpenGL context here: " << r.err;
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.size(), cv::Size(1280, 480)) << shot;  // TrackPreviewOptions' default size
  int found = 0;
  const std::vector<double> xy = last_dump_line(dump, found);
  ASSERT_EQ(found, 1);
  ASSERT_EQ(xy.size(), 136u);

  // Left half: each of the 68 points is a magenta square at its mapped pixel (below the status bar).
  const TrackPreviewLayout l = track_preview_layout(img.cols, img.rows, kFrameWidth, kFrameHeight);
  int magenta = 0;
  for (int k = 0; k < 68; ++k) {
    const Eigen::Vector2d p = l.image_to_window({xy[2 * k], xy[2 * k + 1]});
    ASSERT_GT(p.y(), kStatusBarHeight + 4) << "point " << k;
    magenta += near(img.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x()))), kCorrespondenceColor, 2);
  }
  EXPECT_EQ(magenta, 68);

  // Right half: the face where the frontal camera sees the template's nose, cheeks and forehead,
  // in skin colours; the half's corners are the background.
  const face::FaceTemplate t = face::generate_default_template({.blendshapes = false});
  const FaceView v = frontal_face_view(t, static_cast<double>(l.right_width) / l.height);
  auto face_pixel = [&](int vertex) {
    const Eigen::Vector4f c = v.projection * v.view * v.model * t.neutral.row(vertex).transpose().cast<float>().homogeneous();
    const Eigen::Vector2f ndc = c.head<2>() / c.w();
    return cv::Point(static_cast<int>(std::lround(l.left_width + (ndc.x() + 1) / 2 * l.right_width - 0.5)),
                     static_cast<int>(std::lround((1 - ndc.y()) / 2 * l.height - 0.5)));
  };
  const std::vector<int>& ib = t.manifest.ibug68;
  // The nose's bridge (between the eyes, and halfway down), and the cheeks halfway from the outer
  // eye corners to the mouth's (not the nose tip: its shadow, lit from above, is dark).
  const std::vector<cv::Point> samples = {face_pixel(ib[27]), face_pixel(ib[29]), (face_pixel(ib[36]) + face_pixel(ib[48])) / 2,
                                          (face_pixel(ib[45]) + face_pixel(ib[54])) / 2};
  for (const cv::Point& p : samples) {
    const cv::Vec3b c = img.at<cv::Vec3b>(p);
    EXPECT_FALSE(near(c, kTrackBackgroundColor, 6)) << "at " << p << ": no face drawn there";
    EXPECT_TRUE(skin(c)) << "at " << p << ": BGR " << c << " is not skin";
  }
  for (const cv::Point corner : {cv::Point(l.left_width + 2, 2), cv::Point(img.cols - 3, 2), cv::Point(img.cols - 3, img.rows - 3)}) {
    EXPECT_TRUE(near(img.at<cv::Vec3b>(corner), kTrackBackgroundColor, 2)) << corner;
  }
  if (::testing::Test::HasFailure()) cv::imwrite(::testing::TempDir() + "track_preview_video.png", img);
}

}  // namespace
}  // namespace avateer::apps
