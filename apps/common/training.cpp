#include "training.h"

#include <filesystem>

namespace avateer::apps {

void add_training_options(CLI::App& app, TrainingSettings& s, const std::string& when) {
  app.add_option("--search", s.search,
                 when + "The search trained for: cascade (the regression cascade, the default) or profiles (the classic ASM profile search)")
      ->check(CLI::IsMember({"cascade", "profiles"}));
  app.add_option("--ridge", s.ridge, when + "Cascade: the regressions' ridge, relative to the descriptors' mean variance")
      ->check(CLI::Range(1e-6, 1e6));
  app.add_option("--starts", s.starts, when + "Cascade: perturbed starts per training face")->check(CLI::Range(1, 100));
  app.add_option("--stages", s.stages, when + "Cascade: how many of the default stages (coarse to fine)")
      ->check(CLI::Range(1, static_cast<int>(trainer::CascadeTrainOptions{}.stages.size())));
  app.add_option("--threads", s.threads, "Cascade: training threads (the model does not depend on them)")->check(CLI::Range(1, 64));
  app.add_flag("--flip", s.flip, when + "Add every training face's mirror image (through the mirror table or the template's symmetry)");
  app.add_option("--seed", s.seed, "Seed (training and folds are deterministic given it)");
  app.add_option("--levels", s.levels, when + "Pyramid levels")->check(CLI::Range(1, 8));
  app.add_option("--clamp", s.clamp_sigmas, when + "Shape coefficients clamped to +-CLAMP sqrt(eigenvalue)")->check(CLI::Range(0.1, 10.0));
  app.add_option("--shrinkage", s.shrinkage, when + "Profile covariance shrinkage toward its diagonal, 0..1")->check(CLI::Range(0.0, 1.0));
  app.add_flag("--interior-2d", s.interior_2d, when + "2D descriptors for interior landmarks, where a 1D profile has no edge (levels 0-1)");
  app.add_option("--detector", s.detector,
                 when +
                     "The face detector the box placement is learned for, and that the model then runs: dlib (dlib's HOG frontal "
                     "detector), haar (" +
                     std::string(asm_core::kDefaultCascadePath) +
                     ") or a Haar cascade FILE.xml (the model records its name; "
                     "avateer-fit and avateer-track look for NAME.xml in opencv-data's folder)")
      ->check([](const std::string& v) -> std::string {
        if (v == "dlib" || v == "haar") return {};
        std::error_code ec;
        if (std::filesystem::path(v).extension() == ".xml" && std::filesystem::is_regular_file(v, ec)) return {};
        return "expected dlib, haar or an existing Haar cascade FILE.xml, found " + v;
      })
      ->capture_default_str();
}

std::string detector_cascade(const std::string& detector) {
  if (detector == "dlib") return std::string(asm_core::kDlibHogName);
  if (detector == "haar") return std::string(asm_core::kDefaultCascadePath);
  return detector;
}

asm_core::DetectOptions landmarker_detect_options(const TrainingSettings& s) {
  asm_core::DetectOptions o;
  if (s.detector != "dlib" && s.detector != "haar") o.cascade = s.detector;
  return o;
}

std::vector<bool> interior_landmarks(int n, const trainer::DenseTables* tables) {
  std::vector<bool> interior(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) interior[static_cast<std::size_t>(i)] = tables ? tables->landmarks.weights(i) < 1.0 : i > 16;
  return interior;
}

trainer::TrainOptions train_options(const TrainingSettings& s, int n, const trainer::DenseTables* tables) {
  trainer::TrainOptions o;
  o.levels = s.levels;
  o.flip = s.flip;
  o.seed = s.seed;
  o.clamp_sigmas = s.clamp_sigmas;
  o.shrinkage = s.shrinkage;
  o.detector_cascade = detector_cascade(s.detector);
  o.search = s.search == "profiles" ? trainer::SearchKind::kProfiles : trainer::SearchKind::kCascade;
  o.cascade.ridge = s.ridge;
  o.cascade.starts = s.starts;
  o.cascade.stages.resize(static_cast<std::size_t>(s.stages));
  o.cascade.threads = s.threads;
  o.cascade.seed = s.seed;
  if (tables) trainer::use_dense_tables(*tables, o);
  if (s.interior_2d) o.patch_landmarks = interior_landmarks(n, tables);
  return o;
}

}  // namespace avateer::apps
