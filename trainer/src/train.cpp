// The training pipeline: flips, shape model, profiles, box placement (train.h).
#include "avateer/trainer/train.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include "avateer/asm_core/profile.h"
#include "avateer/trainer/flip.h"

namespace avateer::trainer {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "train", field, what); }

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

Status validate(const TrainOptions& o, int n) {
  if (o.levels < 1 || o.levels > 8) return invalid("options.levels", "expected 1..8, found " + std::to_string(o.levels));
  if (!o.level_settings.empty() && static_cast<int>(o.level_settings.size()) != o.levels) {
    return invalid("options.level_settings",
                   "expected " + std::to_string(o.levels) + " entries (or none), found " + std::to_string(o.level_settings.size()));
  }
  if (!(o.face_radius >= 8 && o.face_radius <= 1024)) return invalid("options.face_radius", "expected 8..1024 pixels, found " + num(o.face_radius));
  if (!(o.variance_share > 0 && o.variance_share <= 1))
    return invalid("options.variance_share", "expected 0 < share <= 1, found " + num(o.variance_share));
  if (o.max_modes < 0) return invalid("options.max_modes", "expected >= 0");
  if (!(o.clamp_sigmas > 0)) return invalid("options.clamp_sigmas", "expected > 0, found " + num(o.clamp_sigmas));
  if (o.max_profile_samples < 0) return invalid("options.max_profile_samples", "expected >= 0");
  if (!o.patch_landmarks.empty() && static_cast<int>(o.patch_landmarks.size()) != n) {
    return invalid("options.patch_landmarks",
                   "expected " + std::to_string(n) + " entries (or none), found " + std::to_string(o.patch_landmarks.size()));
  }
  if (o.shrinkage > 1) return invalid("options.shrinkage", "expected <= 1 (< 0: automatic), found " + num(o.shrinkage));
  if (!(o.ridge >= 0)) return invalid("options.ridge", "expected >= 0, found " + num(o.ridge));
  const asm_core::LandmarkInfo& li = o.landmarks;
  if (li.mirror.empty()) {
    if (n != 68)
      return invalid("options.landmarks", "no landmark table given, and the iBUG 68 default needs 68 landmarks, found " + std::to_string(n));
  } else {
    if (Status s = check_mirror(li.mirror, n); !s) return s.error().with_source("train: options.landmarks");
    if (static_cast<int>(li.neighbours.size()) != n || li.model_normals.rows() != n) {
      return invalid("options.landmarks", "neighbours and model_normals need " + std::to_string(n) + " entries");
    }
    for (int i = 0; i < n; ++i) {
      const auto nb = li.neighbours[static_cast<std::size_t>(i)];
      if (nb[0] >= n || nb[1] >= n || (nb[0] < 0) != (nb[1] < 0)) {
        return invalid("options.landmarks.neighbours[" + std::to_string(i) + "]", "expected (-1, -1) or two indices in 0.." + std::to_string(n - 1));
      }
    }
    if (li.weights.size() != 0 && (li.weights.size() != n || !(li.weights.array() > 0).all())) {
      return invalid("options.landmarks.weights", "expected " + std::to_string(n) + " values > 0 (or none)");
    }
  }
  if (o.search == SearchKind::kCascade) {
    if (Status s = validate(o.cascade, n); !s) return s.error().with_source("train");
  }
  if (!o.ibug68.empty()) {
    if (o.ibug68.size() != 68) return invalid("options.ibug68", "expected 68 entries (or none), found " + std::to_string(o.ibug68.size()));
    for (int v : o.ibug68) {
      if (v < 0 || v >= n) return invalid("options.ibug68", "index " + std::to_string(v) + " outside 0.." + std::to_string(n - 1));
    }
  }
  return Ok{};
}

