// format_run_json / write_run_json (fold_report.h).
#include "avateer/trainer/fold_report.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "avateer/data_schema/files.h"

namespace avateer::trainer {

std::string format_run_json(const RunReport& r) {
  nlohmann::ordered_json j;
  j["format"] = "avateer.eval_faces";
  j["version"] = 1;
  j["landmarker"] = r.landmarker;
  j["folds"] = r.folds;
  j["seed"] = r.folds > 0 ? nlohmann::ordered_json(r.seed) : nlohmann::ordered_json(nullptr);
  nlohmann::ordered_json csv = nlohmann::ordered_json::array();
  for (const auto& p : r.crops_csv) csv.push_back(p.generic_string());
  j["crops_csv"] = csv;
  j["summary"] = nlohmann::ordered_json::parse(format_summary_json(r.summary));
  nlohmann::ordered_json folds = nlohmann::ordered_json::array();
  for (const EvaluationSummary& s : r.fold_summaries) folds.push_back(nlohmann::ordered_json::parse(format_summary_json(s)));
  j["fold_summaries"] = folds;
  nlohmann::ordered_json faces = nlohmann::ordered_json::array();
  for (const FaceRecord& f : r.faces) {
    nlohmann::ordered_json o;
    o["image"] = f.image;
    if (f.face > 0) o["face"] = f.face;
    o["group"] = f.group;
    o["fold"] = f.fold >= 0 ? nlohmann::ordered_json(f.fold) : nlohmann::ordered_json(nullptr);
    o["found"] = f.outcome.has_value();
    o["nme"] = f.outcome && std::isfinite(f.outcome->nme) ? nlohmann::ordered_json(f.outcome->nme) : nlohmann::ordered_json(nullptr);
    faces.push_back(std::move(o));
  }
  j["faces"] = faces;
  return j.dump(1) + "\n";
}

Status write_run_json(const std::filesystem::path& path, const RunReport& r) { return schema::write_file_atomic(path, format_run_json(r)); }

}  // namespace avateer::trainer
