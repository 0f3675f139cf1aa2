// avateer/trainer/profile_training.h — learning the image model of every landmark at every level
// (Cootes et al. 1995, Sec. 5): the mean descriptor and a regularised covariance, stored inverted.
//
// For each training sample (image + true shape), the face region is extracted around the true
// shape (asm_core/profile.h: centroid, RMS radius, the model's face_radius), its pyramid built,
// and at every level l every landmark's descriptor sampled at its true position, along its
// direction (profile.h) computed from the true shape and its pose (the similarity from the mean
// shape onto it). Per (level, landmark), with n samples, mean m and sample covariance C
// (divided by n - 1):
//
//     C_reg = (1 - a) C + a diag(C) + ridge * (trace(C) / D) I + kVarianceFloor I,
//     a = shrinkage >= 0 ? shrinkage : D / (n + D)       (more shrinkage when samples are few)
//
// and the ProfileModel is (m, C_reg^-1) (an LDLT solve, symmetrised). train_cost_mean of a level
// is the mean over landmarks of trace(C_reg^-1 C_ml), C_ml = C (n-1)/n: exactly the mean
// in-sample Mahalanobis cost at the true positions.
//
//   ProfileTrainingOptions o;  o.levels.resize(3);  o.kinds = ...;   // per level, per landmark
//   Result<std::vector<asm_core::ProfileLevel>> p = train_profiles(samples, info, shape_model, 64, o);
//
// Cost: one pass over the samples; per sample, per level, per landmark one descriptor and a D x D
// rank-one update; then one D x D inversion per (level, landmark). Nothing is O(N^2).
// Failure (kInvalid, field named): no samples, a sample's image empty / not 8-bit or its shape
// not N x 2 finite, level settings out of range, kinds of the wrong size.
// Thread safety: pure function; the progress callback is called on the caller's thread.
// Tests: tests/trainer/train_*_test.cpp.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"

namespace avateer::trainer {

// One training face: an image (grey, BGR or BGRA, 8-bit) and its landmarks (N x 2, image pixels,
// 0-based centres, x right, y down). Also the input of train.h and flip.h.
struct TrainingSample {
  cv::Mat image;
  Eigen::MatrixX2d shape;
};

// Called with (samples done, samples in all) as training goes.
using Progress = std::function<void(int done, int total)>;

// Added to every variance so a descriptor dimension that never varies (synthetic images) stays
// invertible: descriptors are normalised to unit L1 norm, so their values are about 1 / D.
inline constexpr double kVarianceFloor = 1e-8;

// The sampling settings of one level (copied into asm_core::ProfileLevel).
struct LevelSettings {
  int half_length = 4;              // 1D profile: 2k+1 values
  int search_half_range = 4;        // 1D candidates -r..r
  int patch_half_size = 2;          // 2D grid (2h+1)^2
  int patch_search_half_range = 2;  // 2D candidates (2r+1)^2
  bool operator==(const LevelSettings&) const = default;
};

struct ProfileTrainingOptions {
  std::vector<LevelSettings> levels = std::vector<LevelSettings>(3);  // levels[l] for pyramid level l
  // kinds[l][i]: the descriptor of landmark i at level l; empty: every landmark 1D at every level.
  std::vector<std::vector<asm_core::ProfileKind>> kinds;
  double shrinkage = -1;  // toward the diagonal, 0..1; < 0: D / (n + D)
  double ridge = 0.01;    // >= 0, times the mean variance, added to the diagonal
};

// Fails as the header comment says. `landmarks` gives the directions (neighbours, model normals);
// `shape_model.mean` the pose of each sample. progress(done, samples.size()) after each sample.
Result<std::vector<asm_core::ProfileLevel>> train_profiles(const std::vector<TrainingSample>& samples, const asm_core::LandmarkInfo& landmarks,
                                                           const asm_core::ShapeModel& shape_model, double face_radius,
                                                           const ProfileTrainingOptions& options, const Progress& progress = {});

}  // namespace avateer::trainer
