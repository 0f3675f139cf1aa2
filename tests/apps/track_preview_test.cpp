// avateer-track's preview (apps/track/preview.h): the letterbox mapping by numbers, then pictures
// drawn offscreen (EGL surfaceless; llvmpipe is enough) and read back. The synthetic scene is the
// default template posed frontally in front of a pinhole camera: its projected vertices are the
// landmarks, and Algorithm 2 rebuilds the face from them. The frame is split into four coloured
// quadrants at the nose tip, so that where the face's texture comes from shows in its colours.
// Skips when no OpenGL context (or, for the window test, no display) is available.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <set>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/posing.h"
#include "avateer/blendshapes/reconstruct_face.h"
#include "track/preview.h"

namespace avateer::apps {
namespace {

const face::FaceTemplate& tmpl() {
  static const face::FaceTemplate t = face::generate_default_template({.blendshapes = false});
  return t;
}

// Quadrant colours (BGR) of the synthetic frame, split at the nose tip's pixel.
const cv::Vec3b kTopLeft(0, 0, 255);        // red: the face's right brow (image left, top)
const cv::Vec3b kTopRight(0, 255, 0);       // green
const cv::Vec3b kBottomLeft(255, 0, 0);     // blue
const cv::Vec3b kBottomRight(0, 255, 255);  // yellow

cv::Vec3b bgr(const std::array<float, 4>& c) {
  return cv::Vec3b(static_cast<uchar>(std::lround(c[2] * 255)), static_cast<uchar>(std::lround(c[1] * 255)),
                   static_cast<uchar>(std::lround(c[0] * 255)));
}

bool near(const cv::Vec3b& a, const cv::Vec3b& b, int tolerance) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(a[c] - b[c]) > tolerance) return false;
  }
  return true;
}

std::string str(const cv::Vec3b& p) { return "BGR(" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) + ")"; }

struct Scene {
  cv::Mat image;
  Eigen::MatrixX2d landmarks;
  face::ReconstructedFace face;
  Eigen::Vector2d nose;  // the split point, image pixels
};

// The template, frontal, filling about 60% of the frame's height; quadrant colours or one colour.
Scene make_scene(int width, int height, const cv::Vec3b* flat = nullptr) {
  face::FaceState s;
  s.pose.translation = Eigen::Vector3d(0, 0.02, -0.6);  // the face's box centre (y = -0.02) on the axis
  s.camera.model = schema::CameraModel::kPinhole;
  s.camera.focal_px = 0.6 * height / 0.19 * 0.6;
  s.camera.principal_px = Eigen::Vector2d(width / 2.0, height / 2.0);
  Scene sc;
  sc.landmarks = face::pose_face(tmpl(), s).value().landmarks;
  sc.face = face::reconstruct_face(sc.landmarks, width, height, tmpl()).value();
  sc.nose = sc.landmarks.row(tmpl().manifest.ibug68[30]).transpose();
  sc.image.create(height, width, CV_8UC3);
  const int nx = static_cast<int>(std::lround(sc.nose.x())), ny = static_cast<int>(std::lround(sc.nose.y()));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      sc.image.at<cv::Vec3b>(y, x) = flat ? *flat : y < ny ? (x < nx ? kTopLeft : kTopRight) : (x < nx ? kBottomLeft : kBottomRight);
    }
  }
  return sc;
}

TrackPreviewFrame frame_of(const Scene& sc, bool found = true, const std::string& status = "30 fps  fit 0.91") {
  return {&sc.image, found, found ? sc.landmarks : Eigen::MatrixX2d(), found ? &sc.face : nullptr, status};
}

cv::Vec3b at(const cv::Mat& image, const Eigen::Vector2d& p) {
  return image.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x())));
}

// Where the right half draws a template-space point (window pixel-centre coordinates).
Eigen::Vector2d face_pixel(const TrackPreviewLayout& l, const Eigen::Vector3d& v) {
  const FaceView f = frontal_face_view(tmpl(), static_cast<double>(l.right_width) / l.height);
  const Eigen::Vector4f c = f.projection * f.view * f.model * Eigen::Vector4f(v.x(), v.y(), v.z(), 1);
  const Eigen::Vector2f ndc = c.head<2>() / c.w();
  return {l.left_width + (ndc.x() + 1) / 2 * l.right_width - 0.5, (1 - ndc.y()) / 2 * l.height - 0.5};
}

