// validate(AsmModel): every rule of model_io.h's list, in that order, with the field named; and the
// JSON check of training_options_json (nlohmann::json's parser).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/asm_core/cascade.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/names.h"

namespace avateer::asm_core {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
std::string idx(std::size_t i) { return "[" + std::to_string(i) + "]"; }

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "", field, what); }

// A vector's first non-finite value, as a failed Status with field `f[i]`.
Status check_finite(const Eigen::VectorXd& v, const std::string& f) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return invalid(f + idx(static_cast<std::size_t>(i)), num(v[i]) + ", expected a finite value");
  }
  return Ok{};
}

// A matrix's first non-finite value, as a failed Status with field `f` saying "(r, c) is NaN".
template <class M>
Status check_finite_matrix(const M& m, const std::string& f) {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (!std::isfinite(m(r, c)))
        return invalid(f, "(" + std::to_string(r) + ", " + std::to_string(c) + ") is " + num(m(r, c)) + ", expected a finite value");
    }
  }
  return Ok{};
}

// ---- JSON syntax (RFC 8259, through nlohmann::json) -------------------------------------------

// "" when s is exactly one JSON value no deeper than kMaxTrainingOptionsDepth; else what is wrong.
std::string json_problem(const std::string& s) {
  // nlohmann stops at a NUL byte as if the text ended there: refuse it first.
  if (s.find('\0') != std::string::npos) return "a NUL byte at offset " + std::to_string(s.find('\0'));
  int deepest = 0;
  const auto depth = [&deepest](int d, nlohmann::json::parse_event_t e, const nlohmann::json&) {
    if (e == nlohmann::json::parse_event_t::object_start || e == nlohmann::json::parse_event_t::array_start) deepest = std::max(deepest, d + 1);
    return true;
  };
  try {
    const nlohmann::json parsed = nlohmann::json::parse(s, depth);
    (void)parsed;
  } catch (const nlohmann::json::exception& e) {
    return e.what();
  }
  if (deepest > kMaxTrainingOptionsDepth) return "nested deeper than " + std::to_string(kMaxTrainingOptionsDepth);
  return {};
}

// ---- The rules, part by part ----------------------------------------------------------------------

Status validate_shape(const ShapeModel& s) {
  const Eigen::Index n2 = s.mean.size();
  if (n2 < 4 || n2 % 2 != 0) return invalid("shape.mean", std::to_string(n2) + " values, expected 2N with N >= 2");
  if (n2 / 2 > kMaxLandmarks) {
    return Error(ErrorKind::kTooLarge, "", "shape.mean", std::to_string(n2 / 2) + " landmarks, the limit is " + std::to_string(kMaxLandmarks));
  }
  if (auto st = check_finite(s.mean, "shape.mean"); !st) return st;
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>> points(s.mean.data(), n2 / 2, 2);
  const Eigen::RowVector2d centroid = points.colwise().mean();
  if (centroid.norm() > kMeanShapeTolerance) {
    return invalid("shape.mean", "centroid (" + num(centroid.x()) + ", " + num(centroid.y()) + "), expected (0, 0): the mean shape is centred");
  }
  const double rms = std::sqrt(points.rowwise().squaredNorm().mean());
  if (std::abs(rms - 1) > kMeanShapeTolerance) return invalid("shape.mean", "RMS radius " + num(rms) + ", expected 1");

  const Eigen::Index m = s.eigenvalues.size();
  if (s.eigenvectors.rows() != n2 || s.eigenvectors.cols() != m) {
    return invalid("shape.eigenvectors", std::to_string(s.eigenvectors.rows()) + " x " + std::to_string(s.eigenvectors.cols()) +
                                             ", expected 2N x M = " + std::to_string(n2) + " x " + std::to_string(m) + " (M = eigenvalues.size())");
  }
  if (m > n2) return invalid("shape.eigenvalues", std::to_string(m) + " modes, expected at most 2N = " + std::to_string(n2));
  if (auto st = check_finite_matrix(s.eigenvectors, "shape.eigenvectors"); !st) return st;
  for (Eigen::Index k = 0; k < m; ++k) {
    const double v = s.eigenvalues[k];
    const std::string f = "shape.eigenvalues" + idx(static_cast<std::size_t>(k));
    if (!std::isfinite(v) || v <= 0) return invalid(f, num(v) + ", expected a finite value > 0");
    if (k > 0 && v > s.eigenvalues[k - 1])
      return invalid(f, num(v) + " is larger than the previous " + num(s.eigenvalues[k - 1]) + ", expected descending");
  }
  if (m > 0) {
    const Eigen::MatrixXd gram = s.eigenvectors.transpose() * s.eigenvectors;
    for (Eigen::Index c = 0; c < m; ++c) {
      for (Eigen::Index r = 0; r < m; ++r) {
        const double expected = r == c ? 1.0 : 0.0;
        if (std::abs(gram(r, c) - expected) > kOrthonormalTolerance) {
          return invalid("shape.eigenvectors", "columns " + std::to_string(r) + " and " + std::to_string(c) + " have dot product " + num(gram(r, c)) +
                                                   ", expected " + num(expected) + " (orthonormal columns)");
        }
      }
    }
  }
  if (!std::isfinite(s.clamp_sigmas) || s.clamp_sigmas <= 0)
    return invalid("shape.clamp_sigmas", num(s.clamp_sigmas) + ", expected a finite value > 0");
  return Ok{};
}

