// Test models for the ASM model file tests: random valid models (deterministic on every compiler:
// std::mt19937_64 with our own mapping to doubles), and the blocks of data-schema/docs/asm-model.md
// written here independently of the encoder, without validation, so tests can build files with
// bad blocks.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "avateer/asm_core/cascade.h"
#include "avateer/asm_core/model.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/model_container.h"

namespace avateer::asm_core::fixtures {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(g_() % n); }
  // A permutation of 0..n-1 (Fisher-Yates; std::shuffle's algorithm differs between libraries).
  std::vector<int> permutation(int n) {
    std::vector<int> p(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)] = i;
    for (std::size_t i = p.size(); i > 1; --i) std::swap(p[i - 1], p[below(i)]);
    return p;
  }

 private:
  std::mt19937_64 g_;
};

struct ModelSpec {
  int landmarks = 68;
  int modes = 10;
  int levels = 3;
  bool dense = false;    // sets template_link
  bool patches = true;   // every third landmark kPatch2d; else all kNormal1d
  bool cascade = false;  // adds a 2-stage regression cascade (version 2) reading 3 landmarks
  std::uint64_t seed = 1;
};

// A random model that passes validate(): mixed kNormal1d (every landmark but each third) and
// kPatch2d landmarks (each third, which also has no contour neighbours), 1D profiles of 2k+1 values on even levels and 2k on odd ones, 2D
// descriptors of 2 (2h+1)^2 values.
inline AsmModel make_model(const ModelSpec& spec) {
  Rng rng(spec.seed);
  const int n = spec.landmarks;
  AsmModel m;
  Eigen::MatrixX2d points(n, 2);
  for (int i = 0; i < n; ++i) points.row(i) << rng.uniform(-1, 1), rng.uniform(-1, 1);
  points.rowwise() -= points.colwise().mean();
  points /= std::sqrt(points.rowwise().squaredNorm().mean());
  m.shape.mean.resize(2 * n);
  for (int i = 0; i < n; ++i) m.shape.mean.segment<2>(2 * i) = points.row(i).transpose();

  // Orthonormal modes: Givens rotations on disjoint pairs of coordinates.
  const std::vector<int> perm = rng.permutation(2 * n);
  m.shape.eigenvectors = Eigen::MatrixXd::Zero(2 * n, spec.modes);
  m.shape.eigenvalues.resize(spec.modes);
  double t = 0;  // the angle of the current pair
  for (int k = 0; k < spec.modes; ++k) {
    const int a = perm[static_cast<std::size_t>(k / 2 * 2)], b = perm[static_cast<std::size_t>(k / 2 * 2 + 1)];
    if (k % 2 == 0) t = rng.uniform(0, 6.283185307179586);
    m.shape.eigenvectors(a, k) = k % 2 == 0 ? std::cos(t) : -std::sin(t);
    m.shape.eigenvectors(b, k) = k % 2 == 0 ? std::sin(t) : std::cos(t);
    m.shape.eigenvalues[k] = 0.5 / (k + 1);
  }
  m.shape.clamp_sigmas = 2.5;
  m.face_radius = rng.uniform(40, 80);

  for (int l = 0; l < spec.levels; ++l) {
    ProfileLevel level;
    level.half_length = 3 + l;
    level.search_half_range = 2 + l;
    level.patch_half_size = 1 + l % 2;
    level.patch_search_half_range = 1 + l;
    level.train_cost_mean = 1.5 + l;
    for (int i = 0; i < n; ++i) {
      const ProfileKind kind = spec.patches && i % 3 == 2 ? ProfileKind::kPatch2d : ProfileKind::kNormal1d;
      const int h = level.patch_half_size, k = level.half_length;
      const int d = kind == ProfileKind::kPatch2d ? 2 * (2 * h + 1) * (2 * h + 1) : (l % 2 == 0 ? 2 * k + 1 : 2 * k);
      ProfileModel p;
      p.mean.resize(d);
      for (int j = 0; j < d; ++j) p.mean[j] = rng.uniform(-0.2, 0.2);
      Eigen::MatrixXd a(d, d);
      for (int r = 0; r < d; ++r) {
        for (int c = 0; c < d; ++c) a(r, c) = rng.uniform(-0.1, 0.1);
      }
      p.inv_covariance = (a + a.transpose()) * 0.5;  // exactly symmetric
      for (int j = 0; j < d; ++j) p.inv_covariance(j, j) += d * 0.1 + rng.uniform(0.5, 1.5);
      level.kinds.push_back(kind);
      level.profiles.push_back(std::move(p));
    }
    m.levels.push_back(std::move(level));
  }

  m.landmarks.model_normals = Eigen::MatrixX2d::Zero(n, 2);
  m.landmarks.weights.resize(n);
  for (int i = 0; i < n; ++i) {
    m.landmarks.mirror.push_back(n - 1 - i);
    if (i % 3 == 2) {  // no contour: a fixed model normal (kPatch2d landmarks, or 1D ones of a dense model)
      m.landmarks.neighbours.push_back({-1, -1});
      const double t = rng.uniform(0, 6.283185307179586);
      m.landmarks.model_normals.row(i) << std::cos(t), std::sin(t);
    } else {
      m.landmarks.neighbours.push_back({(i + n - 1) % n, (i + 1) % n});
    }
    m.landmarks.weights[i] = rng.uniform(0.5, 1.5);
  }
  m.box = {"haarcascade_frontalface_alt2", rng.uniform(-0.1, 0.1), rng.uniform(0, 0.2), rng.uniform(0.25, 0.35)};
  if (spec.dense) m.template_link = TemplateLink{"default", schema::sha256_hex(std::string_view("manifest bytes"))};
  if (n >= 68) {
    const std::vector<int> p = rng.permutation(n);  // 68 landmarks: 0..67 in order
    for (int k = 0; k < 68; ++k) m.ibug68.push_back(n == 68 ? k : p[static_cast<std::size_t>(k)]);
  }
  if (spec.cascade) {
    RegressionCascade c;
    c.feature_landmarks = {0, 1, 2};
    c.hat = {1, 2};
    const Eigen::Index rows = 3 * 2 + 1, cols = update_count(m.shape);
    for (int s = 0; s < 2; ++s) {
      CascadeStage st{20.0 + 8 * s, 0.4 - 0.1 * s, Eigen::MatrixXf(rows, cols)};
      for (Eigen::Index k = 0; k < st.regressor.size(); ++k) st.regressor.data()[k] = static_cast<float>(rng.uniform(-0.5, 0.5));
      c.stages.push_back(std::move(st));
    }
    c.quality_weights.resize(rows);
    for (Eigen::Index k = 0; k < rows; ++k) c.quality_weights[k] = static_cast<float>(rng.uniform(-1, 1));
    c.quality_threshold = rng.uniform(-0.5, 0.5);
    m.cascade = std::move(c);
  }
  m.training_options_json = R"({"seed": 7, "levels": )" + std::to_string(spec.levels) +
                            R"(, "note": "caf\u00e9 \u2615 naïve", "folds": [1, 2.5e-3, -0, true, null], "nested": {"a": []}})";
  return m;
}