#define OPEN_OR_SKIP(var, ...)                                                                \
  auto var##_made = TrackPreview::open(tmpl(), __VA_ARGS__);                                  \
  if (!var##_made) {                                                                          \
    if (var##_made.error().kind() == ErrorKind::kUnsupported) {                               \
      GTEST_SKIP() << "no OpenGL context (or window) here: " << var##_made.error().message(); \
    }                                                                                         \
    FAIL() << var##_made.error().message();                                                   \
  }                                                                                           \
  TrackPreview& var = var##_made.value()

cv::Mat show_and_read(TrackPreview& p, const TrackPreviewFrame& f) {
  Result<bool> shown = p.show(f);
  EXPECT_TRUE(shown) << shown.error().message();
  if (shown) {
    EXPECT_TRUE(*shown);
  }
  auto image = p.read_pixels();
  EXPECT_TRUE(image) << image.error().message();
  return image ? *image : cv::Mat();
}

// --- The letterbox, by numbers (no GL) ---

TEST(TrackPreviewLayout, LetterboxesTheImageInTheLeftHalf) {
  // 360 x 288 in a 640 x 480 half: the height binds, s = 480 / 288, bars of 20 columns each side.
  const TrackPreviewLayout l = track_preview_layout(1280, 480, 360, 288);
  EXPECT_EQ(l.left_width, 640);
  EXPECT_EQ(l.right_width, 640);
  EXPECT_EQ(l.height, 480);
  EXPECT_DOUBLE_EQ(l.image_scale, 480.0 / 288);
  EXPECT_DOUBLE_EQ(l.image_x, 20);
  EXPECT_DOUBLE_EQ(l.image_y, 0);
  // X = image_x + (x + 0.5) s - 0.5: pixel (0, 0)'s centre is half a scaled pixel inside the corner.
  const Eigen::Vector2d first = l.image_to_window({0, 0});
  EXPECT_NEAR(first.x(), 20 + 0.5 * 480 / 288 - 0.5, 1e-12);
  EXPECT_NEAR(first.y(), 0.5 * 480 / 288 - 0.5, 1e-12);
  // The image's edges (pixel-centre -0.5 and W - 0.5) land on the letterbox's edges.
  EXPECT_NEAR(l.image_to_window({-0.5, -0.5}).x(), 20 - 0.5, 1e-12);
  EXPECT_NEAR(l.image_to_window({359.5, 287.5}).x(), 620 - 0.5, 1e-9);
  EXPECT_NEAR(l.image_to_window({359.5, 287.5}).y(), 480 - 0.5, 1e-9);
}

TEST(TrackPreviewLayout, WideImagesGetBarsAboveAndBelowOddWidthsGiveTheRightHalfTheExtraColumn) {
  const TrackPreviewLayout l = track_preview_layout(1281, 480, 1280, 480);  // half: 640 x 480
  EXPECT_EQ(l.left_width, 640);
  EXPECT_EQ(l.right_width, 641);
  EXPECT_DOUBLE_EQ(l.image_scale, 0.5);
  EXPECT_DOUBLE_EQ(l.image_x, 0);
  EXPECT_DOUBLE_EQ(l.image_y, 120);
  EXPECT_NEAR(l.image_to_window({0, 0}).y(), 120 + 0.25 - 0.5, 1e-12);
  // Same size: the identity (plus the offset).
  const TrackPreviewLayout same = track_preview_layout(1280, 480, 640, 480);
  EXPECT_EQ(same.image_to_window({12, 34}), Eigen::Vector2d(12, 34));
}

TEST(TrackPreviewLayout, NothingFitsGivesTheEmptyLayout) {
  EXPECT_EQ(track_preview_layout(1, 480, 640, 480).image_scale, 0);
  EXPECT_EQ(track_preview_layout(1280, 0, 640, 480).left_width, 0);
  EXPECT_EQ(track_preview_layout(1280, 480, 0, 480).image_scale, 0);
}

