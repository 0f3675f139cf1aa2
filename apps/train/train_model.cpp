#include "train_model.h"
#include "../common/cli.h"

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "../common/progress.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"

namespace fs = std::filesystem;

namespace avateer::apps {

int run_train(const TrainCommand& c) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<face::FaceTemplate> tmpl;
  if (!c.template_path.empty()) {
    auto t = load_template_arg(c.template_path, c.mesh);
    if (!t) return fail(t.error());
    tmpl = std::move(t).value();
  }
  trainer::DataOptions dopt;
  dopt.template_ = tmpl ? &*tmpl : nullptr;
  ProgressBar reading(tmpl ? "reading and densifying" : "reading");
  dopt.progress = [&](int done, int total) { reading.update(done, total); };
  std::vector<fs::path> inputs(c.data.begin(), c.data.end());
  auto loaded = trainer::load_labelled_data(inputs, dopt);
  reading.finish();
  if (!loaded) return fail(loaded.error());
  // Bad input (a malformed .pts, an unreadable image, a face without 68 points) is left out.
  if (!loaded->problems.empty()) {
    std::cerr << "avateer-train: " << loaded->problems.size() << " files or faces left out (bad input):\n";
    for (const Error& e : loaded->problems) std::cerr << "  " << e.message() << "\n";
  }
  const std::vector<trainer::LabelledFace>* faces = &loaded->faces;
  auto samples = trainer::read_samples(*faces);
  if (!samples) return fail(samples.error());

  std::optional<trainer::DenseTables> tables;
  if (tmpl) {
    auto d = trainer::dense_tables(*tmpl);
    if (!d) return fail(d.error());
    tables = std::move(d).value();
  }
  const trainer::TrainOptions o = train_options(c.settings, static_cast<int>(samples->front().shape.rows()), tables ? &*tables : nullptr);
  ProgressBar training("training");
  auto model = trainer::train(*samples, o, [&](int done, int total) { training.update(done, total); });
  training.finish();
  if (!model) return fail(model.error());
  if (Status s = asm_core::write_model(c.out, *model); !s) return fail(s.error());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  int densified = 0;
  double densify_rms = 0;
  for (const auto& f : *faces) {
    densified += f.densified;
    densify_rms += f.densify_rms_px;
  }
  std::cout << "wrote " << c.out << ": " << model->landmark_count() << " landmarks, " << model->shape.mode_count() << " shape modes, "
            << model->levels.size() << " levels, from " << faces->size() << " faces" << (c.settings.flip ? " and their mirrors" : "")
            << (densified ? " (" + std::to_string(densified) + " densified by the template fit)" : "") << " in " << seconds << " s"
            << (loaded->problems.empty() ? "" : "; " + std::to_string(loaded->problems.size()) + " files or faces left out as bad input") << "\n";
  if (!c.report.empty()) {
    nlohmann::ordered_json j;
    j["model"] = c.out;
    j["faces"] = faces->size();
    j["left_out"] = loaded->problems.size();  // files or faces of bad input
    j["flip"] = c.settings.flip;
    j["seed"] = c.settings.seed;
    j["landmarks"] = model->landmark_count();
    j["shape_modes"] = model->shape.mode_count();
    j["levels"] = model->levels.size();
    j["template"] = tables ? nlohmann::ordered_json(tables->link.id) : nlohmann::ordered_json(nullptr);
    j["densified"] = densified;
    j["densify_mean_rms_px"] = densified ? densify_rms / densified : 0.0;
    j["box_detector"] = model->box.detector;
    j["seconds"] = seconds;
    j["training_options"] = nlohmann::ordered_json::parse(model->training_options_json, nullptr, false);
    if (Status s = schema::write_file_atomic(c.report, j.dump(2) + "\n"); !s) return fail(s.error());
  }
  return 0;
}

}  // namespace avateer::apps
