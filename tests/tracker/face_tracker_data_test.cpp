// FaceTracker on the real face video (label: data): the embedded default, the loss and
// re-detection path, head pose and expression weights. A trained dense model tracking the same
// video is in face_tracker_dense_data_test.cpp.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "face_tracker_data_support.h"

namespace avateer::tracker {
namespace {

using namespace testdata;

TEST(FaceTrackerData, EmbeddedDefaultTracksEveryFrameSteadily) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  const auto frames = read_frames(video, 120);
  ASSERT_EQ(frames.size(), 120u);
  auto src = dlib_landmark_source();
  ASSERT_TRUE(src) << src.error().message();
  const Tracked t = run(std::move(src).value(), frames);
  EXPECT_EQ(t.stats.found, 120);
  EXPECT_EQ(t.stats.detections, 1);  // the first frame only
  EXPECT_EQ(t.stats.losses, 0);
  EXPECT_TRUE(t.faces[0].detected);
  EXPECT_FALSE(t.faces[1].detected);
  JitterMeter raw, filtered;
  for (const TrackedFace& f : t.faces) {
    expect_plausible(f);
    Eigen::MatrixX2d r(68, 2);
    for (int k = 0; k < 68; ++k) r.row(k) = f.raw.row(tmpl().manifest.ibug68[static_cast<std::size_t>(k)]);
    raw.add(r);
    filtered.add(f.points68);
  }
  // dlib's own jitter here is about 2% of the IOD; the filter takes most of it away.
  EXPECT_LT(filtered.jitter_percent(), 0.5 * raw.jitter_percent());
  EXPECT_LT(filtered.jitter_percent(), 1.0);
}

TEST(FaceTrackerData, ALostFaceIsReDetectedWhenItReturns) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  auto frames = read_frames(video, 40);
  // Frames 20-29 become a plain grey wall: no face.
  for (int i = 20; i < 30; ++i) frames[static_cast<std::size_t>(i)].image.setTo(cv::Scalar(128, 128, 128));
  const Tracked t = run(std::move(dlib_landmark_source()).value(), frames);
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(t.faces[static_cast<std::size_t>(i)].found) << i;
  EXPECT_TRUE(t.faces[20].lost);  // tracking from frame 19's shape fails the quality test
  for (int i = 20; i < 30; ++i) EXPECT_FALSE(t.faces[static_cast<std::size_t>(i)].found) << i;
  EXPECT_TRUE(t.faces[30].found);
  EXPECT_TRUE(t.faces[30].detected);
  EXPECT_EQ(t.faces[30].landmarks, t.faces[30].raw);  // after a detection the filter starts afresh
  for (int i = 31; i < 40; ++i) EXPECT_TRUE(t.faces[static_cast<std::size_t>(i)].found && !t.faces[static_cast<std::size_t>(i)].detected) << i;
  EXPECT_EQ(t.stats.losses, 1);
  EXPECT_EQ(t.stats.not_found, 10);
  EXPECT_EQ(t.stats.detections, 12);      // frame 0, then frames 20-30 each ran the detector
  EXPECT_EQ(t.stats.redetections, 1);     // frame 30 found the face again
  EXPECT_EQ(t.stats.fit_ms.size(), 31u);  // frames 0-19 and 30-39, and frame 20's failed track
}

TEST(FaceTrackerData, AChangeOfFrameSizeStartsAgain) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  auto frames = read_frames(video, 12);
  // From frame 6 on, the frames are twice the size: the old shape means nothing there.
  for (std::size_t i = 6; i < frames.size(); ++i) cv::resize(frames[i].image, frames[i].image, cv::Size(), 2.0, 2.0);
  const Tracked t = run(std::move(dlib_landmark_source()).value(), frames);
  EXPECT_TRUE(t.faces[6].detected);
  EXPECT_EQ(t.faces[6].landmarks, t.faces[6].raw);
  EXPECT_EQ(t.stats.found, 12);
  EXPECT_EQ(t.stats.detections, 2);
  // The face is twice as large (the IOD doubles, within the trackers' noise).
  EXPECT_NEAR(inter_ocular_px(t.faces[6].points68) / inter_ocular_px(t.faces[5].points68), 2.0, 0.1);
}

TEST(FaceTrackerData, RuntimeWeightsAreCarriedAndBadFramesRefused) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  const auto frames = read_frames(video, 2);
  TrackerOptions o;
  o.extra_weights = {{"caricature", 0.7f}};
  auto tr = FaceTracker::create(std::move(dlib_landmark_source()).value(), tmpl(), o);
  ASSERT_TRUE(tr);
  auto f = tr->step(frames[0]);
  ASSERT_TRUE(f && f->found);
  EXPECT_EQ(f->weights.back(), (schema::NamedWeight{"caricature", 0.7f}));
  ASSERT_TRUE(tr->set_extra_weights({{"caricature", 0.2f}}));
  EXPECT_EQ(tr->set_extra_weights({{"not a name", 0.2f}}).error().field(), "extra_weights[0].name");
  EXPECT_EQ(tr->set_extra_weights({{"caricature", 1e9f}}).error().field(), "extra_weights[0].value");
  f = tr->step(frames[1]);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->weights.back(), (schema::NamedWeight{"caricature", 0.2f}));
  Frame grey{2, 0, cv::Mat(100, 100, CV_8UC1, cv::Scalar(0))};
  auto bad = tr->step(grey);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(bad.error().field(), "frame 2");
}

}  // namespace
}  // namespace avateer::tracker
