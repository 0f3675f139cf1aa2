// avateer-eval: how well an ASM finds the 68 points on faces it did not train on.
//   avateer-eval --model MODEL [--json] [--ced FILE.png] [--faces-json FILE] DATA...
//   avateer-eval --folds K [--template MANIFEST_OR_MESH] [--flip] [--seed N] [--json] [--ced FILE.png]
//                [--faces-json FILE] DATA...
//   avateer-eval --plot RUN.json... --ced FILE.png [--title T] [--label L...]   the CED curves of saved runs in one figure
// --label names a run (its CED legend and --faces-json), or with --plot each RUN.json in order.
// DATA (positional, or --data DIR...): folders of images with .pts / .avateer.json, dlib XML
// files, .dataset.json manifests (trainer/training_data.h). A file that cannot be used (a
// malformed .pts, an unreadable image, a face without 68 points) is reported by name and counted;
// the run goes on with the others.
// The second form trains and tests within each of K folds: the one assignment of the data
// (trainer/folds.h, assign_dataset_folds: crops of one source photo, by the dataset's crops.csv,
// or whole file-name groups, never straddle folds), the same as bench_dlib_peer's for the same
// data, K and seed; flips only inside the training folds.
// Each face is searched as a user's photo is: Landmarker::find_faces (every detected face,
// fitted), and the fitted face whose detection matches the ground truth (asm_core::match_box) is
// scored; when none matches the face is a miss, counted as a failure. NME: mean point error over
// the outer-eye-corner distance (0-based points 36 and 45), in percent. A dense model is scored on
// its 68 correspondence vertices against the real ground truth (truth68).
// --faces-json FILE writes every face's fold, whether it was found, and its NME
// (trainer/fold_report.h), as bench_dlib_peer --out does for dlib.
// --off-face judges the model's off-face test (asm_core/cascade.h: quality below 0.5) on held-out
// faces: each scored fit, and one fit per face from a deliberately wrong box (its box moved 1.2
// widths, or scaled by 0.4 or 2.5), against the truth (NME above 25%: off the face); it prints
// the precision and recall of calling a fit off the face.
#include <CLI/CLI.hpp>

#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "../common/cli.h"
#include "../common/progress.h"
#include "../common/training.h"
#include "avateer/asm_core/landmarker.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/trainer/cascade_training.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/evaluation.h"
#include "avateer/trainer/fold_report.h"
#include "avateer/trainer/folds.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

using avateer::apps::fail;

// --off-face: every scored fit, and a fit from a deliberately wrong box per face, judged by the
// model's off-face test (quality below 0.5) against the truth (NME above 25%: off the face).
struct OffFaceCounts {
  int fits = 0, wrong_box_fits = 0;
  int true_off = 0, false_off = 0, missed_off = 0;  // predicted off and off; predicted off but on; off but not predicted
  void add(double quality, double nme, bool wrong_box) {
    ++fits;
    wrong_box_fits += wrong_box ? 1 : 0;
    const bool predicted = quality<0.5, off = nme> trainer::kOffFaceNme;
    true_off += predicted && off;
    false_off += predicted && !off;
    missed_off += !predicted && off;
  }
  std::string report() const {
    const double precision = true_off + false_off ? static_cast<double>(true_off) / (true_off + false_off) : 1.0;
    const double recall = true_off + missed_off ? static_cast<double>(true_off) / (true_off + missed_off) : 1.0;
    std::ostringstream o;
    o << "off-face test (quality < 0.5 called off; off = NME > " << trainer::kOffFaceNme << "%): " << fits << " fits on held-out faces ("
      << wrong_box_fits << " from deliberately wrong boxes), " << true_off + missed_off << " off the face; precision " << std::fixed
      << std::setprecision(3) << precision << ", recall " << recall << " (" << false_off << " good fits rejected, " << missed_off
      << " off-face fits kept)";
    return o.str();
  }
};

// The deliberately wrong box of item k: its box moved 1.2 widths right or down, or scaled by 0.4
// or 2.5 about its centre (in turn).
asm_core::FaceBox wrong_box(asm_core::FaceBox b, int k) {
  const Eigen::Vector2d c = b.centre();
  switch (k % 4) {
    case 0: b.x += 1.2 * b.width; break;
    case 1: b.y += 1.2 * b.height; break;
    default: {
      const double f = k % 4 == 2 ? 0.4 : 2.5;
      b.width *= f;
      b.height *= f;
      b.x = c.x() - 0.5 * b.width;
      b.y = c.y() - 0.5 * b.height;
    }
  }
  return b;
}

