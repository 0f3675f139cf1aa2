// What avateer-train and avateer-eval --folds share: the training settings, their command-line
// options, and the TrainOptions they make.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "template_arg.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/train.h"

namespace avateer::apps {

struct TrainingSettings {
  bool flip = false;
  std::uint64_t seed = 1;
  // levels and shrinkage chosen by 7-fold cross-validation on faces68 (tests/trainer/train_faces68_data_test.cpp).
  int levels = 3;
  double clamp_sigmas = 3.0;   // the classic +-3 sqrt(lambda); 1.5 scored better on faces68 (README)
  double shrinkage = 0.5;
  bool interior_2d = false;    // 2D descriptors for interior landmarks (levels 0-1)
};

// --flip, --seed, --levels, --clamp, --shrinkage, --interior-2d; `when` prefixes their help
// (e.g. "With --folds: ").
void add_training_options(CLI::App& app, TrainingSettings& s, const std::string& when = {});

// Which landmarks get 2D descriptors with --interior-2d: for 68 points all but the jaw contour,
// for a dense model the vertices on no boundary loop.
std::vector<bool> interior_landmarks(int n, const trainer::DenseTables* tables);

// The options of one training of n-landmark faces; `tables` for a dense model, else null.
trainer::TrainOptions train_options(const TrainingSettings& s, int n, const trainer::DenseTables* tables);

}  // namespace avateer::apps
