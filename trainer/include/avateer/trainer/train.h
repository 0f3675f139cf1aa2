// avateer/trainer/train.h — training an Active Shape Model (asm_core/model.h) from annotated faces.
//
// The steps, each in its own header:
//   1. flip augmentation (flip.h), when options.flip: every sample and its mirror image;
//   2. the shape model (shape_model.h): weighted GPA, tangent space, PCA keeping variance_share;
//   3. the search: with SearchKind::kCascade (the default) the regression cascade
//      (cascade_training.h: stages of ridge regressions from HAT descriptors to shape-model
//      updates, trained on perturbed starts around the step-4 boxes, and the off-face test); with
//      kProfiles the profile models (profile_training.h): per level, per landmark, the mean
//      descriptor and the inverse of its regularised covariance, sampled in each face's region
//      (profile.h);
//   4. the box placement (asm_core/detect.h's BoxPlacement): the detector options.detector_cascade
//      names (dlib's HOG detector by default, or a Haar cascade) is run on every original
//      (unflipped) training image and its box matched to the true shape (match_box); the
//      placement is the mean over matched images of (centroid - box centre) / box width and of
//      RMS radius / box width, and BoxPlacement::detector names that detector, so that
//      Landmarker::create runs the same one. With flips, dx is averaged with its mirror (-dx),
//      i.e. set to 0. Images where no box matches are left out of these statistics only (the
//      count is not an error unless it is every image). With detector_cascade empty, the
//      placement is learned from each shape's bounding box instead (detector = "shape_bounds"),
//      for synthetic data and for callers that bring their own boxes.
//
//   TrainOptions o;                     // 68 points: iBUG tables by default
//   o.levels = 3;  o.flip = true;
//   Result<asm_core::AsmModel> m = train(samples, o, [](int done, int total) { ... });
//
// Determinism: the result depends only on the samples and the options (seed included); the
// passes are sequential. Cost: dominated by step 3 (one descriptor per sample, level and
// landmark) and the detector in step 4; the PCA is O(min(S, 2N)^3).
//
// Failure (kInvalid, field named): no or too few samples (2), samples of different landmark
// counts, an image that is empty or not 8-bit, options out of range (validate), landmark tables
// of the wrong size (or none given for N != 68), and (kIo) a Haar cascade that cannot be loaded; or
// (kInvalid) when the detector matched no training image.
// Thread safety: pure function; progress is called on the caller's thread. Nothing is printed.
// Tests: tests/trainer/train_*_test.cpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"
#include "avateer/trainer/cascade_training.h"
#include "avateer/trainer/profile_training.h"
#include "avateer/trainer/shape_model.h"

namespace avateer::trainer {

// Which search the model is trained for (search.h): the regression cascade of cascade.h (a
// version-2 model; the default), or the classic profile search (Cootes' 1D / 2D profiles).
enum class SearchKind { kCascade, kProfiles };

struct TrainOptions {
  SearchKind search = SearchKind::kCascade;
  CascadeTrainOptions cascade;  // with kCascade (cascade_training.h)
  int levels = 3;               // pyramid levels, 1..8 (3: the coarsest sees a 16 px face radius)
  // Per level (levels entries), or empty for LevelSettings{} at every level.
  std::vector<LevelSettings> level_settings;
  double face_radius = 64;       // AsmModel::face_radius: the region's face size, pixels
  double variance_share = 0.98;  // shape_model.h
  int max_modes = 0;             // > 0 caps the shape modes
  double clamp_sigmas = 3.0;
  bool flip = true;             // add every sample's mirror image
  std::uint64_t seed = 1;       // for the subset when max_profile_samples limits it
  int max_profile_samples = 0;  // > 0: profiles from at most this many samples (a seeded subset)
  // Landmark tables (mirror, neighbours, model normals, weights). Empty mirror: the iBUG 68 tables
  // (requires N == 68). The weights also weigh the Procrustes alignment.
  asm_core::LandmarkInfo landmarks;
  // Which landmarks use the 2D descriptor (empty: none), at levels 0..patch_max_level.
  std::vector<bool> patch_landmarks;
  int patch_max_level = 1;
  double shrinkage = -1;  // profile_training.h
  double ridge = 0.01;
  // The detector whose boxes the placement is learned for (step 4): asm_core::kDlibHogName
  // ("dlib_hog_frontal", the default: dlib's HOG detector), otherwise the path of a Haar cascade
  // (e.g. asm_core::kDefaultCascadePath); empty: shape bounds. (The field kept its old name from
  // when only cascades were possible.)
  std::string detector_cascade = std::string(asm_core::kDlibHogName);
  asm_core::DetectOptions detect;                       // its settings (detect.kind and detect.cascade are set from detector_cascade)
  std::vector<int> ibug68;                              // AsmModel::ibug68; empty: 0..67 when N == 68
  std::optional<asm_core::TemplateLink> template_link;  // AsmModel::template_link (dense models)
};

// Checks the options for N landmarks (kInvalid, field named).
Status validate(const TrainOptions& options, int landmark_count);

// The options as a JSON object (AsmModel::training_options_json).
std::string to_json(const TrainOptions& options);

Result<asm_core::AsmModel> train(const std::vector<TrainingSample>& samples, const TrainOptions& options, const Progress& progress = {});

// Step 4 on its own: the placement for the detector `detector` names (as
// TrainOptions::detector_cascade: kDlibHogName, a cascade path, or empty for shape bounds) from
// the given samples (unflipped), with `symmetric` forcing dx = 0. Also returns how many matched.
struct PlacementResult {
  asm_core::BoxPlacement placement;
  // Per sample: the detector box matched to its face (the shape's bounds without a detector), or
  // none when the detector missed it.
  std::vector<std::optional<asm_core::FaceBox>> boxes;
  int matched = 0;
  int tried = 0;
};
Result<PlacementResult> learn_box_placement(const std::vector<TrainingSample>& samples, const std::string& detector,
                                            const asm_core::DetectOptions& detect, bool symmetric, const Progress& progress = {});

}  // namespace avateer::trainer
