#include "dlib_peer_folds.h"

#include <chrono>
#include <cstdio>
#include <iostream>

#include "avateer/trainer/evaluation.h"
#include "avateer/trainer/fold_report.h"
#include "avateer/trainer/folds.h"
#include "avateer/trainer/training_data.h"

namespace avateer::bench {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The fold's training samples: every training face and its mirror (each sample's cv::Mat shares,
// and so keeps alive, the pixels dlib trains on).
std::vector<DlibTrainSample> training_samples(const std::vector<Face>& faces, const std::vector<int>& items, int& placed_boxes) {
  const BoxFromPoints placement = calibrate_boxes(faces, items);
  std::vector<DlibTrainSample> samples;
  placed_boxes = 0;
  for (int i : items) {
    const Face& f = faces[static_cast<std::size_t>(i)];
    cv::Rect box = f.box ? *f.box : placement.apply(f.truth);
    placed_boxes += !f.box;
    samples.push_back({f.gray, box, f.truth});
    cv::Mat flipped;
    cv::flip(f.gray, flipped, 1);
    samples.push_back({flipped, mirror_box(box, f.gray.cols), mirror_points(f.truth, f.gray.cols)});
  }
  return samples;
}

std::string nme_text(const trainer::FaceOutcome& f) {
  if (!f) return "miss";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", f->nme);
  return buf;
}

}  // namespace

int run_folds(LoadedFaces& data, const FoldsRun& run) {
  std::vector<Face>& faces = data.faces;
  Result<trainer::FoldPlan> plan = trainer::assign_face_folds(data.labelled, run.folds, run.seed);
  if (!plan) {
    std::cerr << plan.error().message() << "\n";
    return 1;
  }
  std::vector<Eigen::MatrixX2d> truth;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    faces[i].name = plan->name[i];
    faces[i].group = plan->group[i];
    truth.push_back(faces[i].truth);
  }
  const std::vector<int>* folds = &plan->fold;
  std::printf("folds: %d (seed %llu), %d faces grouped by source photo", run.folds, static_cast<unsigned long long>(run.seed), plan->from_crops);
  for (const auto& c : plan->crops_csv) std::printf(" (%s)", c.string().c_str());
  std::printf(", %zu by file name\n", faces.size() - static_cast<std::size_t>(plan->from_crops));

  std::vector<double> train_seconds;
  trainer::TrainFold train = [&](const std::vector<int>& items, int fold) -> Result<trainer::Predictor> {
    int placed = 0;
    const std::vector<DlibTrainSample> samples = training_samples(faces, items, placed);
    const auto t0 = Clock::now();
    Result<DlibShapePredictor> sp = train_dlib_shape_predictor(samples, {.threads = run.threads});
    if (!sp) return sp.error();
    train_seconds.push_back(seconds_since(t0));
    std::printf("fold %d: trained on %zu samples (%zu faces + mirrors, %d boxes placed from points) in %.1f s\n", fold, samples.size(), items.size(),
                placed, train_seconds.back());
    std::fflush(stdout);
    return trainer::Predictor([&faces, model = std::move(*sp)](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
      const Face& f = faces[static_cast<std::size_t>(item)];
      if (!f.box) return std::optional<Eigen::MatrixX2d>();
      return std::optional<Eigen::MatrixX2d>(model.predict(f.gray, *f.box));
    });
  };
  const auto t_cv = Clock::now();
  Result<trainer::CrossValidation> cv = trainer::cross_validate(truth, *folds, train, [](int fold, int k, const trainer::EvaluationSummary& s) {
    std::printf("fold %d/%d: %s\n", fold, k, s.report().c_str());
    std::fflush(stdout);
  });
  if (!cv) {
    std::cerr << cv.error().message() << "\n";
    return 1;
  }
  const double cv_seconds = seconds_since(t_cv);

  Result<DlibShapePredictor> ref = DlibShapePredictor::load(run.predictor_300w);
  if (!ref) {
    std::cerr << ref.error().message() << "\n";
    return 1;
  }
  std::vector<int> all(faces.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  Result<trainer::ItemsEvaluation> ref_eval = trainer::evaluate_items(truth, all, [&](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
    const Face& f = faces[static_cast<std::size_t>(item)];
    if (!f.box) return std::optional<Eigen::MatrixX2d>();
    return std::optional<Eigen::MatrixX2d>(ref->predict(f.bgr, *f.box));
  });
  if (!ref_eval) {
    std::cerr << ref_eval.error().message() << "\n";
    return 1;
  }

  if (faces.size() <= kMaxFaceLines) std::printf("\n%-28s %-16s %4s %-5s %8s %8s\n", "face", "group", "fold", "box", "cv_nme", "300w_nme");
  for (std::size_t i = 0; i < faces.size() && faces.size() <= kMaxFaceLines; ++i) {
    const Face& f = faces[i];
    std::printf("%-28s %-16s %4d %-5s %8s %8s\n", f.name.c_str(), f.group.c_str(), (*folds)[i], !f.box ? "miss" : (f.box_from_2x ? "2x" : "1x"),
                nme_text(cv->faces[i]).c_str(), nme_text(ref_eval->faces[i]).c_str());
  }
  double total_train = 0;
  for (double s : train_seconds) total_train += s;
  std::printf("\ndlib shape_predictor_trainer (defaults), %d-fold CV, seed %llu, faces + mirrors, dlib HOG boxes:\n  %s\n", run.folds,
              static_cast<unsigned long long>(run.seed), cv->summary.report().c_str());
  std::printf("  training %.1f s in all (%.1f s per fold), cross-validation %.1f s\n", total_train,
              total_train / static_cast<double>(train_seconds.size()), cv_seconds);
  std::printf("dlib 300-W model (trained on 300-W, which holds the HELEN, LFPW and AFW photos), all faces, same boxes:\n  %s\n",
              ref_eval->summary.report().c_str());

  if (!data.problems.empty()) std::printf("%zu files or faces left out as bad input (listed on stderr)\n", data.problems.size());

  if (!run.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(run.out, ec);
    const std::string cv_name = "dlib trainer, " + std::to_string(run.folds) + "-fold CV";
    trainer::RunReport cv_report{cv_name, run.folds, run.seed, plan->crops_csv, cv->summary, cv->fold_summaries, {}};
    trainer::RunReport ref_report{"dlib 300-W model (seen)", 0, 0, plan->crops_csv, ref_eval->summary, {}, {}};
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const int face = data.labelled[i].face;
      cv_report.faces.push_back({faces[i].name, faces[i].group, (*folds)[i], cv->faces[i], face});
      ref_report.faces.push_back({faces[i].name, faces[i].group, -1, ref_eval->faces[i], face});
    }
    for (Status s : {trainer::write_summary_json(run.out / "dlib_trained_cv.json", cv->summary),
                     trainer::write_summary_json(run.out / "dlib_300w.json", ref_eval->summary),
                     trainer::write_run_json(run.out / "dlib_trained_cv_faces.json", cv_report),
                     trainer::write_run_json(run.out / "dlib_300w_faces.json", ref_report),
                     trainer::write_ced_png(run.out / "ced.png",
                                            {trainer::ced_curve(cv_name, cv->faces), trainer::ced_curve("dlib 300-W model (seen)", ref_eval->faces)},
                                            {.title = run.data_label + ", dlib HOG boxes, misses as failures"})}) {
      if (!s) {
        std::cerr << s.error().message() << "\n";
        return 1;
      }
    }
    std::printf("wrote %s/{dlib_trained_cv.json,dlib_300w.json,dlib_trained_cv_faces.json,dlib_300w_faces.json,ced.png}\n", run.out.string().c_str());
  }
  return 0;
}