std::string to_json(const TrainOptions& o) {
  std::ostringstream j;
  j << "{\"levels\":" << o.levels << ",\"level_settings\":[";
  for (std::size_t l = 0; l < o.level_settings.size(); ++l) {
    const LevelSettings& s = o.level_settings[l];
    j << (l ? "," : "") << "{\"half_length\":" << s.half_length << ",\"search_half_range\":" << s.search_half_range
      << ",\"patch_half_size\":" << s.patch_half_size << ",\"patch_search_half_range\":" << s.patch_search_half_range << "}";
  }
  int patches = 0;
  for (bool b : o.patch_landmarks) patches += b ? 1 : 0;
  j << "],\"face_radius\":" << num(o.face_radius) << ",\"variance_share\":" << num(o.variance_share) << ",\"max_modes\":" << o.max_modes
    << ",\"clamp_sigmas\":" << num(o.clamp_sigmas) << ",\"flip\":" << (o.flip ? "true" : "false") << ",\"seed\":" << o.seed
    << ",\"max_profile_samples\":" << o.max_profile_samples << ",\"patch_landmarks\":" << patches << ",\"patch_max_level\":" << o.patch_max_level
    << ",\"shrinkage\":" << num(o.shrinkage) << ",\"ridge\":" << num(o.ridge) << ",\"detector_cascade\":" << json_string(o.detector_cascade)
    << ",\"search\":" << (o.search == SearchKind::kCascade ? "\"cascade\"" : "\"profiles\"");
  if (o.search == SearchKind::kCascade) {
    const CascadeTrainOptions& c = o.cascade;
    j << ",\"cascade\":{\"stages\":[";
    for (std::size_t k = 0; k < c.stages.size(); ++k) {
      j << (k ? "," : "") << "{\"frame_radius\":" << num(c.stages[k].frame_radius) << ",\"patch_half\":" << num(c.stages[k].patch_half) << "}";
    }
    j << "],\"cells\":" << c.hat.cells << ",\"bins\":" << c.hat.bins << ",\"starts\":" << c.starts << ",\"ridge\":" << num(c.ridge)
      << ",\"feature_landmarks\":" << c.feature_landmarks.size() << ",\"start_shift\":" << num(c.start_shift)
      << ",\"start_log_scale\":" << num(c.start_log_scale) << ",\"start_rotation_deg\":" << num(c.start_rotation_deg)
      << ",\"tracking_share\":" << num(c.tracking_share) << ",\"quality\":" << (c.quality ? "true" : "false") << ",\"seed\":" << c.seed << "}";
  }
  j << "}";
  return j.str();
}

