// Per-level, per-landmark profile statistics (profile_training.h).
#include "avateer/trainer/profile_training.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "avateer/asm_core/profile.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::trainer {
namespace {

using asm_core::ProfileKind;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "train_profiles", field, what); }

Status check_options(const ProfileTrainingOptions& o, std::size_t n) {
  if (o.levels.empty()) return invalid("options.levels", "no levels");
  for (std::size_t l = 0; l < o.levels.size(); ++l) {
    const LevelSettings& s = o.levels[l];
    if (s.half_length < 1 || s.search_half_range < 1 || s.patch_half_size < 1 || s.patch_search_half_range < 1) {
      return invalid("options.levels[" + std::to_string(l) + "]", "half lengths and search ranges must be >= 1");
    }
  }
  if (!o.kinds.empty()) {
    if (o.kinds.size() != o.levels.size()) {
      return invalid("options.kinds", "expected " + std::to_string(o.levels.size()) + " levels, found " + std::to_string(o.kinds.size()));
    }
    for (std::size_t l = 0; l < o.kinds.size(); ++l) {
      if (o.kinds[l].size() != n) {
        return invalid("options.kinds[" + std::to_string(l) + "]",
                       "expected " + std::to_string(n) + " entries, found " + std::to_string(o.kinds[l].size()));
      }
    }
  }
  if (o.shrinkage > 1) return invalid("options.shrinkage", "expected <= 1 (or < 0 for automatic), found " + std::to_string(o.shrinkage));
  if (!(o.ridge >= 0)) return invalid("options.ridge", "expected >= 0, found " + std::to_string(o.ridge));
  return Ok{};
}

struct Accumulator {
  Eigen::VectorXd sum;
  Eigen::MatrixXd outer;  // lower triangle of sum g g^T
  long count = 0;
};

}  // namespace

