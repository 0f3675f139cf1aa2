// What avateer-train and avateer-eval --folds share: the training settings, their command-line
// options, and the TrainOptions they make.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "avateer/trainer/dense.h"
#include "avateer/trainer/train.h"
#include "template_arg.h"

namespace avateer::apps {

struct TrainingSettings {
  bool flip = false;
  std::uint64_t seed = 1;
  // levels and shrinkage chosen by 7-fold cross-validation on faces68 (tests/trainer/train_faces68_data_test.cpp).
  int levels = 3;
  double clamp_sigmas = 3.0;  // the classic +-3 sqrt(lambda); 1.5 scored better on faces68 (README)
  double shrinkage = 0.5;
  bool interior_2d = false;  // 2D descriptors for interior landmarks (levels 0-1)
  // The detector whose boxes the placement is learned for, and that the model then runs:
  // "dlib" (dlib's HOG detector), "haar" (opencv-data's haarcascade_frontalface_alt2), or a Haar
  // cascade file (FILE.xml).
  std::string detector = "dlib";
  // The search: "cascade" (the regression cascade, asm_core/cascade.h; the default) or "profiles"
  // (the classic profile search: --levels, --shrinkage, --interior-2d apply to it only).
  std::string search = "cascade";
  double ridge = trainer::CascadeTrainOptions{}.ridge;                          // the cascade's regressions (cascade_training.h)
  int starts = trainer::CascadeTrainOptions{}.starts;                           // perturbed starts per training face
  int stages = static_cast<int>(trainer::CascadeTrainOptions{}.stages.size());  // 1..5: the first K of the default stages
  int threads = trainer::CascadeTrainOptions{}.threads;
};

// --flip, --seed, --levels, --clamp, --shrinkage, --interior-2d, --detector, --search, --ridge,
// --starts, --stages, --threads; `when` prefixes their help
// (e.g. "With --folds: ").
void add_training_options(CLI::App& app, TrainingSettings& s, const std::string& when = {});

// Which landmarks get 2D descriptors with --interior-2d: for 68 points all but the jaw contour,
// for a dense model the vertices on no boundary loop.
std::vector<bool> interior_landmarks(int n, const trainer::DenseTables* tables);

// TrainOptions::detector_cascade for a --detector value (dlib, haar or FILE.xml).
std::string detector_cascade(const std::string& detector);

// The DetectOptions for Landmarker::create of a model trained with `s` (with --detector FILE.xml,
// cascade = FILE, so that a cascade outside opencv-data's folder is found; otherwise the defaults).
asm_core::DetectOptions landmarker_detect_options(const TrainingSettings& s);

// The options of one training of n-landmark faces; `tables` for a dense model, else null.
trainer::TrainOptions train_options(const TrainingSettings& s, int n, const trainer::DenseTables* tables);

}  // namespace avateer::apps
