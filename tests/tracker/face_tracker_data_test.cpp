// FaceTracker on the real face video (label: data): both landmark sources, the loss and
// re-detection path, head pose and expression weights.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

#include "avateer/asm_core/model_io.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/tracker/face_tracker.h"
#include "avateer/tracker/frame_source.h"
#include "avateer/tracker/track_metrics.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "testing.h"

namespace avateer::tracker {
namespace {

const face::FaceTemplate& tmpl() {
  static const face::FaceTemplate t = face::generate_default_template();
  return t;
}

std::vector<Frame> read_frames(const std::filesystem::path& video, int count) {
  SourceSpec spec;
  spec.kind = SourceSpec::Kind::kVideo;
  spec.path = video;
  auto src = FrameSource::open(spec);
  EXPECT_TRUE(src) << src.error().message();
  std::vector<Frame> out;
  while (src && static_cast<int>(out.size()) < count) {
    auto f = src->next();
    if (!f || !*f) break;
    out.push_back(std::move(**f));
  }
  return out;
}

// A dense model of the default template trained on faces68 (+ mirrors), as avateer-train makes it.
std::filesystem::path dense_model(const std::filesystem::path& faces68, const std::filesystem::path& dir) {
  trainer::DataOptions d;
  d.template_ = &tmpl();
  auto faces = trainer::load_labelled_faces({faces68}, d);
  EXPECT_TRUE(faces) << faces.error().message();
  auto tables = trainer::dense_tables(tmpl());
  auto samples = trainer::read_samples(*faces);
  trainer::TrainOptions o;
  o.flip = true;
  trainer::use_dense_tables(*tables, o);
  auto model = trainer::train(*samples, o);
  EXPECT_TRUE(model) << model.error().message();
  const auto path = dir / "dense.avtm";
  EXPECT_TRUE(asm_core::write_model(path, *model));
  return path;
}

void expect_plausible(const TrackedFace& f) {
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.landmarks.rows(), tmpl().vertex_count());
  EXPECT_EQ(f.raw.rows(), tmpl().vertex_count());
  ASSERT_TRUE(f.head_pose);
  // Franck faces the camera, within about 30 degrees, and sits in front of it (-Z, metres).
  const double angle = Eigen::AngleAxisf(f.head_pose->rotation).angle();
  EXPECT_LT(std::min(angle, 2 * M_PI - angle), 35.0 * M_PI / 180) << "frame " << f.index;
  EXPECT_LT(f.head_pose->translation.z(), -0.1f);
  EXPECT_GT(f.head_pose->translation.z(), -5.0f);
  EXPECT_LT(f.pose_rms_px, 0.12 * inter_ocular_px(f.points68));   // the neutral is rigid; the face is not
  std::set<std::string> expression;
  for (const auto& b : tmpl().manifest.blendshapes) {
    if (b.group == schema::BlendshapeGroup::kExpression) expression.insert(b.name);
  }
  EXPECT_EQ(f.weights.size(), expression.size());
  for (const auto& w : f.weights) {
    EXPECT_TRUE(expression.count(w.name)) << w.name;
    EXPECT_GE(w.value, 0.0f);
    EXPECT_LE(w.value, 1.0f);
  }
}

struct Tracked {
  std::vector<TrackedFace> faces;
  TrackerStats stats;
};

Tracked run(std::unique_ptr<LandmarkSource> source, const std::vector<Frame>& frames, const TrackerOptions& o = {}) {
  auto tr = FaceTracker::create(std::move(source), tmpl(), o);
  EXPECT_TRUE(tr) << tr.error().message();
  Tracked out;
  for (const Frame& f : frames) {
    auto face = tr->step(f);
    EXPECT_TRUE(face) << face.error().message();
    if (face) out.faces.push_back(std::move(face).value());
  }
  out.stats = tr->stats();
  EXPECT_EQ(out.faces.size(), frames.size());   // every step succeeded (callers index by frame)
  return out;
}

TEST(FaceTrackerData, EmbeddedDefaultTracksEveryFrameSteadily) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  const auto frames = read_frames(video, 120);
  ASSERT_EQ(frames.size(), 120u);
  auto src = dlib_landmark_source();
  ASSERT_TRUE(src) << src.error().message();
  const Tracked t = run(std::move(src).value(), frames);
  EXPECT_EQ(t.stats.found, 120);
  EXPECT_EQ(t.stats.detections, 1);   // the first frame only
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

TEST(FaceTrackerData, ALostFaceIsReDetectedWhenItReturns) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  auto frames = read_frames(video, 40);
  // Frames 20-29 become a plain grey wall: no face.
  for (int i = 20; i < 30; ++i) frames[static_cast<std::size_t>(i)].image.setTo(cv::Scalar(128, 128, 128));
  const Tracked t = run(std::move(dlib_landmark_source()).value(), frames);
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(t.faces[static_cast<std::size_t>(i)].found) << i;
  EXPECT_TRUE(t.faces[20].lost);            // tracking from frame 19's shape fails the quality test
  for (int i = 20; i < 30; ++i) EXPECT_FALSE(t.faces[static_cast<std::size_t>(i)].found) << i;
  EXPECT_TRUE(t.faces[30].found);
  EXPECT_TRUE(t.faces[30].detected);
  EXPECT_EQ(t.faces[30].landmarks, t.faces[30].raw);   // after a detection the filter starts afresh
  for (int i = 31; i < 40; ++i) EXPECT_TRUE(t.faces[static_cast<std::size_t>(i)].found && !t.faces[static_cast<std::size_t>(i)].detected) << i;
  EXPECT_EQ(t.stats.losses, 1);
  EXPECT_EQ(t.stats.not_found, 10);
  EXPECT_EQ(t.stats.detections, 12);         // frame 0, then frames 20-30 each ran the detector
  EXPECT_EQ(t.stats.redetections, 1);        // frame 30 found the face again
  EXPECT_EQ(t.stats.fit_ms.size(), 31u);     // frames 0-19 and 30-39, and frame 20's failed track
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
