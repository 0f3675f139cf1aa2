// avateer/tracker/face_tracker.h — live facial tracking, one frame at a time: landmarks, a fit
// quality, head pose and expression weights (the capture side of the paper's Section 4).
//
// Per frame (step):
//   1. Detect on the first frame and after a loss (the largest face); otherwise track from the
//      previous frame's shape (landmark_source.h).
//   2. Dense landmarks: a dense model's own (one per template vertex), or, for a sparse source
//      (dlib, a 68-point model), the template fitted to its 68 points (sparse_to_dense.h).
//   3. Quality, 0..1: the source's own score (an ASM search's), else the template fit's agreement
//      with the points, exp(-(rms / (kFitRmsScale * IOD))^2) (IOD: the inter-ocular distance, the
//      outer eye corners 36 and 45 of the 68 points). And the appearance: the grey image at the
//      shape resampled into a small frontal patch, its contrast (standard deviation, grey levels)
//      and its normalised cross-correlation with the patch seen at the detection, slowly updated
//      (a shape predictor gives a face-like shape on any image, so the shape alone cannot tell a
//      face from a wall). A tracked fit is LOST when its quality is below min_quality, its patch's
//      contrast below min_contrast or its correlation below min_similarity, its face changed size
//      by more than max_size_change from the previous frame, or its centre left the image; the
//      tracker then re-detects in the same frame (a re-detection), and when that finds nothing
//      the frame has no face (found = false). A fit after a detection needs the quality, contrast
//      and centre tests only.
//   4. Filter: a One Euro filter per landmark (landmark_filter.h), speeds in IODs per second, reset
//      after a frame without a face. `raw` keeps the landmarks before it. By default (stabilise)
//      the head's 2D similarity is filtered apart (head_filter) and the per-landmark filters run
//      on the face with that similarity undone (landmark_filter.h's StabilisedLandmarkFilter): on
//      franck.mp4 it lowers both the jitter and the lag against one filter per landmark alone.
//   5. Head pose: cv::solvePnP of the filtered landmarks against the template neutral (head_pose.h),
//      refined from the previous frame's; and expression weights, non-negative least squares over
//      the template's expression set at that pose (blendshapes/expression_weights.h). With a sparse
//      source, both use the template shaped by the anthropometric weights of the last detection's
//      cold fit (the person's proportions), so that identity does not read as expression. A frame whose
//      pose the solver refuses (or puts behind the camera) has a face but no pose and no weights.
// A change of frame size (an image folder, a replay) forgets the face: the next frame detects.
// After a detection the filter starts again from the new face.
//
// Conventions: landmarks in image pixels (x right, y down, 0-based), landmark i = template vertex
// i; times from Frame::capture_time_ns (video_source.h); head pose as FaceFrame's (template space,
// metres; head_pose.h).
//
//   auto src = dlib_landmark_source();                 // or asm_landmark_source(model)
//   Result<FaceTracker> tr = FaceTracker::create(std::move(*src), tmpl);
//   while (auto f = frames.next(); f && *f) {
//     Result<TrackedFace> face = tr->step(**f);        // found, landmarks, head pose, weights
//   }
//   tr->stats();                                       // frames, losses, re-detections, fit times
//
// Failure: create() fails (kInvalid) on bad options, a template without the 68-point map, or a
// dense source whose landmark count is not the template's; step() fails on an image that is not
// 8-bit BGR or when a solver refuses its input (the error names it). A frame without a face is not
// a failure. Thread safety: one thread's. Nothing is printed.
// Tests: tests/tracker/face_tracker_data_test.cpp, tests/integration/track_channel_test.cpp.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/tracker/landmark_filter.h"
#include "avateer/tracker/landmark_source.h"
#include "avateer/tracker/video_source.h"

