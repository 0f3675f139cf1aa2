// avateer/trainer/cascade_training.h — training the regression search (asm_core/cascade.h): the
// stages of linear regressions from HAT descriptors to shape-model updates, and the off-face test.
//
// The steps (train.h runs them after the shape model and the box placement):
//   1. starts (cascade_starts.cpp): `starts` per training face (flips included). Start 0 is the
//      mean placed in the face's own detector box when the detector found it; the others, and
//      start 0 of a face the detector missed, place the mean in the face's ground-truth box
//      (detect.h box_for_shape) moved by a detector error drawn from the errors the detector
//      really made on the training faces (centre offset in box widths, log of the size ratio; the
//      flips' mirrored), plus Gaussian jitter (start_shift, start_log_scale) and an in-plane
//      rotation (start_rotation_deg). Without any detector box the errors are Gaussian only.
//      A share `tracking_share` of the starts are the true shape moved a little instead (the
//      previous frame's shape when tracking): jitter only.
//   2. per stage s (the regressions of SDM): with the CascadeFitter of the search, each start's
//      descriptor phi at its current state and its true update u* = update_toward(its state, the
//      face's own state: its true shape conformed to the model); the ridge regression
//          W = argmin sum |u* - W^T [phi; 1]|^2 + lambda |W_phi|^2,
//          lambda = ridge * trace(Phi_c^T Phi_c) / F   (Phi_c the centred descriptors, F = K D),
//      solved in double by Cholesky; then every start moved by the stage exactly as the search moves
//      it (regress_update, update), so stage s + 1 learns from what stage s leaves.
//   3. the off-face test (quality_training.cpp), when `quality`: linear discriminant (ridge
//      regression to +-1, classes weighted equally) on the descriptors the last stage reads, for
//      (a) the fit from each face's first start, (b) a fit from a deliberately wrong box (moved
//      0.7-1.5 box widths, or scaled by 0.4 or 2.5), (c) two true shapes moved by random
//      similarities (up to 0.6 eye distances) as the last stage's input; each labelled on the face
//      when the NME (68 points, outer eye corners) of the shape the last stage ends at is at most
//      kOffFaceNme (25 %). The threshold is the score that maximises the balanced accuracy over
//      those training fits.
//
// Cost: descriptors are computed once per start and stage (threads in parallel); the regression
// is O(S F^2) for S starts (S = faces x starts), with F = K D (68 x 128 = 8,704 for the defaults):
// a few minutes for 2,332 faces. Memory: S F floats of descriptors plus F^2 doubles.
// Determinism: the result depends only on the samples, the boxes and the options (seed included),
// not on `threads` (each start's random numbers come from its own seeded stream; sums are ordered).
// Thread safety: pure function; progress is called on the calling thread. Nothing is printed.
// Tests: tests/trainer/train_cascade_test.cpp (synthetic), train_cascade_data_test.cpp (faces68).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"
#include "avateer/trainer/profile_training.h"

namespace avateer::trainer {

// A fit whose NME exceeds this (percent of the outer-eye-corner distance) is off the face.
inline constexpr double kOffFaceNme = 25.0;
// Without feature_landmarks and a 68-point map, the landmarks read: all, or this many evenly spread
// (a descriptor of 128 values each: the regression's size grows with the square of their count).
inline constexpr int kMaxDefaultFeatureLandmarks = 128;

struct CascadeStageSettings {
  double frame_radius = 32;  // CascadeStage::frame_radius, pixels
  double patch_half = 0.3;   // CascadeStage::patch_half, mean radii
};

struct CascadeTrainOptions {
  // One entry per stage, coarse to fine.
  std::vector<CascadeStageSettings> stages = {{32, 0.50}, {32, 0.40}, {40, 0.32}, {40, 0.26}, {48, 0.22}};
  asm_core::HatLayout hat;  // 4 x 4 cells of 8 orientations
  int starts = 6;           // >= 1 per training face
  double ridge = 5;         // > 0, see step 2 (chosen on faces68-large: 0.02 8.1% worse, 1 2.5% worse)
  // The landmarks read (K); empty: the ibug68 map of a dense model, else every landmark (at most
  // kMaxDefaultFeatureLandmarks, evenly spread).
  std::vector<int> feature_landmarks;
  double start_shift = 0.04;      // jitter of a start's box centre, box widths (SD)
  double start_log_scale = 0.05;  // jitter of its size (SD of the log)
  double start_rotation_deg = 5;  // in-plane rotation of a start (SD, degrees)
  double tracking_share = 0.0;    // 0..1, see step 1
  bool quality = true;            // step 3
  std::uint64_t seed = 1;
  int threads = 2;  // >= 1
};

// Checks the options for N landmarks (kInvalid, field named).
Status validate(const CascadeTrainOptions& options, int landmark_count);

// `model` holds the shape model, landmark tables, box placement and ibug68 (the cascade is
// ignored); `samples` every training face (flips included), `boxes` empty or one per sample: the
// detector box that matched the face, if any. Returns the cascade (AsmModel::cascade).
// Fails (kInvalid) on options, on samples of the wrong landmark count or non-8-bit images, when
// the model has no 68-point map and `quality` is set, or when a regression is singular.
Result<asm_core::RegressionCascade> train_cascade(const std::vector<TrainingSample>& samples,
                                                  const std::vector<std::optional<asm_core::FaceBox>>& boxes, const asm_core::AsmModel& model,
                                                  const CascadeTrainOptions& options, const Progress& progress = {});

}  // namespace avateer::trainer