// --- Pictures ---

TEST(TrackPreview, LandmarksAppearAtTheirMappedPixels) {
  OPEN_OR_SKIP(preview, {.offscreen = true});
  const Scene sc = make_scene(360, 288);
  const cv::Mat img = show_and_read(preview, frame_of(sc));
  ASSERT_EQ(img.size(), cv::Size(1280, 480));
  ASSERT_EQ(img.type(), CV_8UC3);
  const TrackPreviewLayout l = track_preview_layout(1280, 480, 360, 288);
  const std::vector<int>& ib = tmpl().manifest.ibug68;
  for (int k : {8, 19, 30, 36, 45, 48, 54}) {
    const Eigen::Vector2d p = l.image_to_window(sc.landmarks.row(ib[k]).transpose());
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {  // a 6-pixel point covers its pixel and two more each way
        const cv::Vec3b got = at(img, p + Eigen::Vector2d(dx, dy));
        EXPECT_TRUE(near(got, bgr(kCorrespondenceColor), 2))
            << "ibug point " << k << " at (" << p.transpose() << ") + (" << dx << ", " << dy << "): " << str(got);
      }
    }
  }
  // Other landmarks, far from the 68 and below the status bar, are small white points.
  const std::set<int> in68(ib.begin(), ib.end());
  int checked = 0;
  for (int i = 0; i < tmpl().vertex_count() && checked < 8; i += 37) {
    if (in68.count(i)) continue;
    const Eigen::Vector2d p = l.image_to_window(sc.landmarks.row(i).transpose());
    bool clear = p.y() > kStatusBarHeight + 4;
    for (int v : ib) clear = clear && (l.image_to_window(sc.landmarks.row(v).transpose()) - p).cwiseAbs().maxCoeff() > 6;
    if (!clear) continue;
    EXPECT_TRUE(near(at(img, p), bgr(kLandmarkColor), 2)) << "vertex " << i << ": " << str(at(img, p));
    ++checked;
  }
  EXPECT_GE(checked, 4);
  // The frame around the face, and the background in the letterbox bars (columns [0, 20)).
  EXPECT_TRUE(near(at(img, l.image_to_window({5, 280})), kBottomLeft, 2)) << str(at(img, l.image_to_window({5, 280})));
  EXPECT_TRUE(near(at(img, l.image_to_window({354, 280})), kBottomRight, 2));
  EXPECT_TRUE(near(at(img, l.image_to_window({5, 40})), kTopLeft, 2));
  EXPECT_TRUE(near(at(img, l.image_to_window({354, 40})), kTopRight, 2));
  for (int y = kStatusBarHeight; y < 480; y += 7) {
    EXPECT_TRUE(near(img.at<cv::Vec3b>(y, 10), bgr(kTrackBackgroundColor), 2)) << "row " << y;
    EXPECT_TRUE(near(img.at<cv::Vec3b>(y, 630), bgr(kTrackBackgroundColor), 2)) << "row " << y;
  }
  // The status marker: found.
  const Eigen::Vector2d marker(kStatusMarkerOffset + kStatusMarkerSize / 2, kStatusMarkerOffset + kStatusMarkerSize / 2);
  EXPECT_TRUE(near(at(img, marker), bgr(kFoundColor), 2)) << str(at(img, marker));
}