// The small model of the truncation and corruption tests: 6 landmarks, 3 modes, 2 levels.
inline AsmModel small_model() { return make_model({.landmarks = 6, .modes = 3, .levels = 2, .dense = true, .seed = 3}); }

// ---- The blocks, as the format document lays them out (no validation) -----------------------------

inline void put_i32(schema::ByteWriter& w, int v) { w.u32(static_cast<std::uint32_t>(v)); }

inline std::vector<std::uint8_t> doc_mean_shape(const AsmModel& m) {
  schema::ByteWriter w;
  w.u32(static_cast<std::uint32_t>(m.shape.mean.size() / 2));
  for (const double v : m.shape.mean) w.f64(v);
  return w.take();
}

inline std::vector<std::uint8_t> doc_eigen(const AsmModel& m) {
  schema::ByteWriter w;
  w.u32(static_cast<std::uint32_t>(m.shape.eigenvectors.rows() / 2));
  w.u32(static_cast<std::uint32_t>(m.shape.eigenvalues.size()));
  w.f64(m.shape.clamp_sigmas);
  for (const double v : m.shape.eigenvalues) w.f64(v);
  for (Eigen::Index c = 0; c < m.shape.eigenvectors.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.shape.eigenvectors.rows(); ++r) w.f64(m.shape.eigenvectors(r, c));
  }
  return w.take();
}