// The predictor of one landmarker over the faces: every face found and fitted, then the one whose
// detection matches this face's ground truth. The image comes from `images` when given (already
// read), else from its file. With `off_face`, the fit's quality and a wrong box's fit are counted.
trainer::Predictor predictor(std::shared_ptr<asm_core::Landmarker> lm, const std::vector<trainer::LabelledFace>& faces,
                             const std::vector<trainer::TrainingSample>* images = nullptr, OffFaceCounts* off_face = nullptr) {
  return [lm, &faces, images, off_face](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
    const trainer::LabelledFace& f = faces[static_cast<std::size_t>(item)];
    const cv::Mat image = images ? (*images)[static_cast<std::size_t>(item)].image : cv::imread(f.image.string(), cv::IMREAD_COLOR);
    if (image.empty()) return Error(ErrorKind::kIo, f.image.string(), "image", "cannot be read or decoded");
    auto found = lm->find_faces(image);
    if (!found) return Error(found.error().kind(), f.image.string(), found.error().field(), found.error().what());
    std::vector<asm_core::FaceBox> boxes;
    for (const asm_core::LandmarkedFace& lf : *found) boxes.push_back(lf.box);
    const auto match = asm_core::match_box(boxes, f.truth68);
    if (off_face) {
      if (match) {
        const asm_core::LandmarkedFace& lf = (*found)[*match];
        if (auto e = trainer::face_error(lf.points68, f.truth68)) off_face->add(lf.fit.quality, e->nme, false);
      }
      const asm_core::FaceBox base = match ? (*found)[*match].box : asm_core::shape_bounds(f.truth68);
      auto wrong = lm->fit(image, wrong_box(base, item));
      if (!wrong) return wrong.error();
      if (auto e = trainer::face_error(wrong->points68, f.truth68)) off_face->add(wrong->fit.quality, e->nme, true);
    }
    if (!match) return std::optional<Eigen::MatrixX2d>();
    return std::optional<Eigen::MatrixX2d>((*found)[*match].points68);
  };
}

