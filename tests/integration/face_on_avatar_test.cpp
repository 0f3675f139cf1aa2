// A recorded face channel from the tracker renders on an avatar (labels gl, data): avateer-track
// tracks the first 30 frames of franck.mp4 offline into a recording; avateer-view draws the CMU
// walk offline on CesiumMan and on RobotExpressive with that recording as its face and without
// it. The two runs' frames differ only in the upper half of the avatar's silhouette (the face, and
// the head that the FaceFrames' head pose turns), and there a compact patch near the top of the
// figure takes the colour of the video's face (its chromaticity, so lighting does not matter),
// textured, which the avatar alone never shows.
#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "avateer/render/device.h"
#include "run_program.h"
#include "testing.h"

namespace avateer {
namespace {

namespace fs = std::filesystem;
using avateer::testing::describe;
using avateer::testing::run_program;
using avateer::testing::ScratchDir;

const std::string kTrack = AVATEER_TRACK_BIN;
const std::string kView = AVATEER_VIEW_BIN;

// The tracker runs its embedded default here, whatever model this machine has installed at the
// default path (tracker/model_path.h).
class NoInstalledModel : public ::testing::Environment {
 public:
  void SetUp() override { ::setenv("AVATEER_FACE_MODEL", "/nonexistent/avateer-test/face.avtm", 1); }
};
const ::testing::Environment* const kNoInstalledModel = ::testing::AddGlobalTestEnvironment(new NoInstalledModel);
constexpr int kTrackedFrames = 30;
// The view takes the recording's messages at their recorded arrival offsets (offline, the tracker
// records as fast as it runs: the first texture comes some milliseconds after the first face), so
// the view draws 40 frames of the 120 fps clip (1/3 s) and the last kCheckedFrames are compared.
constexpr int kViewFrames = 40;
constexpr int kCheckedFrames = 5;
const cv::Size kSize(640, 480);

// Chromaticity (r, g) = (R, G) / (R + G + B) of a mean BGR colour: brightness left out, so a lit
// face keeps its video's colour.
cv::Vec2d chroma(const cv::Scalar& bgr) {
  const double sum = bgr[0] + bgr[1] + bgr[2];
  return sum > 0 ? cv::Vec2d(bgr[2] / sum, bgr[1] / sum) : cv::Vec2d(1.0 / 3, 1.0 / 3);
}
// Pixels bright enough to have a colour whose chromaticity is within kChromaTolerance of `bgr`'s.
constexpr double kChromaTolerance = 0.04;
cv::Mat video_coloured(const cv::Mat& img, const cv::Scalar& bgr) {
  const cv::Vec2d want = chroma(bgr);
  cv::Mat out(img.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      if (p[0] + p[1] + p[2] < 90) continue;
      out.at<std::uint8_t>(r, c) = cv::norm(chroma(cv::Scalar(p[0], p[1], p[2])) - want) < kChromaTolerance ? 255 : 0;
    }
  }
  return out;
}

// Pixels whose largest channel difference from `other` exceeds `threshold`.
cv::Mat differs(const cv::Mat& a, const cv::Mat& other, int threshold) {
  cv::Mat d;
  cv::absdiff(a, other, d);
  std::vector<cv::Mat> ch;
  cv::split(d, ch);
  cv::Mat m = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  return m > threshold;
}

// The face's colour in the video: the mean over the tracked landmarks' box in the first texture.
struct VideoFace {
  cv::Scalar mean_bgr;
  int textures = 0, faces_found = 0;
};
VideoFace video_face(const fs::path& recording) {
  VideoFace out;
  auto rec = schema::read_recording(recording);
  EXPECT_TRUE(rec) << rec.error().message();
  if (!rec) return out;
  std::map<std::uint64_t, Eigen::MatrixX2d> landmarks;
  std::optional<schema::TextureFrame> first;
  for (const auto& m : rec->messages) {
    if (schema::identify_message(m.payload) == schema::MessageKind::kFaceFrame) {
      auto f = schema::decode_face_frame(m.payload, m.subject);
      EXPECT_TRUE(f) << f.error().message();
      if (f && f->landmarks.rows() > 0) {
        ++out.faces_found;
        landmarks[f->sequence] = f->landmarks;
      }
    } else if (schema::identify_message(m.payload) == schema::MessageKind::kTextureFrame) {
      auto t = schema::decode_texture_frame(m.payload, m.subject);
      EXPECT_TRUE(t) << t.error().message();
      ++out.textures;
      if (t && !first) first = *t;
    }
  }
  if (!first || !landmarks.count(first->face_sequence)) {
    ADD_FAILURE() << "no texture with a tracked face in " << recording;
    return out;
  }
  const cv::Mat img = cv::imdecode(first->jpeg, cv::IMREAD_COLOR);
  const Eigen::MatrixX2d& l = landmarks[first->face_sequence];
  // The inner part of the landmarks' box (cheeks, nose, mouth: skin, not hair or background).
  const Eigen::Vector2d lo = l.colwise().minCoeff(), hi = l.colwise().maxCoeff(), c = (lo + hi) / 2, half = (hi - lo) / 4;
  const cv::Rect box(cv::Point(static_cast<int>(c.x() - half.x()), static_cast<int>(c.y() - half.y())),
                     cv::Point(static_cast<int>(c.x() + half.x()), static_cast<int>(c.y() + half.y())));
  out.mean_bgr = cv::mean(img(box & cv::Rect(0, 0, img.cols, img.rows)));
  return out;
}

bool egl_available(std::string* why) {
  auto d = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = 16, .height = 16});
  if (!d) *why = d.error().message();
  return d.ok();
}