Status validate_profile(const ProfileModel& p, const std::string& f) {
  const Eigen::Index d = p.mean.size();
  if (d < 1 || d > kMaxDescriptorSize)
    return invalid(f + ".mean", std::to_string(d) + " values, expected D in 1.." + std::to_string(kMaxDescriptorSize));
  if (auto st = check_finite(p.mean, f + ".mean"); !st) return st;
  const std::string fc = f + ".inv_covariance";
  if (p.inv_covariance.rows() != d || p.inv_covariance.cols() != d) {
    return invalid(fc, std::to_string(p.inv_covariance.rows()) + " x " + std::to_string(p.inv_covariance.cols()) +
                           ", expected D x D = " + std::to_string(d) + " x " + std::to_string(d) + " (D = mean.size())");
  }
  if (auto st = check_finite_matrix(p.inv_covariance, fc); !st) return st;
  for (Eigen::Index c = 0; c < d; ++c) {
    for (Eigen::Index r = c + 1; r < d; ++r) {
      if (p.inv_covariance(r, c) != p.inv_covariance(c, r)) {
        return invalid(fc, "(" + std::to_string(r) + ", " + std::to_string(c) + ") = " + num(p.inv_covariance(r, c)) + " but (" + std::to_string(c) +
                               ", " + std::to_string(r) + ") = " + num(p.inv_covariance(c, r)) + ", expected an exactly symmetric matrix");
      }
    }
    if (p.inv_covariance(c, c) <= 0) {
      return invalid(fc, "diagonal (" + std::to_string(c) + ", " + std::to_string(c) + ") = " + num(p.inv_covariance(c, c)) +
                             ", expected > 0 (positive definite)");
    }
  }
  return Ok{};
}