int run_train_test(LoadedFaces& train, LoadedFaces& test, const FoldsRun& run) {
  std::vector<int> items(train.faces.size());
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = static_cast<int>(i);
  int placed = 0;
  const std::vector<DlibTrainSample> samples = training_samples(train.faces, items, placed);
  const auto t0 = Clock::now();
  Result<DlibShapePredictor> sp = train_dlib_shape_predictor(samples, {.threads = run.threads});
  if (!sp) {
    std::cerr << sp.error().message() << "\n";
    return 1;
  }
  const double train_s = seconds_since(t0);
  std::printf("trained on %zu samples (%zu faces + mirrors, %d boxes placed from points) in %.1f s\n", samples.size(), items.size(), placed, train_s);
  Result<DlibShapePredictor> ref = DlibShapePredictor::load(run.predictor_300w);
  if (!ref) {
    std::cerr << ref.error().message() << "\n";
    return 1;
  }
  std::vector<Eigen::MatrixX2d> truth;
  std::vector<int> all(test.faces.size());
  for (std::size_t i = 0; i < test.faces.size(); ++i) {
    truth.push_back(test.faces[i].truth);
    all[i] = static_cast<int>(i);
  }
  auto score = [&](const DlibShapePredictor& model, bool bgr) {
    return trainer::evaluate_items(truth, all, [&](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
      const Face& f = test.faces[static_cast<std::size_t>(item)];
      if (!f.box) return std::optional<Eigen::MatrixX2d>();
      return std::optional<Eigen::MatrixX2d>(model.predict(bgr ? f.bgr : f.gray, *f.box));
    });
  };
  Result<trainer::ItemsEvaluation> trained = score(*sp, false), seen = score(*ref, true);
  if (!trained || !seen) {
    std::cerr << (trained ? seen.error() : trained.error()).message() << "\n";
    return 1;
  }
  std::printf("dlib shape_predictor_trainer (defaults) trained on all the data, on the test faces:\n  %s\n", trained->summary.report().c_str());
  std::printf("dlib 300-W model, same boxes:\n  %s\n", seen->summary.report().c_str());
  if (!run.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(run.out, ec);
    trainer::RunReport report{"dlib trainer, trained on all", 0, run.seed, {}, trained->summary, {}, {}};
    for (std::size_t i = 0; i < test.faces.size(); ++i)
      report.faces.push_back({test.faces[i].name, test.faces[i].group, -1, trained->faces[i], test.labelled[i].face});
    for (Status s : {trainer::write_summary_json(run.out / "dlib_trained_test.json", trained->summary),
                     trainer::write_run_json(run.out / "dlib_trained_test_faces.json", report),
                     trainer::write_ced_png(run.out / "ced_test.png", {trainer::ced_curve("dlib trainer", trained->faces),
                                                                       trainer::ced_curve("dlib 300-W model (seen)", seen->faces)})}) {
      if (!s) {
        std::cerr << s.error().message() << "\n";
        return 1;
      }
    }
  }
  return 0;
}

}  // namespace avateer::bench
