// Shared by the FaceTracker data tests (face_tracker_data_test.cpp, under ASan too, and
// face_tracker_dense_data_test.cpp, release only): the default template, frames of a video, a
// dense model trained on faces68, the plausibility checks of a tracked face, and a tracking run.
#pragma once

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

namespace avateer::tracker::testdata {

inline const face::FaceTemplate& tmpl() {
  static const face::FaceTemplate t = face::generate_default_template();
  return t;
}

inline std::vector<Frame> read_frames(const std::filesystem::path& video, int count) {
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
inline std::filesystem::path dense_model(const std::filesystem::path& faces68, const std::filesystem::path& dir) {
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

inline void expect_plausible(const TrackedFace& f) {
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.landmarks.rows(), tmpl().vertex_count());
  EXPECT_EQ(f.raw.rows(), tmpl().vertex_count());
  ASSERT_TRUE(f.head_pose);
  // Franck faces the camera, within about 30 degrees, and sits in front of it (-Z, metres).
  const double angle = Eigen::AngleAxisf(f.head_pose->rotation).angle();
  EXPECT_LT(std::min(angle, 2 * M_PI - angle), 35.0 * M_PI / 180) << "frame " << f.index;
  EXPECT_LT(f.head_pose->translation.z(), -0.1f);
  EXPECT_GT(f.head_pose->translation.z(), -5.0f);
  EXPECT_LT(f.pose_rms_px, 0.12 * inter_ocular_px(f.points68));  // the neutral is rigid; the face is not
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

inline Tracked run(std::unique_ptr<LandmarkSource> source, const std::vector<Frame>& frames, const TrackerOptions& o = {}) {
  auto tr = FaceTracker::create(std::move(source), tmpl(), o);
  EXPECT_TRUE(tr) << tr.error().message();
  Tracked out;
  for (const Frame& f : frames) {
    auto face = tr->step(f);
    EXPECT_TRUE(face) << face.error().message();
    if (face) out.faces.push_back(std::move(face).value());
  }
  out.stats = tr->stats();
  EXPECT_EQ(out.faces.size(), frames.size());  // every step succeeded (callers index by frame)
  return out;
}

}  // namespace avateer::tracker::testdata