Status validate_level(const ProfileLevel& level, std::size_t n, const std::string& f) {
  if (level.half_length < 1 || level.half_length > kMaxProfileHalfLength) {
    return invalid(f + ".half_length", std::to_string(level.half_length) + ", expected 1.." + std::to_string(kMaxProfileHalfLength));
  }
  if (level.search_half_range < 1 || level.search_half_range > kMaxSearchHalfRange) {
    return invalid(f + ".search_half_range", std::to_string(level.search_half_range) + ", expected 1.." + std::to_string(kMaxSearchHalfRange));
  }
  if (level.patch_half_size < 1 || level.patch_half_size > kMaxProfileHalfLength) {
    return invalid(f + ".patch_half_size", std::to_string(level.patch_half_size) + ", expected 1.." + std::to_string(kMaxProfileHalfLength));
  }
  if (level.patch_search_half_range < 1 || level.patch_search_half_range > kMaxSearchHalfRange) {
    return invalid(f + ".patch_search_half_range",
                   std::to_string(level.patch_search_half_range) + ", expected 1.." + std::to_string(kMaxSearchHalfRange));
  }
  if (!std::isfinite(level.train_cost_mean) || level.train_cost_mean < 0) {
    return invalid(f + ".train_cost_mean", num(level.train_cost_mean) + ", expected a finite value >= 0 (0: unknown)");
  }
  if (level.kinds.size() != n) return invalid(f + ".kinds", std::to_string(level.kinds.size()) + " entries, expected N = " + std::to_string(n));
  if (level.profiles.size() != n)
    return invalid(f + ".profiles", std::to_string(level.profiles.size()) + " entries, expected N = " + std::to_string(n));
  const Eigen::Index k = level.half_length;
  Eigen::Index d_of_kind[3] = {0, 0, 0};  // by ProfileKind value; 0: none seen yet
  std::size_t first_of_kind[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const auto kind = static_cast<int>(level.kinds[i]);
    if (kind != static_cast<int>(ProfileKind::kNormal1d) && kind != static_cast<int>(ProfileKind::kPatch2d)) {
      return invalid(f + ".kinds" + idx(i), "value " + std::to_string(kind) + ", expected 1 (kNormal1d) or 2 (kPatch2d)");
    }
    const std::string fp = f + ".profiles" + idx(i);
    if (auto s = validate_profile(level.profiles[i], fp); !s) return s;
    const Eigen::Index d = level.profiles[i].mean.size();
    if (level.kinds[i] == ProfileKind::kNormal1d && d != 2 * k + 1 && d != 2 * k) {
      return invalid(fp + ".mean", std::to_string(d) + " values, expected 2k+1 = " + std::to_string(2 * k + 1) + " or 2k = " + std::to_string(2 * k) +
                                       " for a kNormal1d profile of half_length k = " + std::to_string(k));
    }
    if (d_of_kind[kind] == 0) {
      d_of_kind[kind] = d;
      first_of_kind[kind] = i;
    } else if (d != d_of_kind[kind]) {
      return invalid(fp + ".mean", std::to_string(d) + " values, but profiles[" + std::to_string(first_of_kind[kind]) + "] of the same kind has " +
                                       std::to_string(d_of_kind[kind]) + ": one descriptor size per kind and level");
    }
  }
  return Ok{};
}