Result<asm_core::AsmModel> train(const std::vector<TrainingSample>& samples, const TrainOptions& options, const Progress& progress) {
  if (samples.size() < 2) return invalid("samples", "needs at least 2 samples, found " + std::to_string(samples.size()));
  const Eigen::Index n = samples[0].shape.rows();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::string f = "samples[" + std::to_string(k) + "]";
    if (samples[k].shape.rows() != n || !samples[k].shape.allFinite()) {
      return invalid(f + ".shape",
                     "expected " + std::to_string(n) + " finite points (as samples[0]), found " + std::to_string(samples[k].shape.rows()));
    }
    if (samples[k].image.empty() || samples[k].image.depth() != CV_8U) return invalid(f + ".image", "expected a non-empty 8-bit image");
  }
  if (Status s = validate(options, static_cast<int>(n)); !s) return s.error();
  asm_core::LandmarkInfo info = options.landmarks.mirror.empty() ? asm_core::ibug68_landmark_info() : options.landmarks;
  if (info.weights.size() == 0) info.weights = Eigen::VectorXd::Ones(n);

  // 1. Flips.
  std::vector<TrainingSample> all = samples;
  if (options.flip) {
    for (const TrainingSample& s : samples) {
      Result<TrainingSample> f = flip_sample(s, info.mirror);
      if (!f) return f.error();
      all.push_back(std::move(f).value());
    }
  }
  const bool detect = !options.detector_cascade.empty();
  const bool cascade = options.search == SearchKind::kCascade;
  const int profile_count = cascade                           ? 0
                            : options.max_profile_samples > 0 ? std::min(options.max_profile_samples, static_cast<int>(all.size()))
                                                              : static_cast<int>(all.size());
  const int total = (detect ? static_cast<int>(samples.size()) : 0) + profile_count;

  // 2. Shape model.
  std::vector<Eigen::MatrixX2d> shapes;
  shapes.reserve(all.size());
  for (const TrainingSample& s : all) shapes.push_back(s.shape);
  ShapeModelOptions so;
  so.variance_share = options.variance_share;
  so.max_modes = options.max_modes;
  so.clamp_sigmas = options.clamp_sigmas;
  Result<asm_core::ShapeModel> shape = train_shape_model(shapes, info.weights, so);
  if (!shape) return shape.error().with_source("train");

  // 4. Box placement (on the originals), run before the profiles so progress only rises.
  Progress box_progress;
  if (progress) box_progress = [&](int done, int) { progress(done, total); };
  Result<PlacementResult> placement = learn_box_placement(samples, options.detector_cascade, options.detect, options.flip, box_progress);
  if (!placement) return placement.error();

  asm_core::AsmModel m;
  m.shape = std::move(shape).value();
  m.landmarks = std::move(info);
  m.box = placement->placement;
  m.face_radius = options.face_radius;
  if (!options.ibug68.empty()) {
    m.ibug68 = options.ibug68;
  } else if (n == 68) {
    m.ibug68.resize(68);
    std::iota(m.ibug68.begin(), m.ibug68.end(), 0);
  }
  m.template_link = options.template_link;
  m.training_options_json = to_json(options);
  if (cascade) {
    // 3. The regression cascade, from starts around each face's detector box (the flips' boxes
    // mirrored with their images).
    std::vector<std::optional<asm_core::FaceBox>> boxes = placement->boxes;
    boxes.resize(samples.size());
    if (options.flip) {
      for (std::size_t k = 0; k < samples.size(); ++k) {
        std::optional<asm_core::FaceBox> b = boxes[k];
        if (b) b->x = samples[k].image.cols - 1 - b->x - b->width;
        boxes.push_back(b);
      }
    }
    const int offset = detect ? static_cast<int>(samples.size()) : 0;
    Progress cascade_progress;
    if (progress) cascade_progress = [&](int done, int all_units) { progress(offset + done, offset + all_units); };
    Result<asm_core::RegressionCascade> c = train_cascade(all, boxes, m, options.cascade, cascade_progress);
    if (!c) return c.error().with_source("train");
    m.cascade = std::move(c).value();
    return m;
  }

  // 3. Profiles.
  ProfileTrainingOptions po;
  po.levels = options.level_settings.empty() ? std::vector<LevelSettings>(static_cast<std::size_t>(options.levels)) : options.level_settings;
  po.shrinkage = options.shrinkage;
  po.ridge = options.ridge;
  if (!options.patch_landmarks.empty()) {
    po.kinds.assign(po.levels.size(), std::vector<asm_core::ProfileKind>(static_cast<std::size_t>(n), asm_core::ProfileKind::kNormal1d));
    for (std::size_t l = 0; l < po.levels.size() && static_cast<int>(l) <= options.patch_max_level; ++l) {
      for (Eigen::Index i = 0; i < n; ++i) {
        if (options.patch_landmarks[static_cast<std::size_t>(i)]) po.kinds[l][static_cast<std::size_t>(i)] = asm_core::ProfileKind::kPatch2d;
      }
    }
  }
  std::vector<TrainingSample> subset;
  const std::vector<TrainingSample>* profile_samples = &all;
  if (options.max_profile_samples > 0 && static_cast<std::size_t>(options.max_profile_samples) < all.size()) {
    std::vector<std::size_t> idx(all.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::mt19937_64 rng(options.seed);
    for (std::size_t i = idx.size() - 1; i > 0; --i) std::swap(idx[i], idx[rng() % (i + 1)]);  // Fisher-Yates, portable
    idx.resize(static_cast<std::size_t>(options.max_profile_samples));
    std::sort(idx.begin(), idx.end());
    for (std::size_t i : idx) subset.push_back(all[i]);
    profile_samples = &subset;
  }
  const int offset = detect ? static_cast<int>(samples.size()) : 0;
  const int profile_total = static_cast<int>(profile_samples->size());
  Progress profile_progress;
  if (progress) {
    profile_progress = [&](int done, int) { progress(offset + done, offset + profile_total); };
  }
  Result<std::vector<asm_core::ProfileLevel>> levels =
      train_profiles(*profile_samples, m.landmarks, m.shape, options.face_radius, po, profile_progress);
  if (!levels) return levels.error().with_source("train");
  m.levels = std::move(levels).value();
  return m;
}

}  // namespace avateer::trainer
