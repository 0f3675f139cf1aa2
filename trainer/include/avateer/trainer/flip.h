// avateer/trainer/flip.h — flip augmentation: the mirror image of a training face.
//
// Mirroring the image left-right moves pixel x to x' = W - 1 - x (0-based centres, W the image's
// width), and the subject's left becomes their right, so landmark i of the flipped face is the
// mirror of its partner: flipped[i] = (W - 1 - x, y) of original[mirror[i]] (LandmarkInfo::mirror,
// an involution; asm_core::ibug68_mirror() for the 68 points). Flipping twice gives the original
// exactly.
//
//   TrainingSample f = flip_sample(s, asm_core::ibug68_mirror()).value();
//
// Failure (kInvalid): an empty image, a mirror table of the wrong size or not an involution.
// Thread safety: pure functions. Tests: tests/trainer/train_flip_test.cpp.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/trainer/profile_training.h"

namespace avateer::trainer {

// The mirrored shape of a face in an image `image_width` pixels wide.
Result<Eigen::MatrixX2d> flip_shape(const Eigen::MatrixX2d& shape, int image_width, const std::vector<int>& mirror);

// The mirrored image (cv::flip around the vertical axis, a new buffer) and shape.
Result<TrainingSample> flip_sample(const TrainingSample& sample, const std::vector<int>& mirror);

// Checks that `mirror` has n entries in 0..n-1 and mirror[mirror[i]] == i.
Status check_mirror(const std::vector<int>& mirror, int n);

}  // namespace avateer::trainer