Status validate_landmarks(const LandmarkInfo& lm, std::size_t n) {
  const auto in_range = [n](int v) { return v >= 0 && static_cast<std::size_t>(v) < n; };
  const std::string range = ", expected 0.." + std::to_string(n - 1);
  if (lm.mirror.size() != n) return invalid("landmarks.mirror", std::to_string(lm.mirror.size()) + " entries, expected N = " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const int m = lm.mirror[i];
    if (!in_range(m)) return invalid("landmarks.mirror" + idx(i), std::to_string(m) + range);
    if (lm.mirror[static_cast<std::size_t>(m)] != static_cast<int>(i)) {
      return invalid("landmarks.mirror" + idx(i), std::to_string(m) + ", but mirror[" + std::to_string(m) +
                                                      "] = " + std::to_string(lm.mirror[static_cast<std::size_t>(m)]) + ", expected " +
                                                      std::to_string(i) + " (mirror[mirror[i]] == i)");
    }
  }
  if (lm.neighbours.size() != n)
    return invalid("landmarks.neighbours", std::to_string(lm.neighbours.size()) + " entries, expected N = " + std::to_string(n));
  if (lm.model_normals.rows() != static_cast<Eigen::Index>(n)) {
    return invalid("landmarks.model_normals", std::to_string(lm.model_normals.rows()) + " x 2, expected N x 2 = " + std::to_string(n) + " x 2");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto [prev, next] = lm.neighbours[i];
    const std::string fn = "landmarks.neighbours" + idx(i);
    const bool none = prev == -1 && next == -1;
    if (!none) {
      if (!in_range(prev)) return invalid(fn + "[0]", std::to_string(prev) + range + ", or -1 with [1] for no contour");
      if (!in_range(next)) return invalid(fn + "[1]", std::to_string(next) + range + ", or -1 with [0] for no contour");
      if (prev == next) return invalid(fn, "both " + std::to_string(prev) + ", expected two different landmarks (the tangent is their difference)");
    }
    const Eigen::Vector2d normal = lm.model_normals.row(static_cast<Eigen::Index>(i)).transpose();
    const std::string fm = "landmarks.model_normals" + idx(i);
    if (!normal.allFinite()) return invalid(fm, "(" + num(normal.x()) + ", " + num(normal.y()) + "), expected finite values");
    if (none && std::abs(normal.norm() - 1) > kUnitNormalTolerance) {
      return invalid(fm, "length " + num(normal.norm()) + ", expected a unit normal (the landmark has no contour neighbours)");
    }
    if (!none && !normal.isZero(0)) {
      return invalid(fm, "(" + num(normal.x()) + ", " + num(normal.y()) + "), expected (0, 0) (the normal comes from the contour neighbours)");
    }
  }
  if (lm.weights.size() != static_cast<Eigen::Index>(n)) {
    return invalid("landmarks.weights", std::to_string(lm.weights.size()) + " values, expected N = " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double w = lm.weights[static_cast<Eigen::Index>(i)];
    if (!std::isfinite(w) || w <= 0) return invalid("landmarks.weights" + idx(i), num(w) + ", expected a finite value > 0");
  }
  return Ok{};
}

Status validate_rest(const AsmModel& model, std::size_t n) {
  const BoxPlacement& b = model.box;
  if (b.detector.empty() || b.detector.size() > kMaxDetectorNameBytes) {
    return invalid("box.detector", std::to_string(b.detector.size()) + " bytes, expected 1.." + std::to_string(kMaxDetectorNameBytes));
  }
  for (const char c : b.detector) {
    if (c < 0x20 || c > 0x7E) return invalid("box.detector", "byte " + std::to_string(static_cast<unsigned char>(c)) + ", expected printable ASCII");
  }
  if (!std::isfinite(b.dx)) return invalid("box.dx", num(b.dx) + ", expected a finite value");
  if (!std::isfinite(b.dy)) return invalid("box.dy", num(b.dy) + ", expected a finite value");
  if (!std::isfinite(b.scale) || b.scale <= 0) return invalid("box.scale", num(b.scale) + ", expected a finite value > 0");

  if (model.template_link) {
    if (!schema::is_valid_id(model.template_link->id)) {
      return invalid("template_link.id",
                     "\"" + model.template_link->id + "\" is not a valid id (1-64 of [A-Za-z0-9_.-], not starting with '.' or '-')");
    }
    if (!schema::is_sha256_hex(model.template_link->manifest_sha256)) {
      return invalid("template_link.manifest_sha256",
                     "expected 64 lower-case hex digits, found " + std::to_string(model.template_link->manifest_sha256.size()) + " bytes");
    }
  }

  if (!model.ibug68.empty()) {
    if (model.ibug68.size() != 68) return invalid("ibug68", std::to_string(model.ibug68.size()) + " entries, expected 0 or 68");
    std::vector<int> owner(n, -1);
    for (std::size_t k = 0; k < 68; ++k) {
      const int v = model.ibug68[k];
      if (v < 0 || static_cast<std::size_t>(v) >= n) return invalid("ibug68" + idx(k), std::to_string(v) + ", expected 0.." + std::to_string(n - 1));
      if (owner[static_cast<std::size_t>(v)] >= 0) {
        return invalid("ibug68" + idx(k), std::to_string(v) + " is also ibug68[" + std::to_string(owner[static_cast<std::size_t>(v)]) +
                                              "], expected 68 different landmarks");
      }
      owner[static_cast<std::size_t>(v)] = static_cast<int>(k);
    }
  }

  const std::string& json = model.training_options_json;
  if (json.size() > kMaxTrainingOptionsBytes) {
    return Error(ErrorKind::kTooLarge, "", "training_options_json",
                 std::to_string(json.size()) + " bytes, the limit is " + std::to_string(kMaxTrainingOptionsBytes));
  }
  if (!json.empty()) {
    if (auto e = json_problem(json); !e.empty()) return invalid("training_options_json", "not JSON: " + e);
  }
  return Ok{};
}

Status validate_cascade(const AsmModel& model, std::size_t n) {
  const RegressionCascade& c = *model.cascade;
  if (c.feature_landmarks.empty() || c.feature_landmarks.size() > n) {
    return invalid("cascade.feature_landmarks", std::to_string(c.feature_landmarks.size()) + " entries, expected 1..N = " + std::to_string(n));
  }
  std::vector<bool> seen(n, false);
  for (std::size_t k = 0; k < c.feature_landmarks.size(); ++k) {
    const int v = c.feature_landmarks[k];
    if (v < 0 || static_cast<std::size_t>(v) >= n)
      return invalid("cascade.feature_landmarks" + idx(k), std::to_string(v) + ", expected 0.." + std::to_string(n - 1));
    if (seen[static_cast<std::size_t>(v)]) return invalid("cascade.feature_landmarks" + idx(k), std::to_string(v) + " appears twice");
    seen[static_cast<std::size_t>(v)] = true;
  }
  if (c.hat.cells < 1 || c.hat.cells > kMaxHatCells)
    return invalid("cascade.hat.cells", std::to_string(c.hat.cells) + ", expected 1.." + std::to_string(kMaxHatCells));
  if (c.hat.bins < 2 || c.hat.bins > kMaxHatBins)
    return invalid("cascade.hat.bins", std::to_string(c.hat.bins) + ", expected 2.." + std::to_string(kMaxHatBins));
  if (c.stages.empty() || c.stages.size() > kMaxCascadeStages) {
    return invalid("cascade.stages", std::to_string(c.stages.size()) + " stages, expected 1.." + std::to_string(kMaxCascadeStages));
  }
  const auto rows = static_cast<Eigen::Index>(c.feature_landmarks.size()) * c.hat.size() + 1;
  if (static_cast<std::size_t>(rows) > kMaxRegressorRows) {
    return Error(ErrorKind::kTooLarge, "", "cascade.feature_landmarks",
                 std::to_string(rows) + " regressor rows, the limit is " + std::to_string(kMaxRegressorRows));
  }
  const Eigen::Index cols = update_count(model.shape);
  for (std::size_t k = 0; k < c.stages.size(); ++k) {
    const CascadeStage& st = c.stages[k];
    const std::string f = "cascade.stages" + idx(k);
    if (!std::isfinite(st.frame_radius) || st.frame_radius <= 0 || st.frame_radius > kMaxFrameRadius) {
      return invalid(f + ".frame_radius", num(st.frame_radius) + ", expected a value in (0, " + num(kMaxFrameRadius) + "] pixels");
    }
    if (!std::isfinite(st.patch_half) || st.patch_half <= 0 || st.patch_half > kMaxPatchHalf) {
      return invalid(f + ".patch_half", num(st.patch_half) + ", expected a value in (0, " + num(kMaxPatchHalf) + "] mean radii");
    }
    if (frame_half_side(model.shape, st) > kMaxFrameHalfSide) {
      return Error(
          ErrorKind::kTooLarge, "", f + ".frame_radius",
          "a canvas of half side " + std::to_string(frame_half_side(model.shape, st)) + " pixels, the limit is " + std::to_string(kMaxFrameHalfSide));
    }
    if (st.regressor.rows() != rows || st.regressor.cols() != cols) {
      return invalid(f + ".regressor", std::to_string(st.regressor.rows()) + " x " + std::to_string(st.regressor.cols()) +
                                           ", expected (K D + 1) x (4 + M) = " + std::to_string(rows) + " x " + std::to_string(cols));
    }
    if (!st.regressor.allFinite()) return invalid(f + ".regressor", "non-finite values");
  }
  if (c.quality_weights.size() != 0 && c.quality_weights.size() != rows) {
    return invalid("cascade.quality_weights", std::to_string(c.quality_weights.size()) + " values, expected 0 or K D + 1 = " + std::to_string(rows));
  }
  if (!c.quality_weights.allFinite()) return invalid("cascade.quality_weights", "non-finite values");
  if (!std::isfinite(c.quality_threshold)) return invalid("cascade.quality_threshold", num(c.quality_threshold) + ", expected a finite value");
  return Ok{};
}

}  // namespace

Status validate(const AsmModel& model) {
  if (auto s = validate_shape(model.shape); !s) return s;
  const auto n = static_cast<std::size_t>(model.shape.mean.size() / 2);
  if ((model.levels.empty() && !model.cascade) || model.levels.size() > static_cast<std::size_t>(kMaxLevels)) {
    return invalid("levels", std::to_string(model.levels.size()) + " levels, expected 1.." + std::to_string(kMaxLevels) +
                                 (model.cascade ? "" : " (0 only with a cascade)"));
  }
  if (!std::isfinite(model.face_radius) || model.face_radius <= 0) {
    return invalid("face_radius", num(model.face_radius) + ", expected a finite value > 0 (level-0 pixels)");
  }
  for (std::size_t l = 0; l < model.levels.size(); ++l) {
    if (auto s = validate_level(model.levels[l], n, "levels" + idx(l)); !s) return s;
  }
  if (auto s = validate_landmarks(model.landmarks, n); !s) return s;
  if (model.cascade) {
    if (auto s = validate_cascade(model, n); !s) return s;
  }
  return validate_rest(model, n);
}

}  // namespace avateer::asm_core
