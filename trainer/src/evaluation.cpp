// NME, the summary over faces, and its JSON form. The CED plot is in evaluation_plot.cpp, the
// cross-validation loop in evaluation_cv.cpp.
#include "avateer/trainer/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "avateer/data_schema/files.h"

namespace avateer::trainer {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "face_error", field, what); }

std::string size_text(const Eigen::MatrixX2d& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); }

std::string fixed2(double v) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

nlohmann::ordered_json number_or_null(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

}  // namespace

Result<FaceError> face_error(const Eigen::MatrixX2d& shape, const Eigen::MatrixX2d& truth) {
  if (shape.rows() != kIbug68Points) return invalid("shape", "expected 68 x 2 points, found " + size_text(shape));
  if (truth.rows() != kIbug68Points) return invalid("truth", "expected 68 x 2 points, found " + size_text(truth));
  if (!shape.allFinite()) return invalid("shape", "a coordinate is not finite");
  if (!truth.allFinite()) return invalid("truth", "a coordinate is not finite");
  const double iod = (truth.row(kOuterEyeCornerA) - truth.row(kOuterEyeCornerB)).norm();
  if (!(iod >= 1e-9)) {
    return invalid("truth", "the outer eye corners 36 and 45 coincide (inter-ocular distance " + std::to_string(iod) + ")");
  }
  const Eigen::VectorXd d = (shape - truth).rowwise().norm();
  FaceError e;
  e.nme = 100.0 * d.mean() / iod;
  for (int r = 0; r < kIbug68RegionCount; ++r) {
    const LandmarkRegion& g = kIbug68Regions[static_cast<std::size_t>(r)];
    e.region_nme[static_cast<std::size_t>(r)] = 100.0 * d.segment(g.first, g.last - g.first + 1).mean() / iod;
  }
  return e;
}

EvaluationSummary summarize(const std::vector<FaceOutcome>& faces) {
  EvaluationSummary s;
  s.n = static_cast<int>(faces.size());
  std::vector<double> nme;
  std::array<double, kIbug68RegionCount> region_sum{};
  int fail_a = 0, fail_b = 0;
  double area = 0;
  for (const FaceOutcome& f : faces) {
    if (!f) {
      ++fail_a;
      ++fail_b;
      continue;
    }
    nme.push_back(f->nme);
    fail_a += f->nme > kFailThresholdA;
    fail_b += f->nme > kFailThresholdB;
    area += std::max(0.0, kAucLimit - f->nme) / kAucLimit;
    for (std::size_t r = 0; r < region_sum.size(); ++r) region_sum[r] += f->region_nme[r];
  }
  s.found = static_cast<int>(nme.size());
  if (s.n > 0) {
    s.fail8 = 100.0 * fail_a / s.n;
    s.fail10 = 100.0 * fail_b / s.n;
    s.auc8 = 100.0 * area / s.n;
  }
  if (nme.empty()) {
    s.mean_nme = s.median_nme = kNaN;
    s.regions.fill(kNaN);
    return s;
  }
  double sum = 0;
  for (double v : nme) sum += v;
  s.mean_nme = sum / static_cast<double>(nme.size());
  std::sort(nme.begin(), nme.end());
  const std::size_t m = nme.size() / 2;
  s.median_nme = nme.size() % 2 == 1 ? nme[m] : 0.5 * (nme[m - 1] + nme[m]);
  for (std::size_t r = 0; r < region_sum.size(); ++r) s.regions[r] = region_sum[r] / static_cast<double>(nme.size());
  return s;
}

std::string EvaluationSummary::report() const {
  std::string out = "n " + std::to_string(n) + ", found " + std::to_string(found) + ", NME mean " + fixed2(mean_nme) + " median " +
                    fixed2(median_nme) + ", fail8 " + fixed2(fail8) + " fail10 " + fixed2(fail10) + ", AUC8 " + fixed2(auc8) + " (%);";
  for (std::size_t r = 0; r < regions.size(); ++r) {
    out += " " + std::string(kIbug68Regions[r].name) + " " + fixed2(regions[r]);
  }
  return out;
}

std::string format_summary_json(const EvaluationSummary& s) {
  nlohmann::ordered_json j;
  j["n"] = s.n;
  j["found"] = s.found;
  j["mean_nme"] = number_or_null(s.mean_nme);
  j["median_nme"] = number_or_null(s.median_nme);
  j["fail8"] = number_or_null(s.fail8);
  j["fail10"] = number_or_null(s.fail10);
  j["auc8"] = number_or_null(s.auc8);
  nlohmann::ordered_json g = nlohmann::ordered_json::object();
  for (std::size_t r = 0; r < s.regions.size(); ++r) g[std::string(kIbug68Regions[r].name)] = number_or_null(s.regions[r]);
  j["groups"] = g;
  return j.dump(2) + "\n";
}

Status write_summary_json(const std::filesystem::path& path, const EvaluationSummary& s) {
  return schema::write_file_atomic(path, format_summary_json(s));
}

CedCurve ced_curve(std::string name, const std::vector<FaceOutcome>& faces) {
  CedCurve c;
  c.name = std::move(name);
  c.nme.reserve(faces.size());
  for (const FaceOutcome& f : faces) c.nme.push_back(f ? std::optional<double>(f->nme) : std::nullopt);
  return c;
}

double ced_at(const CedCurve& curve, double nme_percent) {
  if (curve.nme.empty()) return 0;
  int below = 0;
  for (const auto& v : curve.nme) below += v && *v <= nme_percent;
  return static_cast<double>(below) / static_cast<double>(curve.nme.size());
}

}  // namespace avateer::trainer
