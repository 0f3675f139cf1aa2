// avateer-eval: how well an ASM finds the 68 points on faces it did not train on.
//   avateer-eval --model MODEL [--json] [--ced FILE.png] DATA...
//   avateer-eval --folds K [--template MANIFEST_OR_MESH] [--flip] [--seed N] [--json] [--ced FILE.png] DATA...
// The second trains and tests within each of K folds (folds.h: whole groups, flips only inside the
// training folds). Each face is searched from the detector's box that matches its ground truth
// (asm_core::match_box); a face the detector misses counts as a failure. NME: mean point error
// over the outer-eye-corner distance (0-based points 36 and 45), in percent. A dense model is
// scored on its 68 correspondence vertices against the real ground truth (truth68).
#include <CLI/CLI.hpp>

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "../common/progress.h"
#include "../common/training.h"
#include "avateer/asm_core/landmarker.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/evaluation.h"
#include "avateer/trainer/folds.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

int fail(const Error& e) {
  std::cerr << "avateer-eval: " << e.message() << "\n";
  return 1;
}

// The predictor of one landmarker over the faces: detect, take the box of this face, fit. The
// image comes from `images` when given (already read), else from its file.
trainer::Predictor predictor(std::shared_ptr<asm_core::Landmarker> lm, const std::vector<trainer::LabelledFace>& faces,
                             const std::vector<trainer::TrainingSample>* images = nullptr) {
  return [lm, &faces, images](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
    const trainer::LabelledFace& f = faces[static_cast<std::size_t>(item)];
    const cv::Mat image = images ? (*images)[static_cast<std::size_t>(item)].image : cv::imread(f.image.string(), cv::IMREAD_COLOR);
    if (image.empty()) return Error(ErrorKind::kIo, f.image.string(), "image", "cannot be read or decoded");
    auto boxes = lm->detect(image);
    if (!boxes) return boxes.error();
    const auto match = asm_core::match_box(*boxes, f.truth68);
    if (!match) return std::optional<Eigen::MatrixX2d>();
    auto fitted = lm->fit(image, (*boxes)[*match]);
    if (!fitted) return fitted.error();
    return std::optional<Eigen::MatrixX2d>(fitted->points68);
  };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-eval: NME, failure rates, AUC and a CED curve of an Active Shape Model"};
  std::string model_path, template_path, mesh, ced = "avateer-eval-ced.png";
  int folds = 0;
  bool json = false;
  apps::TrainingSettings settings;   // avateer-train's defaults
  std::vector<std::string> data;
  app.add_option("--model", model_path, "A trained model to evaluate");
  app.add_option("--folds", folds, "Cross-validate: train and test within K folds")->check(CLI::Range(2, 100));
  app.add_option("--template", template_path, "With --folds: train dense models of this template (manifest or mesh, or \"default\")");
  app.add_option("--mesh", mesh, "With --template: the manifest's mesh, when it is not where the manifest says");
  apps::add_training_options(app, settings, "With --folds: ");
  app.add_flag("--json", json, "Print the figures as one JSON object on stdout");
  app.add_option("--ced", ced, "The CED curve PNG to write");
  app.add_option("data", data, "Folders of images with .pts / .avateer.json, dlib XML files, or .dataset.json manifests")->required();
  CLI11_PARSE(app, argc, argv);
  if ((folds > 0) == !model_path.empty()) {
    std::cerr << "avateer-eval: give exactly one of --model MODEL and --folds K\n";
    return 2;
  }

  std::optional<face::FaceTemplate> tmpl;
  if (!template_path.empty()) {
    auto t = apps::load_template_arg(template_path, mesh);
    if (!t) return fail(t.error());
    tmpl = std::move(t).value();
  }
  trainer::DataOptions dopt;
  dopt.template_ = tmpl ? &*tmpl : nullptr;
  auto faces = trainer::load_labelled_faces(std::vector<fs::path>(data.begin(), data.end()), dopt);
  if (!faces) return fail(faces.error());
  std::vector<Eigen::MatrixX2d> truth;
  for (const auto& f : *faces) truth.push_back(f.truth68);

  trainer::EvaluationSummary summary;
  std::vector<trainer::FaceOutcome> outcomes;
  if (!model_path.empty()) {
    auto model = asm_core::read_model(model_path);
    if (!model) return fail(model.error());
    auto lm = asm_core::Landmarker::create(std::move(model).value());
    if (!lm) return fail(lm.error());
    std::vector<int> items(faces->size());
    for (std::size_t i = 0; i < items.size(); ++i) items[i] = static_cast<int>(i);
    auto shared = std::make_shared<asm_core::Landmarker>(std::move(lm).value());
    auto r = trainer::evaluate_items(truth, items, predictor(shared, *faces));
    if (!r) return fail(r.error());
    summary = r->summary;
    outcomes = r->faces;
  } else {
    std::vector<std::string> groups;
    for (const auto& f : *faces) groups.push_back(f.group);
    auto fold_of = trainer::assign_folds(groups, folds, settings.seed);
    if (!fold_of) return fail(fold_of.error());
    std::optional<trainer::DenseTables> tables;
    if (tmpl) {
      auto d = trainer::dense_tables(*tmpl);
      if (!d) return fail(d.error());
      tables = std::move(d).value();
    }
    // Every image read once, not once per fold it trains in or is tested in.
    auto all_samples = trainer::read_samples(*faces);
    if (!all_samples) return fail(all_samples.error());
    const trainer::TrainOptions o = train_options(settings, static_cast<int>(faces->front().shape.rows()), tables ? &*tables : nullptr);
    apps::ProgressBar bar("folds");
    bar.update(0, folds);
    auto train_fold = [&](const std::vector<int>& train_items, int) -> Result<trainer::Predictor> {
      std::vector<trainer::TrainingSample> samples;
      for (int i : train_items) samples.push_back((*all_samples)[static_cast<std::size_t>(i)]);
      auto model = trainer::train(samples, o);
      if (!model) return model.error();
      auto lm = asm_core::Landmarker::create(std::move(model).value(), apps::landmarker_detect_options(settings));
      if (!lm) return lm.error();
      return predictor(std::make_shared<asm_core::Landmarker>(std::move(lm).value()), *faces, &*all_samples);
    };
    auto cv = trainer::cross_validate(truth, *fold_of, train_fold,
                                      [&](int fold, int k, const trainer::EvaluationSummary&) { bar.update(fold + 1, k); });
    bar.finish();
    if (!cv) return fail(cv.error());
    summary = cv->summary;
    outcomes = cv->faces;
  }

  const std::string name = model_path.empty() ? "avateer ASM, " + std::to_string(folds) + "-fold" : fs::path(model_path).stem().string();
  if (Status s = trainer::write_ced_png(ced, {trainer::ced_curve(name, outcomes)}); !s) return fail(s.error());
  if (json) {
    std::cout << trainer::format_summary_json(summary) << "\n";
  } else {
    std::cout << summary.report() << "\nCED curve: " << ced << "\n";
  }
  return 0;
}