inline std::vector<std::uint8_t> doc_profiles(const AsmModel& m) {
  schema::ByteWriter w;
  w.u32(static_cast<std::uint32_t>(m.levels.size()));
  w.u32(static_cast<std::uint32_t>(m.levels.empty() ? m.shape.mean.size() / 2 : m.levels[0].profiles.size()));
  w.f64(m.face_radius);
  for (const ProfileLevel& level : m.levels) {
    put_i32(w, level.half_length);
    put_i32(w, level.search_half_range);
    put_i32(w, level.patch_half_size);
    put_i32(w, level.patch_search_half_range);
    w.f64(level.train_cost_mean);
    for (std::size_t i = 0; i < level.profiles.size(); ++i) {
      const ProfileModel& p = level.profiles[i];
      w.u8(static_cast<std::uint8_t>(level.kinds[i]));
      w.u32(static_cast<std::uint32_t>(p.mean.size()));
      for (const double v : p.mean) w.f64(v);
      for (Eigen::Index r = 0; r < p.mean.size(); ++r) {
        for (Eigen::Index c = r; c < p.mean.size(); ++c) w.f64(p.inv_covariance(r, c));
      }
    }
  }
  return w.take();
}

inline std::vector<std::uint8_t> doc_landmarks(const AsmModel& m) {
  const LandmarkInfo& lm = m.landmarks;
  schema::ByteWriter w;
  w.u32(static_cast<std::uint32_t>(lm.mirror.size()));
  for (const int v : lm.mirror) put_i32(w, v);
  for (const auto& nb : lm.neighbours) {
    put_i32(w, nb[0]);
    put_i32(w, nb[1]);
  }
  for (Eigen::Index i = 0; i < lm.model_normals.rows(); ++i) {
    w.f64(lm.model_normals(i, 0));
    w.f64(lm.model_normals(i, 1));
  }
  for (const double v : lm.weights) w.f64(v);
  return w.take();
}

inline std::vector<std::uint8_t> doc_box(const AsmModel& m) {
  schema::ByteWriter w;
  w.string(m.box.detector);
  w.f64(m.box.dx);
  w.f64(m.box.dy);
  w.f64(m.box.scale);
  return w.take();
}

inline std::vector<std::uint8_t> doc_template(const TemplateLink& t) {
  schema::ByteWriter w;
  w.string(t.id);
  w.string(t.manifest_sha256);
  return w.take();
}

inline std::vector<std::uint8_t> doc_ibug68(const AsmModel& m) {
  schema::ByteWriter w;
  w.u32(static_cast<std::uint32_t>(m.ibug68.size()));
  for (const int v : m.ibug68) put_i32(w, v);
  return w.take();
}

inline std::vector<std::uint8_t> doc_training_options(const AsmModel& m) {
  schema::ByteWriter w;
  w.string(m.training_options_json);
  return w.take();
}

inline std::vector<std::uint8_t> doc_cascade(const RegressionCascade& c) {
  schema::ByteWriter w;
  w.u32(static_cast<std::uint32_t>(c.feature_landmarks.size()));
  for (const int v : c.feature_landmarks) put_i32(w, v);
  put_i32(w, c.hat.cells);
  put_i32(w, c.hat.bins);
  w.u32(static_cast<std::uint32_t>(c.stages.size()));
  for (const CascadeStage& st : c.stages) {
    w.f64(st.frame_radius);
    w.f64(st.patch_half);
    w.u32(static_cast<std::uint32_t>(st.regressor.rows()));
    w.u32(static_cast<std::uint32_t>(st.regressor.cols()));
    for (Eigen::Index col = 0; col < st.regressor.cols(); ++col) {
      for (Eigen::Index row = 0; row < st.regressor.rows(); ++row) w.f32(st.regressor(row, col));
    }
  }
  w.u32(static_cast<std::uint32_t>(c.quality_weights.size()));
  for (Eigen::Index k = 0; k < c.quality_weights.size(); ++k) w.f32(c.quality_weights[k]);
  w.f64(c.quality_threshold);
  return w.take();
}

// Every block of m, in the documented order, in an "avateer.asm" container: version 2 with a
// cascade, else version 1.
inline schema::Container doc_container(const AsmModel& m) {
  schema::Container c{std::string(kModelFormat), m.cascade ? kModelFormatVersion : kProfileModelFormatVersion, {}};
  c.blocks.push_back({"mean_shape", doc_mean_shape(m)});
  c.blocks.push_back({"eigen", doc_eigen(m)});
  c.blocks.push_back({"profiles", doc_profiles(m)});
  c.blocks.push_back({"landmarks", doc_landmarks(m)});
  c.blocks.push_back({"box", doc_box(m)});
  if (m.template_link) c.blocks.push_back({"template", doc_template(*m.template_link)});
  c.blocks.push_back({"ibug68", doc_ibug68(m)});
  c.blocks.push_back({"training_options", doc_training_options(m)});
  if (m.cascade) c.blocks.push_back({"cascade", doc_cascade(*m.cascade)});
  return c;
}

}  // namespace avateer::asm_core::fixtures