Result<std::vector<asm_core::ProfileLevel>> train_profiles(const std::vector<TrainingSample>& samples, const asm_core::LandmarkInfo& landmarks,
                                                           const asm_core::ShapeModel& shape_model, double face_radius,
                                                           const ProfileTrainingOptions& options, const Progress& progress) {
  const Eigen::Index n = shape_model.mean.size() / 2;
  const std::size_t un = static_cast<std::size_t>(n);
  if (samples.empty()) return invalid("samples", "no samples");
  if (Status s = check_options(options, un); !s) return s.error();
  if (landmarks.neighbours.size() != un || landmarks.model_normals.rows() != n) {
    return invalid("landmarks", "neighbours and model_normals must have " + std::to_string(n) + " entries");
  }
  const std::size_t level_count = options.levels.size();
  std::vector<asm_core::ProfileLevel> levels(level_count);
  std::vector<std::vector<Accumulator>> acc(level_count, std::vector<Accumulator>(un));
  for (std::size_t l = 0; l < level_count; ++l) {
    asm_core::ProfileLevel& pl = levels[l];
    const LevelSettings& s = options.levels[l];
    pl.half_length = s.half_length;
    pl.search_half_range = s.search_half_range;
    pl.patch_half_size = s.patch_half_size;
    pl.patch_search_half_range = s.patch_search_half_range;
    pl.kinds = options.kinds.empty() ? std::vector<ProfileKind>(un, ProfileKind::kNormal1d) : options.kinds[l];
    for (std::size_t i = 0; i < un; ++i) {
      const int d = asm_core::descriptor_size(pl.kinds[i], pl);
      acc[l][i].sum = Eigen::VectorXd::Zero(d);
      acc[l][i].outer = Eigen::MatrixXd::Zero(d, d);
    }
  }
  const Eigen::MatrixX2d mean = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(shape_model.mean.data(), n, 2);
  asm_core::RegionScratch scratch;
  cv::Mat region_image;
  asm_core::Pyramid pyramid;
  asm_core::ProfileSampler sampler;
  sampler.reserve(levels);
  Eigen::MatrixX2d directions;
  const int total = static_cast<int>(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const TrainingSample& sample = samples[k];
    const std::string field = "samples[" + std::to_string(k) + "]";
    if (sample.shape.rows() != n || !sample.shape.allFinite()) {
      return invalid(field + ".shape", "expected " + std::to_string(n) + " finite points, found " + std::to_string(sample.shape.rows()));
    }
    const Eigen::RowVector2d c = sample.shape.colwise().mean();
    const double radius = std::sqrt((sample.shape.rowwise() - c).rowwise().squaredNorm().mean());
    Result<asm_core::FaceRegion> region = asm_core::extract_face_region(sample.image, c.transpose(), radius, face_radius, scratch, region_image);
    if (!region) return region.error().with_source("train_profiles: " + field);
    const Eigen::MatrixX2d shape = region->to_region(sample.shape);
    Result<numerics::Similarity2d> pose = numerics::fit_similarity_2d(mean, shape);
    if (!pose) return pose.error().with_source("train_profiles: " + field);
    if (Status s = asm_core::rebuild_pyramid(region_image, static_cast<int>(level_count), pyramid); !s) {
      return s.error().with_source("train_profiles: " + field);
    }
    for (std::size_t l = 0; l < level_count; ++l) {
      const asm_core::ProfileLevel& pl = levels[l];
      const double scale = asm_core::level_scale(static_cast<int>(l));
      asm_core::landmark_directions(landmarks, pl.kinds, shape, *pose, directions);
      for (Eigen::Index i = 0; i < n; ++i) {
        sampler.sample(pyramid.levels[l], pl.kinds[static_cast<std::size_t>(i)], pl, shape.row(i).transpose() * scale, directions.row(i).transpose(),
                       0);
        const Eigen::Map<const Eigen::VectorXd> g = sampler.descriptor(0);
        Accumulator& a = acc[l][static_cast<std::size_t>(i)];
        a.sum += g;
        a.outer.selfadjointView<Eigen::Lower>().rankUpdate(g);
        ++a.count;
      }
    }
    if (progress) progress(static_cast<int>(k) + 1, total);
  }
  for (std::size_t l = 0; l < level_count; ++l) {
    double cost_sum = 0;
    levels[l].profiles.resize(un);
    for (std::size_t i = 0; i < un; ++i) {
      Accumulator& a = acc[l][i];
      const Eigen::Index d = a.sum.size();
      const double cnt = static_cast<double>(a.count);
      const Eigen::VectorXd m = a.sum / cnt;
      Eigen::MatrixXd outer = a.outer.selfadjointView<Eigen::Lower>();
      Eigen::MatrixXd cov_ml = outer / cnt - m * m.transpose();
      cov_ml = (0.5 * (cov_ml + cov_ml.transpose())).eval();  // eval: no aliasing through the transpose
      const Eigen::MatrixXd cov = a.count > 1 ? Eigen::MatrixXd(cov_ml * (cnt / (cnt - 1))) : cov_ml;
      const double shrink = options.shrinkage >= 0 ? options.shrinkage : static_cast<double>(d) / (cnt + static_cast<double>(d));
      Eigen::MatrixXd reg = (1 - shrink) * cov;
      reg.diagonal() = cov.diagonal();
      const double mean_var = std::max(cov.trace() / static_cast<double>(d), 0.0);
      reg.diagonal().array() += options.ridge * mean_var + kVarianceFloor;
      Eigen::MatrixXd inv = reg.ldlt().solve(Eigen::MatrixXd::Identity(d, d));
      inv = (0.5 * (inv + inv.transpose())).eval();
      cost_sum += inv.cwiseProduct(cov_ml).sum();
      levels[l].profiles[i].mean = m;
      levels[l].profiles[i].inv_covariance = std::move(inv);
    }
    levels[l].train_cost_mean = cost_sum / static_cast<double>(n);
  }
  return levels;
}

}  // namespace avateer::trainer
