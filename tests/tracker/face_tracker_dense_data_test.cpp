// FaceTracker on the real face video with a dense model trained on faces68 (label: data), beside
// the embedded default. Release only (NO_SANITIZE): dlib's detector on the 21 training photos, a
// 1,386-landmark training and 120 tracked frames took over the 300 s limit under ASan on a loaded
// machine; the same tracking code runs under ASan in face_tracker_data_test.cpp and the unit tests.
#include <gtest/gtest.h>

#include "face_tracker_data_support.h"

namespace avateer::tracker {
namespace {

using namespace testdata;

TEST(FaceTrackerData, DenseModelTracksAndAgreesWithTheEmbeddedDefault) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  AVATEER_REQUIRE_DATA(faces68, "faces68");
  avateer::testing::ScratchDir dir;
  const auto frames = read_frames(video, 60);
  auto src = asm_landmark_source(dense_model(faces68, dir.path()));
  ASSERT_TRUE(src) << src.error().message();
  EXPECT_EQ((*src)->dense_count(), tmpl().vertex_count());
  const Tracked dense = run(std::move(src).value(), frames);
  const Tracked embedded = run(std::move(dlib_landmark_source()).value(), frames);
  EXPECT_EQ(dense.stats.found, 60);
  EXPECT_EQ(dense.stats.losses, 0);
  double sum = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    expect_plausible(dense.faces[i]);
    const double iod = inter_ocular_px(embedded.faces[i].points68);
    sum += (dense.faces[i].points68 - embedded.faces[i].points68).rowwise().norm().mean() / iod;
  }
  // The dense model (21 training photos) lands within about 9% IOD of dlib on this video.
  EXPECT_LT(sum / frames.size(), 0.15);
}

}  // namespace
}  // namespace avateer::tracker
