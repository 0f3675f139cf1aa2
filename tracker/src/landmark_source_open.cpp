// open_landmark_source (landmark_source.h): a spec string to one of the sources.
#include <string>

#include "avateer/tracker/landmark_source.h"
#include "avateer/tracker/model_path.h"

namespace avateer::tracker {
namespace {

constexpr std::string_view kSpecHelp = "expected default, dlib, dlib:PREDICTOR, pts:DIR, model:FILE or a model FILE";

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

}  // namespace

Result<LandmarkSpec> parse_landmark_spec(std::string_view spec) {
  LandmarkSpec s;
  if (spec.empty() || spec == "default") {
    const std::filesystem::path installed = default_face_model_path();
    std::error_code ec;
    if (!installed.empty() && std::filesystem::is_regular_file(installed, ec)) {
      s.kind = LandmarkSpec::Kind::kModel;
      s.path = installed;
      s.chosen_because = "using the trained model " + installed.string() + " (the default path; --model overrides it)";
    } else {
      s.kind = LandmarkSpec::Kind::kDlib;
      s.path = kDlibPredictorPath;
      s.chosen_because = "no trained model at " + (installed.empty() ? std::string("(no HOME)") : installed.string()) +
                         ": using the embedded default (dlib's 68 points)";
    }
    return s;
  }
  if (spec == "dlib" || starts_with(spec, "dlib:")) {
    s.kind = LandmarkSpec::Kind::kDlib;
    s.path = spec == "dlib" ? std::filesystem::path(kDlibPredictorPath) : std::filesystem::path(spec.substr(5));
  } else if (starts_with(spec, "pts:")) {
    s.kind = LandmarkSpec::Kind::kPts;
    s.path = spec.substr(4);
  } else {
    s.kind = LandmarkSpec::Kind::kModel;
    s.path = starts_with(spec, "model:") ? spec.substr(6) : spec;
  }
  if (s.path.empty())
    return Error(ErrorKind::kInvalid, "landmark source spec", "spec", "\"" + std::string(spec) + "\" names no file: " + std::string(kSpecHelp));
  return s;
}

Result<std::unique_ptr<LandmarkSource>> open_landmark_source(const LandmarkSpec& spec, const asm_core::SearchOptions& search) {
  switch (spec.kind) {
    case LandmarkSpec::Kind::kDlib: return dlib_landmark_source(spec.path);
    case LandmarkSpec::Kind::kPts: return pts_landmark_source(spec.path);
    case LandmarkSpec::Kind::kModel: break;
  }
  return asm_landmark_source(spec.path, search);
}

Result<std::unique_ptr<LandmarkSource>> open_landmark_source(std::string_view spec, const asm_core::SearchOptions& search) {
  auto s = parse_landmark_spec(spec);
  if (!s) return s.error();
  return open_landmark_source(*s, search);
}

}  // namespace avateer::tracker