namespace avateer::tracker {

// Step 3's scale of the template fit's RMS, in IODs.
inline constexpr double kFitRmsScale = 0.06;

struct TrackerOptions {
  // Step 4. Tuned on franck.mp4 (bench_track --sweep): still-face jitter against motion lag.
  numerics::OneEuroParams filter{.min_cutoff_hz = 0.5, .beta = 1.0, .derivative_cutoff_hz = 1.0};       // each landmark
  numerics::OneEuroParams head_filter{.min_cutoff_hz = 3.0, .beta = 1.0, .derivative_cutoff_hz = 1.0};  // the head's similarity
  bool stabilise = true;  // false: `filter` on every landmark, no head_filter
  bool filter_enabled = true;
  double min_quality = 0.05;      // step 3: below it a tracked fit is lost
  double max_size_change = 0.25;  // step 3: |IOD / previous IOD - 1| above it is lost
  double min_contrast = 4.0;      // step 3: grey levels
  double min_similarity = 0.5;    // step 3: normalised cross-correlation, -1..1
  bool head_pose = true;          // step 5
  bool expressions = true;        // step 5 (needs head_pose)
  // Runtime morph weights (e.g. caricature shapes) carried in every FaceFrame after the solved ones.
  std::vector<schema::NamedWeight> extra_weights;
};

struct TrackedFace {
  std::int64_t index = 0;
  std::int64_t capture_time_ns = 0;
  int width = 0, height = 0;
  bool found = false;
  bool detected = false;  // this frame's fit started from a detection
  bool lost = false;      // tracking from the previous shape failed step 3 this frame
  bool fitted = false;    // a fit ran this frame (fit_ms counts it)
  double quality = 0;     // step 3, of the fit kept (or, when lost and not found, of the one refused)
  double contrast = 0;    // step 3's appearance, likewise
  double similarity = 0;
  Eigen::MatrixX2d raw;                       // N x 2 before the filter (empty when not found)
  Eigen::MatrixX2d landmarks;                 // N x 2 after it (= raw with the filter off)
  Eigen::MatrixX2d points68;                  // 68 x 2: `landmarks` at the template's ibug68 vertices
  std::optional<schema::Pose> pose;           // step 5, template -> camera, template units
  std::optional<schema::HeadPose> head_pose;  // the same as published (metres)
  double pose_rms_px = 0;
  std::vector<schema::NamedWeight> weights;  // expression weights (manifest order), then extra_weights
  double fit_ms = 0;                         // steps 1-3 without detection: the landmark fit (and densifying)
  double detect_ms = 0;                      // detection, when it ran
  double solve_ms = 0;                       // step 5
};

struct TrackerStats {
  std::int64_t frames = 0;
  std::int64_t found = 0;
  std::int64_t not_found = 0;      // frames with no face
  std::int64_t losses = 0;         // tracked fits that failed step 3
  std::int64_t detections = 0;     // detector runs
  std::int64_t redetections = 0;   // detections after a loss, or after frames without a face that
                                   // followed a found one, that gave a face again
  std::int64_t pose_failures = 0;  // frames with a face but no head pose (solver refused, or behind the camera)
  std::vector<double> fit_ms;      // per frame in which a fit ran (kept or not), detection apart
};

class FaceTracker {
 public:
  // `t` must outlive the tracker.
  static Result<FaceTracker> create(std::unique_ptr<LandmarkSource> source, const face::FaceTemplate& t, const TrackerOptions& options = {});

  Result<TrackedFace> step(const Frame& frame);

  // Replaces the runtime weights carried from the next frame on (caricature). Fails as
  // validate_extra_weights does (and keeps the old ones).
  Status set_extra_weights(std::vector<schema::NamedWeight> weights);
  const TrackerStats& stats() const;
  const LandmarkSource& source() const;
  const TrackerOptions& options() const;

  FaceTracker(FaceTracker&&) noexcept;
  FaceTracker& operator=(FaceTracker&&) noexcept;
  ~FaceTracker();

 private:
  struct Impl;
  explicit FaceTracker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Runtime weights must be valid blendshape names (data_schema/names.h) with finite values within
// [-100, 100], as a FaceFrame carries them. Fails (kInvalid) naming extra_weights[i].
Status validate_extra_weights(const std::vector<schema::NamedWeight>& weights);

// The inter-ocular distance of 68 points (outer eye corners 36 and 45), pixels.
double inter_ocular_px(const Eigen::MatrixX2d& points68);

}  // namespace avateer::tracker