class FaceOnAvatar : public ::testing::Test {
 protected:
  // One tracker run for every avatar.
  static void SetUpTestSuite() {
    const fs::path video = avateer::testing::shared_data("video/fgnet_talking_face/franck.mp4");
    if (video.empty()) return;
    scratch_ = std::make_unique<ScratchDir>();
    const fs::path rec = *scratch_ / "franck.avrec";
    track_ = run_program(
        kTrack, {"--video", video.string(), "--max-frames", std::to_string(kTrackedFrames), "--offline", "--record", rec.string(), "--quiet"},
        scratch_->path());
    if (track_.exited && track_.status == 0) recording_ = rec;
  }
  static void TearDownTestSuite() { scratch_.reset(); }

  void check_avatar(const std::string& avatar_name);

  static std::unique_ptr<ScratchDir> scratch_;
  static avateer::testing::ProgramRun track_;
  static fs::path recording_;
};
std::unique_ptr<ScratchDir> FaceOnAvatar::scratch_;
avateer::testing::ProgramRun FaceOnAvatar::track_;
fs::path FaceOnAvatar::recording_;

void FaceOnAvatar::check_avatar(const std::string& avatar_name) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  AVATEER_REQUIRE_DATA(bvh, "body/bvh/cmu_131/131_01.bvh");
  AVATEER_REQUIRE_DATA(avatar, "avatars/" + avatar_name);
  std::string why;
  if (!egl_available(&why)) GTEST_SKIP() << "no EGL surfaceless context: " << why;
  ASSERT_FALSE(recording_.empty()) << "avateer-track " << describe(track_) << ": " << track_.err;
  const VideoFace vf = video_face(recording_);
  ASSERT_GT(vf.faces_found, kTrackedFrames / 2) << "the tracker found the face in " << vf.faces_found << " frames";
  ASSERT_GT(vf.textures, 0);

  ScratchDir dir;
  const std::string size = std::to_string(kSize.width) + "x" + std::to_string(kSize.height);
  for (const char* name : {"with", "without"}) {
    std::vector<std::string> args = {
        "--bvh",  bvh.string(), "--avatar", avatar.string(), "--offscreen", (dir / name).string(), "--frames", std::to_string(kViewFrames),
        "--size", size,         "--no-hud"};
    if (std::string(name) == "with") {
      args.push_back("--face-recording");
      args.push_back(recording_.string());
    }
    const auto run = run_program(kView, args, dir.path());
    ASSERT_EQ(describe(run), "exited with 0") << run.err;
    EXPECT_NE(run.out.find("written " + std::to_string(kViewFrames)), std::string::npos) << run.out;
  }

  for (int i = kViewFrames - kCheckedFrames; i < kViewFrames; ++i) {
    char file[32];
    std::snprintf(file, sizeof file, "frame_%05d.png", i);
    SCOPED_TRACE(avatar_name + " " + file);
    const cv::Mat with = cv::imread((dir / "with" / file).string()), without = cv::imread((dir / "without" / file).string());
    ASSERT_FALSE(with.empty());
    ASSERT_FALSE(without.empty());
    ASSERT_EQ(with.size(), kSize);
    ASSERT_EQ(without.size(), kSize);

    // The avatar's silhouette: what is not the background (the clear colour in the corner).
    const cv::Vec3b bg = without.at<cv::Vec3b>(0, 0);
    const cv::Mat background(without.size(), CV_8UC3, cv::Scalar(bg[0], bg[1], bg[2]));
    const cv::Mat body = differs(without, background, 12);
    const cv::Rect sil = cv::boundingRect(body);
    ASSERT_GT(cv::countNonZero(body), 2000) << "the avatar is drawn";

    // Where the two runs differ: the face, and the head it turns (the FaceFrame's head pose
    // replaces the clip's head rotation), so only in the upper part of the figure.
    const cv::Mat changed = differs(with, without, 30);
    const int n_changed = cv::countNonZero(changed);
    ASSERT_GT(n_changed, 300) << "the face shows";
    const cv::Rect upper(0, 0, kSize.width, sil.y + sil.height / 2);
    EXPECT_GT(cv::countNonZero(changed(upper)), 0.95 * n_changed) << "changed pixels outside the upper half of the silhouette " << sil;

    // The face itself: changed pixels in the colour of the video's face (its chromaticity, so a
    // lit face still counts). Many, in one compact patch at the top of the figure, textured.
    const cv::Mat in_video_colour = video_coloured(with, vf.mean_bgr), was_video_colour = video_coloured(without, vf.mean_bgr);
    const cv::Mat face = changed & in_video_colour;
    const int n = cv::countNonZero(face);
    ASSERT_GT(n, 600) << "pixels in the video face's colour " << chroma(vf.mean_bgr);
    const cv::Rect fb = cv::boundingRect(face);
    EXPECT_LT(fb.area(), sil.area() / 10) << "face box " << fb << " silhouette " << sil;
    EXPECT_GT(n, fb.area() / 3) << "face box " << fb;
    const cv::Moments m = cv::moments(face, true);
    const cv::Point2d centre(m.m10 / m.m00, m.m01 / m.m00);
    EXPECT_LT(centre.y, sil.y + 0.25 * sil.height) << "face centre " << centre << " silhouette " << sil;
    EXPECT_GT(centre.y, sil.y) << "face centre " << centre << " silhouette " << sil;
    EXPECT_NEAR(centre.x, sil.x + sil.width / 2.0, 0.25 * sil.width) << "face centre " << centre << " silhouette " << sil;
    // Without the recording the avatar shows no such colour: it is the video's, not the avatar's.
    EXPECT_LT(cv::countNonZero(was_video_colour), n / 20) << "the avatar's own colours " << chroma(cv::mean(without, body));
    cv::Mat grey;
    cv::cvtColor(with, grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev, face);
    EXPECT_GT(stddev[0], 8.0) << "a textured face, not one flat shade";
    if (i == kViewFrames - 1)
      std::printf("%s: %d changed pixels, %d of the face (box %dx%d) in a silhouette of %dx%d; grey stddev %.1f\n", avatar_name.c_str(), n_changed, n,
                  fb.width, fb.height, sil.width, sil.height, stddev[0]);
  }
  if (::testing::Test::HasFailure()) {
    const std::string keep = ::testing::TempDir() + "face_on_avatar_" + avatar_name;
    std::error_code ec;
    fs::copy(dir.path(), keep, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
    std::cerr << "frames kept in " << keep << "\n";
  }
}

TEST_F(FaceOnAvatar, TheTrackedFaceShowsOnCesiumMan) { check_avatar("CesiumMan.glb"); }
TEST_F(FaceOnAvatar, TheTrackedFaceShowsOnRobotExpressive) { check_avatar("RobotExpressive.glb"); }

}  // namespace
}  // namespace avateer
