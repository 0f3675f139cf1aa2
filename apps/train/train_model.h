// avateer-train's training mode: DATA... -> an ASM model file (and a JSON report).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avateer/trainer/dense.h"

namespace avateer::apps {

struct TrainCommand {
  std::string out;                 // the model file
  std::string template_path;       // dense: a manifest or mesh; empty: 68 points
  std::string mesh;                // the template manifest's mesh, when elsewhere
  bool flip = false;
  bool interior_2d = false;         // 2D descriptors for interior landmarks (levels 0-1)
  std::uint64_t seed = 1;
  std::string report;              // JSON report path, or empty
  // levels and shrinkage chosen by 7-fold cross-validation on faces68 (tests/trainer/train_faces68_data_test.cpp).
  int levels = 3;
  double clamp_sigmas = 3.0;   // the issue's +-3 sqrt(lambda); 1.5 scored better on faces68 (README)
  double shrinkage = 0.5;
  std::vector<std::string> data;
};

// Which landmarks get 2D descriptors with --interior-2d: for 68 points all but the jaw contour,
// for a dense model the vertices on no boundary loop (tables: the model's dense tables, or null).
std::vector<bool> interior_landmarks(int n, const trainer::DenseTables* tables);

// Returns the process exit code; prints progress on stderr and a summary on stdout.
int run_train(const TrainCommand& c);

}  // namespace avateer::apps