TEST(TrackPreview, TheFaceFillsItsRegionOfTheRightHalfAndNothingElse) {
  OPEN_OR_SKIP(preview, {.offscreen = true});
  const Scene sc = make_scene(360, 288);
  const cv::Mat img = show_and_read(preview, frame_of(sc));
  const TrackPreviewLayout l = track_preview_layout(1280, 480, 360, 288);
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (Eigen::Index i = 0; i < sc.face.vertices.rows(); ++i) {
    const Eigen::Vector2d p = face_pixel(l, sc.face.vertices.row(i).transpose());
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  ASSERT_GT(lo.x(), l.left_width + 10);  // the framing keeps the face inside the half
  ASSERT_LT(hi.x(), 1280 - 10);
  ASSERT_GT(lo.y(), 5);
  ASSERT_LT(hi.y(), 475);
  EXPECT_GT(hi.y() - lo.y(), 300);  // and fills most of its height
  int outside_bad = 0, inside_face = 0, inside = 0;
  for (int y = 0; y < 480; ++y) {
    for (int x = l.left_width; x < 1280; ++x) {
      const bool bg = near(img.at<cv::Vec3b>(y, x), bgr(kTrackBackgroundColor), 2);
      if (x < lo.x() - 2 || x > hi.x() + 2 || y < lo.y() - 2 || y > hi.y() + 2) {
        outside_bad += !bg;
      } else {
        ++inside;
        inside_face += !bg;
      }
    }
  }
  EXPECT_EQ(outside_bad, 0);
  EXPECT_GT(inside_face, inside / 2);  // the face covers most of its box (eye and mouth holes aside)
  const std::vector<int>& ib = tmpl().manifest.ibug68;
  for (int k : {28, 30, 33, 2, 14}) {  // nose, cheeks: inside the surface
    const Eigen::Vector2d p = face_pixel(l, sc.face.vertices.row(ib[k]).transpose());
    EXPECT_FALSE(near(at(img, p), bgr(kTrackBackgroundColor), 6)) << "ibug point " << k << ": " << str(at(img, p));
  }
}

TEST(TrackPreview, TheFaceIsTexturedFromTheFrameTheRightWayUp) {
  OPEN_OR_SKIP(preview, {.offscreen = true, .lit = false});
  const Scene sc = make_scene(360, 288);
  const cv::Mat img = show_and_read(preview, frame_of(sc));
  const TrackPreviewLayout l = track_preview_layout(1280, 480, 360, 288);
  const std::vector<int>& ib = tmpl().manifest.ibug68;
  // iBUG 19 / 24 are the right / left brows (image left / right, above the nose tip); 3 / 13 the
  // jaw below it. Frontal, the face's right is on the viewer's left in both halves.
  const std::pair<int, cv::Vec3b> expected[] = {{19, kTopLeft}, {24, kTopRight}, {3, kBottomLeft}, {13, kBottomRight}};
  for (const auto& [k, colour] : expected) {
    const Eigen::Vector2d p = face_pixel(l, sc.face.vertices.row(ib[k]).transpose());
    EXPECT_TRUE(near(at(img, p), colour, 8)) << "ibug point " << k << " at (" << p.transpose() << "): " << str(at(img, p)) << ", expected "
                                             << str(colour);
  }
}

TEST(TrackPreview, ARedFrameGivesARedFaceLitOrNot) {
  const cv::Vec3b red(0, 0, 255);
  const Scene sc = make_scene(360, 288, &red);
  const TrackPreviewLayout l = track_preview_layout(1280, 480, 360, 288);
  for (bool lit : {true, false}) {
    OPEN_OR_SKIP(preview, {.offscreen = true, .lit = lit});
    const cv::Mat img = show_and_read(preview, frame_of(sc));
    for (int k : {28, 30, 33, 2, 14}) {
      const cv::Vec3b p = at(img, face_pixel(l, sc.face.vertices.row(tmpl().manifest.ibug68[k]).transpose()));
      EXPECT_GT(p[2], 60) << (lit ? "lit" : "unlit") << ", ibug point " << k << ": " << str(p);
      EXPECT_LT(p[0], 8) << str(p);
      EXPECT_LT(p[1], 8) << str(p);
      if (!lit) {
        EXPECT_TRUE(near(p, red, 3)) << str(p);
      }
    }
  }
}

TEST(TrackPreview, ALostFaceShowsTheFrameAndTheLostMarkerOnly) {
  OPEN_OR_SKIP(preview, {.offscreen = true});
  const Scene sc = make_scene(360, 288);
  ASSERT_TRUE(preview.show(frame_of(sc)));  // found first: the lost frame must clear it all
  const cv::Mat img = show_and_read(preview, frame_of(sc, false, "lost 0.3 s"));
  const TrackPreviewLayout l = track_preview_layout(1280, 480, 360, 288);
  int magenta = 0, right_not_bg = 0;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 1280; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (x < l.left_width)
        magenta += near(p, bgr(kCorrespondenceColor), 10);
      else
        right_not_bg += !near(p, bgr(kTrackBackgroundColor), 2);
    }
  }
  EXPECT_EQ(magenta, 0);
  EXPECT_EQ(right_not_bg, 0);
  EXPECT_TRUE(near(at(img, l.image_to_window({5, 280})), kBottomLeft, 2));
  const Eigen::Vector2d marker(kStatusMarkerOffset + kStatusMarkerSize / 2, kStatusMarkerOffset + kStatusMarkerSize / 2);
  EXPECT_TRUE(near(at(img, marker), bgr(kLostColor), 2)) << str(at(img, marker));
  // The status band darkens the frame under it, but lets it show (red stays reddest).
  const cv::Vec3b band = at(img, l.image_to_window({150, 2}));  // top left: red, right of the text
  EXPECT_LT(band[2], 200);
  EXPECT_GT(band[2], band[0] + 20);
}