void print_problems(const std::vector<Error>& problems) {
  if (problems.empty()) return;
  std::cerr << "avateer-eval: " << problems.size() << " file" << (problems.size() == 1 ? "" : "s") << " or faces left out (bad input):\n";
  for (const Error& e : problems) std::cerr << "  " << e.message() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-eval: NME, failure rates, AUC and a CED curve of an Active Shape Model"};
  std::string model_path, template_path, mesh, ced = "avateer-eval-ced.png", faces_json;
  int folds = 0;
  bool json = false;
  apps::TrainingSettings settings;  // avateer-train's defaults
  std::vector<std::string> data, data_opt;
  app.add_option("--model", model_path, "A trained model to evaluate");
  app.add_option("--folds", folds, "Cross-validate: train and test within K folds (the dataset's one assignment, folds.h)")
      ->check(CLI::Range(2, 100));
  app.add_option("--template", template_path, "With --folds: train dense models of this template (manifest or mesh, or \"default\")");
  app.add_option("--mesh", mesh, "With --template: the manifest's mesh, when it is not where the manifest says");
  apps::add_training_options(app, settings, "With --folds: ");
  app.add_flag("--json", json, "Print the figures as one JSON object on stdout");
  app.add_option("--ced", ced, "The CED curve PNG to write");
  app.add_option("--faces-json", faces_json, "Write every face's image, fold, found and NME to this JSON file (trainer/fold_report.h)");
  bool off_face = false;
  app.add_flag("--off-face", off_face,
               "Also judge the model's off-face test: each scored fit and one fit per face from a deliberately wrong box, "
               "precision and recall of quality < 0.5 against NME > 25%");
  app.add_option("--data", data_opt, "The data (as DATA): folders, dlib XML files or .dataset.json manifests");
  std::vector<std::string> plot;
  std::string title;
  app.add_option("--plot", plot,
                 "Draw the CED curves of saved runs (--faces-json files, or bench_dlib_peer's *_faces.json) into --ced, "
                 "and print their summaries; no model is run");
  app.add_option("--title", title, "With --plot: the figure's title");
  std::vector<std::string> labels;
  app.add_option("--label", labels,
                 "The run's name in the CED legend and in --faces-json (default \"avateer ASM, K-fold\" or the model's "
                 "stem); with --plot, one per RUN.json in order (default: each run's own name)");
  app.add_option("data", data, "Folders of images with .pts / .avateer.json, dlib XML files, or .dataset.json manifests");
  CLI11_PARSE(app, argc, argv);
  data.insert(data.end(), data_opt.begin(), data_opt.end());
  if (!plot.empty()) {
    std::vector<trainer::CedCurve> curves;
    for (const std::string& f : plot) {
      auto r = trainer::read_run_json(f);
      if (!r) return fail(r.error());
      std::vector<trainer::FaceOutcome> outcomes;
      for (const trainer::FaceRecord& face : r->faces) outcomes.push_back(face.outcome);
      const std::size_t k = curves.size();
      const std::string label = k < labels.size() ? labels[k] : r->landmarker.empty() ? fs::path(f).stem().string() : r->landmarker;
      curves.push_back(trainer::ced_curve(label, outcomes));
      std::cout << label << ": " << r->summary.report() << "\n";
    }
    trainer::CedPlotOptions po;
    if (!title.empty()) po.title = title;
    if (Status s = trainer::write_ced_png(ced, curves, po); !s) return fail(s.error());
    std::cout << "CED curve: " << ced << "\n";
    return 0;
  }
  if (data.empty()) {
    std::cerr << "avateer-eval: give the data: DATA... or --data DIR...\n";
    return 2;
  }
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
  auto loaded = trainer::load_labelled_data(std::vector<fs::path>(data.begin(), data.end()), dopt);
  if (!loaded) return fail(loaded.error());
  print_problems(loaded->problems);
  const std::vector<trainer::LabelledFace>& faces = loaded->faces;
  std::vector<Eigen::MatrixX2d> truth;
  for (const auto& f : faces) truth.push_back(f.truth68);

  trainer::RunReport report;
  OffFaceCounts off_counts;
  std::vector<trainer::FaceOutcome> outcomes;
  std::vector<int> fold_of(faces.size(), -1);
  std::vector<std::string> names, groups;
  for (const auto& f : faces) {
    names.push_back(f.name);
    groups.push_back(f.group);
  }
  if (!model_path.empty()) {
    auto model = asm_core::read_model(model_path);
    if (!model) return fail(model.error());
    auto lm = asm_core::Landmarker::create(std::move(model).value());
    if (!lm) return fail(lm.error());
    std::vector<int> items(faces.size());
    for (std::size_t i = 0; i < items.size(); ++i) items[i] = static_cast<int>(i);
    auto shared = std::make_shared<asm_core::Landmarker>(std::move(lm).value());
    auto r = trainer::evaluate_items(truth, items, predictor(shared, faces, nullptr, off_face ? &off_counts : nullptr));
    if (!r) return fail(r.error());
    report.summary = r->summary;
    outcomes = r->faces;
  } else {
    auto plan = trainer::assign_face_folds(faces, folds, settings.seed);
    if (!plan) return fail(plan.error());
    fold_of = plan->fold;
    names = plan->name;
    groups = plan->group;
    report.crops_csv = plan->crops_csv;
    std::cerr << "avateer-eval: " << faces.size() << " faces in " << folds << " folds (seed " << settings.seed << "): " << plan->from_crops
              << " grouped by source photo";
    for (const fs::path& c : plan->crops_csv) std::cerr << " (" << c.string() << ")";
    std::cerr << ", " << faces.size() - static_cast<std::size_t>(plan->from_crops) << " by file name\n";
    std::optional<trainer::DenseTables> tables;
    if (tmpl) {
      auto d = trainer::dense_tables(*tmpl);
      if (!d) return fail(d.error());
      tables = std::move(d).value();
    }
    // Every image read once, not once per fold it trains in or is tested in.
    auto all_samples = trainer::read_samples(faces);
    if (!all_samples) return fail(all_samples.error());
    const trainer::TrainOptions o = train_options(settings, static_cast<int>(faces.front().shape.rows()), tables ? &*tables : nullptr);
    apps::ProgressBar bar("folds");
    bar.update(0, folds);
    auto train_fold = [&](const std::vector<int>& train_items, int) -> Result<trainer::Predictor> {
      std::vector<trainer::TrainingSample> samples;
      for (int i : train_items) samples.push_back((*all_samples)[static_cast<std::size_t>(i)]);
      auto model = trainer::train(samples, o);
      if (!model) return model.error();
      auto lm = asm_core::Landmarker::create(std::move(model).value(), apps::landmarker_detect_options(settings));
      if (!lm) return lm.error();
      return predictor(std::make_shared<asm_core::Landmarker>(std::move(lm).value()), faces, &*all_samples, off_face ? &off_counts : nullptr);
    };
    auto cv =
        trainer::cross_validate(truth, plan->fold, train_fold, [&](int fold, int k, const trainer::EvaluationSummary&) { bar.update(fold + 1, k); });
    bar.finish();
    if (!cv) return fail(cv.error());
    report.summary = cv->summary;
    report.fold_summaries = cv->fold_summaries;
    outcomes = cv->faces;
  }

  const std::string name = !labels.empty()      ? labels[0]
                           : model_path.empty() ? "avateer ASM, " + std::to_string(folds) + "-fold"
                                                : fs::path(model_path).stem().string();
  if (Status s = trainer::write_ced_png(ced, {trainer::ced_curve(name, outcomes)}); !s) return fail(s.error());
  if (!faces_json.empty()) {
    report.landmarker = name;
    report.folds = folds;
    report.seed = settings.seed;
    for (std::size_t i = 0; i < faces.size(); ++i) report.faces.push_back({names[i], groups[i], fold_of[i], outcomes[i], faces[i].face});
    if (Status s = trainer::write_run_json(faces_json, report); !s) return fail(s.error());
  }
  if (json) {
    std::cout << trainer::format_summary_json(report.summary) << "\n";
    if (off_face) std::cerr << off_counts.report() << "\n";
  } else {
    std::cout << report.summary.report() << "\nCED curve: " << ced << "\n";
    if (off_face) std::cout << off_counts.report() << "\n";
    if (!faces_json.empty()) std::cout << "faces: " << faces_json << "\n";
    if (!loaded->problems.empty()) std::cout << loaded->problems.size() << " files or faces left out as bad input (listed on stderr)\n";
  }
  return 0;
}
