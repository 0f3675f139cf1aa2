// avateer-train's training mode: DATA... -> an ASM model file (and a JSON report).
#pragma once

#include <string>
#include <vector>

#include "../common/training.h"

namespace avateer::apps {

struct TrainCommand {
  std::string out;            // the model file
  std::string template_path;  // dense: a manifest or mesh, or "default"; empty: 68 points
  std::string mesh;           // the template manifest's mesh, when elsewhere
  std::string report;         // JSON report path, or empty
  TrainingSettings settings;
  std::vector<std::string> data;
};

// Returns the process exit code; prints progress on stderr and a summary on stdout.
int run_train(const TrainCommand& c);

}  // namespace avateer::apps
