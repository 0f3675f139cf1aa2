// open_landmark_source and the ground-truth .pts source (landmark_source.h): specs name their
// source; "default" says which it chose and why; the .pts source finds a folder's frames again by
// their pixels, in any order, and gives their .pts exactly (unit, and data on faces68/lfpw).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "avateer/data_schema/ibug_pts.h"
#include "avateer/tracker/frame_source.h"
#include "avateer/tracker/landmark_source.h"
#include "avateer/tracker/model_path.h"
#include "testing.h"

namespace avateer::tracker {
namespace {

namespace fs = std::filesystem;
using Kind = LandmarkSpec::Kind;

TEST(LandmarkSpec, EachFormNamesItsSource) {
  EXPECT_EQ(parse_landmark_spec("dlib")->kind, Kind::kDlib);
  EXPECT_EQ(parse_landmark_spec("dlib")->path, fs::path(kDlibPredictorPath));
  EXPECT_EQ(parse_landmark_spec("dlib:/x/sp.dat")->path, "/x/sp.dat");
  EXPECT_EQ(parse_landmark_spec("pts:faces/")->kind, Kind::kPts);
  EXPECT_EQ(parse_landmark_spec("pts:faces/")->path, "faces/");
  EXPECT_EQ(parse_landmark_spec("model:a.avtm")->kind, Kind::kModel);
  EXPECT_EQ(parse_landmark_spec("model:a.avtm")->path, "a.avtm");
  EXPECT_EQ(parse_landmark_spec("face.avtm")->kind, Kind::kModel);
  EXPECT_TRUE(parse_landmark_spec("face.avtm")->chosen_because.empty());
  for (const char* bad : {"pts:", "dlib:", "model:"}) {
    auto s = parse_landmark_spec(bad);
    ASSERT_FALSE(s) << bad;
    EXPECT_EQ(s.error().field(), "spec");
  }
}

TEST(LandmarkSpec, TheDefaultSaysWhatItChose) {
  avateer::testing::ScratchDir dir;
  ::setenv(kFaceModelEnv, (dir / "none.avtm").c_str(), 1);
  auto none = parse_landmark_spec("");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->kind, Kind::kDlib);
  EXPECT_NE(none->chosen_because.find("no trained model at " + (dir / "none.avtm").string()), std::string::npos) << none->chosen_because;
  { std::ofstream(dir / "face.avtm") << "x"; }
  ::setenv(kFaceModelEnv, (dir / "face.avtm").c_str(), 1);
  auto installed = parse_landmark_spec("default");
  ASSERT_TRUE(installed);
  EXPECT_EQ(installed->kind, Kind::kModel);
  EXPECT_EQ(installed->path, dir / "face.avtm");
  EXPECT_NE(installed->chosen_because.find("using the trained model"), std::string::npos);
  // A damaged model at the default path is an error naming it, not a silent fallback.
  auto opened = open_landmark_source("default");
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message().find("face.avtm"), std::string::npos) << opened.error().message();
  ::unsetenv(kFaceModelEnv);
}

TEST(PtsSource, RefusesFoldersWithoutGroundTruthAndNamesABadFile) {
  avateer::testing::ScratchDir dir;
  EXPECT_EQ(pts_landmark_source(dir / "missing").error().kind(), ErrorKind::kIo);
  ASSERT_TRUE(cv::imwrite((dir / "a.png").string(), cv::Mat(20, 30, CV_8UC3, cv::Scalar(1, 2, 3))));
  auto empty = pts_landmark_source(dir.path());
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message().find("no image with a .pts"), std::string::npos);
  { std::ofstream(dir / "a.pts") << "version: 1\nn_points: 2\n{\n1 2\n3 4\n}\n"; }
  auto short_pts = pts_landmark_source(dir.path());
  ASSERT_FALSE(short_pts);
  EXPECT_NE(short_pts.error().message().find("a.pts"), std::string::npos);
  EXPECT_NE(short_pts.error().message().find("expected 68 points"), std::string::npos);
  { std::ofstream(dir / "a.pts") << "version: 1\nn_points: 68\n{\n1 2\n"; }
  auto broken = pts_landmark_source(dir.path());
  ASSERT_FALSE(broken);
  EXPECT_NE(broken.error().message().find("a.pts"), std::string::npos) << broken.error().message();
}

TEST(PtsSource, FindsEveryFrameOfTheFolderAgainAndGivesItsPts) {
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  auto source = open_landmark_source("pts:" + lfpw.string());
  ASSERT_TRUE(source) << source.error().message();
  EXPECT_EQ((*source)->dense_count(), 0);
  auto frames = FrameSource::open({.kind = SourceSpec::Kind::kImages, .path = lfpw});
  ASSERT_TRUE(frames) << frames.error().message();
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(lfpw)) {
    if (is_frame_image_path(e.path())) images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  std::size_t k = 0;
  for (;; ++k) {
    auto f = frames->next();
    ASSERT_TRUE(f) << f.error().message();
    if (!*f) break;
    const cv::Mat& image = (*f)->image;
    auto boxes = (*source)->detect(image);
    ASSERT_TRUE(boxes) << boxes.error().message();
    ASSERT_EQ(boxes->size(), 1u) << images[k];
    auto fit = (*source)->fit(image, (*boxes)[0]);
    ASSERT_TRUE(fit) << fit.error().message();
    fs::path pts = images[k];
    pts.replace_extension(".pts");
    EXPECT_EQ(fit->points68, schema::read_pts(pts).value()) << pts;  // exactly the ground truth
    EXPECT_EQ(fit->quality, 1.0);
    auto again = (*source)->track(image, *fit);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->points68, fit->points68);
    // A frame that is none of the folder's images has no face.
    cv::Mat mirrored;
    cv::flip(image, mirrored, 1);
    EXPECT_TRUE((*source)->detect(mirrored)->empty());
    EXPECT_FALSE((*source)->fit(mirrored, (*boxes)[0]));
  }
  EXPECT_EQ(k, images.size());
}

}  // namespace
}  // namespace avateer::tracker