TEST(TrackPreview, FramesOfOtherSizesAreLetterboxedByTheirOwnSize) {
  OPEN_OR_SKIP(preview, {.offscreen = true});
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(200, 400), cv::Size(1280, 720), cv::Size(360, 288)}) {
    const Scene sc = make_scene(size.width, size.height);
    const cv::Mat img = show_and_read(preview, frame_of(sc));
    const TrackPreviewLayout l = track_preview_layout(1280, 480, size.width, size.height);
    const Eigen::Vector2d p = l.image_to_window(sc.landmarks.row(tmpl().manifest.ibug68[8]).transpose());
    EXPECT_TRUE(near(at(img, p), bgr(kCorrespondenceColor), 2)) << size << ": " << str(at(img, p));
    EXPECT_TRUE(near(at(img, l.image_to_window({2, size.height - 3.0})), kBottomLeft, 2)) << size;
    if (l.image_x >= 2) {
      EXPECT_TRUE(near(img.at<cv::Vec3b>(479, 0), bgr(kTrackBackgroundColor), 2)) << size;
    }
    if (l.image_y >= 2) {
      EXPECT_TRUE(near(img.at<cv::Vec3b>(479, 320), bgr(kTrackBackgroundColor), 2)) << size;
    }
  }
}

TEST(TrackPreview, BadFramesAreErrorsAndChangeNothing) {
  OPEN_OR_SKIP(preview, {.offscreen = true});
  const Scene sc = make_scene(360, 288);
  const cv::Mat good = show_and_read(preview, frame_of(sc));
  auto expect_invalid = [&](const TrackPreviewFrame& f, const std::string& field) {
    Result<bool> r = preview.show(f);
    ASSERT_FALSE(r) << field;
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid) << r.error().message();
    EXPECT_EQ(r.error().field(), field) << r.error().message();
  };
  TrackPreviewFrame f = frame_of(sc);
  f.image = nullptr;
  expect_invalid(f, "frame.image");
  const cv::Mat empty, gray(288, 360, CV_8UC1, cv::Scalar(9)), bgra(288, 360, CV_8UC4);
  f.image = &empty;
  expect_invalid(f, "frame.image");
  f.image = &gray;
  expect_invalid(f, "frame.image");
  f.image = &bgra;
  expect_invalid(f, "frame.image");
  f = frame_of(sc);
  f.landmarks = Eigen::MatrixX2d();  // found, but no landmarks
  expect_invalid(f, "frame.landmarks");
  f.landmarks = sc.landmarks.topRows(68);
  expect_invalid(f, "frame.landmarks");
  f.landmarks = sc.landmarks;
  f.landmarks(17, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(f, "frame.landmarks[17]");
  face::ReconstructedFace bad = sc.face;
  bad.vertices.conservativeResize(10, 3);
  f = frame_of(sc);
  f.face = &bad;
  expect_invalid(f, "frame.face.vertices");
  bad = sc.face;
  bad.texcoords(3, 0) = std::numeric_limits<double>::infinity();
  expect_invalid(f, "frame.face.texcoords[3]");
  // Nothing was drawn: the picture is the last good one.
  auto after = preview.read_pixels();
  ASSERT_TRUE(after);
  EXPECT_EQ(cv::norm(*after, good, cv::NORM_INF), 0);
  // And a good frame still shows.
  EXPECT_EQ(cv::norm(show_and_read(preview, frame_of(sc)), good, cv::NORM_INF), 0);
}

