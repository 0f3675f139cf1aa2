// format_run_json / write_run_json, and reading them back (fold_report.h).
#include "avateer/trainer/fold_report.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include <limits>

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

namespace {

using Json = nlohmann::json;

Error bad(const std::string& source, const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, source, field, what); }

// The field `key` of object `o` as a string / integer / boolean; `optional` allows it to be absent
// or null (then `fallback`).
Result<std::string> string_field(const Json& o, const char* key, const std::string& source, const std::string& at, bool optional = false) {
  const auto it = o.find(key);
  if (it == o.end() || it->is_null()) {
    if (optional) return std::string();
    return bad(source, at + key, "missing");
  }
  if (!it->is_string()) return bad(source, at + key, "expected a string");
  return it->get<std::string>();
}

Result<long long> int_field(const Json& o, const char* key, const std::string& source, const std::string& at, long long lo, long long hi,
                            long long fallback) {
  const auto it = o.find(key);
  if (it == o.end() || it->is_null()) return fallback;
  if (!it->is_number_integer() && !it->is_number_unsigned()) return bad(source, at + key, "expected an integer");
  if (it->is_number_unsigned() && it->get<unsigned long long>() > static_cast<unsigned long long>(hi)) {
    return bad(source, at + key, "expected " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  const long long v = it->is_number_unsigned() ? static_cast<long long>(it->get<unsigned long long>()) : it->get<long long>();
  if (v < lo || v > hi) return bad(source, at + key, std::to_string(v) + ", expected " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

}  // namespace

Result<RunReport> parse_run_json(std::string_view text, const std::string& source) {
  if (text.size() > kMaxRunJsonBytes) {
    return Error(ErrorKind::kTooLarge, source, "file", std::to_string(text.size()) + " bytes, the limit is " + std::to_string(kMaxRunJsonBytes));
  }
  Json j = Json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded()) return Error(ErrorKind::kParse, source, "file", "not JSON");
  if (!j.is_object()) return bad(source, "file", "expected a JSON object");
  auto format = string_field(j, "format", source, "");
  if (!format) return format.error();
  if (*format != "avateer.eval_faces") return Error(ErrorKind::kVersion, source, "format", "\"" + *format + "\", expected \"avateer.eval_faces\"");
  auto version = int_field(j, "version", source, "", 0, std::numeric_limits<int>::max(), -1);
  if (!version) return version.error();
  if (*version != 1) return Error(ErrorKind::kVersion, source, "version", "this build reads version 1, found " + std::to_string(*version));
  RunReport r;
  auto landmarker = string_field(j, "landmarker", source, "", true);
  if (!landmarker) return landmarker.error();
  r.landmarker = *landmarker;
  auto folds = int_field(j, "folds", source, "", 0, 1000, 0);
  if (!folds) return folds.error();
  r.folds = static_cast<int>(*folds);
  auto seed = int_field(j, "seed", source, "", 0, std::numeric_limits<long long>::max(), 0);
  if (!seed) return seed.error();
  r.seed = static_cast<std::uint64_t>(*seed);
  if (const auto c = j.find("crops_csv"); c != j.end() && !c->is_null()) {
    if (!c->is_array()) return bad(source, "crops_csv", "expected an array");
    for (std::size_t k = 0; k < c->size(); ++k) {
      if (!(*c)[k].is_string()) return bad(source, "crops_csv[" + std::to_string(k) + "]", "expected a string");
      r.crops_csv.emplace_back((*c)[k].get<std::string>());
    }
  }
  const auto faces = j.find("faces");
  if (faces == j.end() || !faces->is_array()) return bad(source, "faces", "expected an array");
  if (faces->size() > kMaxRunJsonFaces) return Error(ErrorKind::kTooLarge, source, "faces", std::to_string(faces->size()) + " faces");
  for (std::size_t k = 0; k < faces->size(); ++k) {
    const Json& o = (*faces)[k];
    const std::string at = "faces[" + std::to_string(k) + "].";
    if (!o.is_object()) return bad(source, "faces[" + std::to_string(k) + "]", "expected an object");
    FaceRecord f;
    auto image = string_field(o, "image", source, at);
    if (!image) return image.error();
    f.image = *image;
    auto group = string_field(o, "group", source, at, true);
    if (!group) return group.error();
    f.group = *group;
    auto fold = int_field(o, "fold", source, at, 0, 1000, -1);
    if (!fold) return fold.error();
    f.fold = static_cast<int>(*fold);
    auto face = int_field(o, "face", source, at, 0, 1'000'000, 0);
    if (!face) return face.error();
    f.face = static_cast<int>(*face);
    const auto found = o.find("found");
    if (found == o.end() || !found->is_boolean()) return bad(source, at + "found", "expected true or false");
    const auto nme = o.find("nme");
    if (found->get<bool>()) {
      if (nme == o.end() || !nme->is_number()) return bad(source, at + "nme", "expected a number (the face was found)");
      const double v = nme->get<double>();
      if (!std::isfinite(v) || v < 0) return bad(source, at + "nme", "expected a finite value >= 0");
      FaceError e;
      e.nme = v;
      e.region_nme.fill(std::numeric_limits<double>::quiet_NaN());
      f.outcome = e;
    } else if (nme != o.end() && !nme->is_null()) {
      return bad(source, at + "nme", "expected null (the face was not found)");
    }
    r.faces.push_back(std::move(f));
  }
  std::vector<FaceOutcome> outcomes;
  for (const FaceRecord& f : r.faces) outcomes.push_back(f.outcome);
  r.summary = summarize(outcomes);
  return r;
}

Result<RunReport> read_run_json(const std::filesystem::path& path) {
  auto text = schema::read_file(path, kMaxRunJsonBytes);
  if (!text) return text.error();
  return parse_run_json(*text, path.string());
}

}  // namespace avateer::trainer