TEST(TrackPreview, OpenRefusesBadOptionsAndTemplates) {
  auto narrow = TrackPreview::open(tmpl(), {.width = 1, .offscreen = true});
  ASSERT_FALSE(narrow);
  EXPECT_EQ(narrow.error().kind(), ErrorKind::kInvalid);
  face::FaceTemplate no_triangles = tmpl();
  no_triangles.triangles.resize(0, 3);
  auto t = TrackPreview::open(no_triangles, {.offscreen = true});
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().field(), "template.triangles");
  face::FaceTemplate bad_map = tmpl();
  bad_map.manifest.ibug68[5] = bad_map.vertex_count();
  auto m = TrackPreview::open(bad_map, {.offscreen = true});
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().field(), "template.manifest.ibug68[5]");
}

TEST(TrackPreview, MovesKeepTheWindowAndEmptyTheSource) {
  OPEN_OR_SKIP(preview, {.width = 320, .height = 120, .offscreen = true});
  TrackPreview moved = std::move(preview);
  const Scene sc = make_scene(160, 120);
  EXPECT_TRUE(moved.show(frame_of(sc)));
  EXPECT_EQ(moved.read_pixels()->size(), cv::Size(320, 120));
  Result<bool> r = preview.show(frame_of(sc));  // NOLINT(bugprone-use-after-move): that is the point
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
  EXPECT_FALSE(preview.read_pixels());
}

// Forty frames in a row at the window's default size show and read back; the time per frame is
// bench/track_preview_bench.cpp's (bench_track_preview), not this test's.
TEST(TrackPreview, ManyFramesInARowAtTheDefaultSize) {
  OPEN_OR_SKIP(preview, {.offscreen = true});
  const Scene sc = make_scene(640, 480);
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(preview.show(frame_of(sc, true, "frame " + std::to_string(i))));
  auto img = preview.read_pixels();
  ASSERT_TRUE(img) << img.error().message();
  EXPECT_EQ(img->size(), cv::Size(1280, 480));
  const TrackPreviewLayout l = track_preview_layout(1280, 480, 640, 480);
  const Eigen::Vector2d p = l.image_to_window(sc.landmarks.row(tmpl().manifest.ibug68[30]).transpose());
  EXPECT_TRUE(near(at(*img, p), bgr(kCorrespondenceColor), 2)) << str(at(*img, p));
}

// The GLFW window (needs a display: the suite runs under xvfb-run; skips without one).
TEST(TrackPreview, AWindowShowsTheSamePicture) {
  OPEN_OR_SKIP(window, {.width = 640, .height = 240, .title = "avateer-track preview test"});
  const Scene sc = make_scene(320, 240);
  for (int i = 0; i < 3; ++i) {
    Result<bool> r = window.show(frame_of(sc));
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_TRUE(*r);
  }
  auto img = window.read_pixels();
  ASSERT_TRUE(img) << img.error().message();
  ASSERT_EQ(img->size(), cv::Size(640, 240));
  const TrackPreviewLayout l = track_preview_layout(640, 240, 320, 240);
  const Eigen::Vector2d p = l.image_to_window(sc.landmarks.row(tmpl().manifest.ibug68[30]).transpose());
  EXPECT_TRUE(near(at(*img, p), bgr(kCorrespondenceColor), 2)) << str(at(*img, p));
  EXPECT_FALSE(near(at(*img, face_pixel(l, sc.face.vertices.row(tmpl().manifest.ibug68[30]).transpose())), bgr(kTrackBackgroundColor), 6));
}

}  // namespace
}  // namespace avateer::apps
