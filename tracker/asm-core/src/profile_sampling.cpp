// Landmark directions, the 1D profile and the 2D patch descriptor, and the Mahalanobis cost
// (profile.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "avateer/asm_core/profile.h"
#include "avateer/data_schema/check.h"
#include "bilinear.h"

namespace avateer::asm_core {
namespace {

// Divides v[0..n) by the sum of its absolute values (plus kNormaliseEpsilon).
void normalise_abs(double* v, int n) {
  double sum = kNormaliseEpsilon;
  for (int i = 0; i < n; ++i) sum += std::abs(v[i]);
  const double inv = 1.0 / sum;
  for (int i = 0; i < n; ++i) v[i] *= inv;
}

void grow(std::vector<double>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// sample_bilinear's arithmetic (bilinear.h), inlined into the sampling loops and without
// cv::Mat::ptr per sample.
struct LevelView {
  explicit LevelView(const cv::Mat& m) : data(m.ptr<float>(0)), step(m.step1()), w(m.cols), h(m.rows) {}
  double at(double x, double y) const { return detail::bilinear_at(data, step, w, h, x, y); }
  const float* data;
  std::size_t step;
  int w, h;
};

}  // namespace

void landmark_directions(const LandmarkInfo& landmarks, const std::vector<ProfileKind>& kinds, const Eigen::MatrixX2d& shape,
                         const numerics::Similarity2d& pose, Eigen::MatrixX2d& directions) {
  const Eigen::Index n = shape.rows();
  if (directions.rows() != n) directions.resize(n, 2);
  double s = pose.scale();
  const double c = s > 0 ? pose.a / s : 1.0, sn = s > 0 ? pose.b / s : 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool patch = kinds[static_cast<std::size_t>(i)] == ProfileKind::kPatch2d;
    const std::array<int, 2> nb = landmarks.neighbours[static_cast<std::size_t>(i)];
    if (!patch && nb[0] >= 0 && nb[1] >= 0) {
      const double tx = shape(nb[1], 0) - shape(nb[0], 0), ty = shape(nb[1], 1) - shape(nb[0], 1);
      const double len = std::hypot(tx, ty);
      if (len > 1e-12) {
        directions(i, 0) = -ty / len;
        directions(i, 1) = tx / len;
        continue;
      }
    }
    if (!patch && landmarks.model_normals.rows() == n) {
      const double mx = landmarks.model_normals(i, 0), my = landmarks.model_normals(i, 1);
      const double len = std::hypot(mx, my);
      if (len > 1e-12) {
        directions(i, 0) = (c * mx - sn * my) / len;
        directions(i, 1) = (sn * mx + c * my) / len;
        continue;
      }
    }
    directions(i, 0) = c;
    directions(i, 1) = sn;
  }
}

int descriptor_size(ProfileKind kind, const ProfileLevel& level) {
  if (kind == ProfileKind::kPatch2d) {
    const int side = 2 * level.patch_half_size + 1;
    return 2 * side * side;
  }
  return 2 * level.half_length + 1;
}

void ProfileSampler::reserve(const std::vector<ProfileLevel>& levels) {
  std::size_t grey = 0, gradient = 0, desc = 0;
  for (const ProfileLevel& l : levels) {
    const std::size_t k = static_cast<std::size_t>(l.half_length), r = static_cast<std::size_t>(l.search_half_range);
    grey = std::max(grey, 2 * (k + r + 1) + 1);
    gradient = std::max(gradient, 2 * (k + r) + 1);
    desc = std::max(desc, (2 * r + 1) * (2 * k + 1));
    const std::size_t h = static_cast<std::size_t>(l.patch_half_size), pr = static_cast<std::size_t>(l.patch_search_half_range);
    const std::size_t gs = 2 * (h + pr + 1) + 1, ds = 2 * (h + pr) + 1, side = 2 * h + 1;
    grey = std::max(grey, gs * gs);
    gradient = std::max(gradient, 2 * ds * ds);
    desc = std::max(desc, (2 * pr + 1) * (2 * pr + 1) * 2 * side * side);
  }
  grow(grey_, grey);
  grow(gradient_, gradient);
  grow(descriptors_, desc);
}

void ProfileSampler::sample(const cv::Mat& img, ProfileKind kind, const ProfileLevel& level, const Eigen::Vector2d& p, const Eigen::Vector2d& dir,
                            int range) {
  kind_ = kind;
  range_ = range;
  u_ = dir;
  const double ux = dir.x(), uy = dir.y();
  const LevelView view(img);
  if (kind == ProfileKind::kNormal1d) {
    const int k = level.half_length, span = k + range;
    half_ = k;
    size_ = 2 * k + 1;
    candidate_count_ = 2 * range + 1;
    grow(grey_, static_cast<std::size_t>(2 * (span + 1) + 1));
    grow(gradient_, static_cast<std::size_t>(2 * span + 1));
    grow(descriptors_, static_cast<std::size_t>(candidate_count_ * size_));
    for (int t = -(span + 1); t <= span + 1; ++t) {
      grey_[static_cast<std::size_t>(t + span + 1)] = view.at(p.x() + t * ux, p.y() + t * uy);
    }
    for (int t = -span; t <= span; ++t) {
      const std::size_t g = static_cast<std::size_t>(t + span + 1);
      gradient_[static_cast<std::size_t>(t + span)] = 0.5 * (grey_[g + 1] - grey_[g - 1]);
    }
    for (int o = -range; o <= range; ++o) {
      double* d = descriptors_.data() + static_cast<std::size_t>((o + range) * size_);
      for (int t = -k; t <= k; ++t) d[t + k] = gradient_[static_cast<std::size_t>(o + t + span)];
      normalise_abs(d, size_);
    }
    return;
  }
  // 2D: grey on a (2L+1)^2 grid in the (u, v) axes, v = (-u.y, u.x); gradients on the inner grid.
  const int h = level.patch_half_size, span = h + range, outer = span + 1;
  const int gside = 2 * outer + 1, dside = 2 * span + 1, side = 2 * h + 1;
  half_ = h;
  size_ = 2 * side * side;
  candidate_count_ = (2 * range + 1) * (2 * range + 1);
  grow(grey_, static_cast<std::size_t>(gside * gside));
  grow(gradient_, static_cast<std::size_t>(2 * dside * dside));
  grow(descriptors_, static_cast<std::size_t>(candidate_count_ * size_));
  const double vx = -uy, vy = ux;
  for (int j = -outer; j <= outer; ++j) {
    for (int i = -outer; i <= outer; ++i) {
      grey_[static_cast<std::size_t>((j + outer) * gside + (i + outer))] = view.at(p.x() + i * ux + j * vx, p.y() + i * uy + j * vy);
    }
  }
  for (int j = -span; j <= span; ++j) {
    for (int i = -span; i <= span; ++i) {
      const std::size_t g = static_cast<std::size_t>((j + outer) * gside + (i + outer));
      const std::size_t d = static_cast<std::size_t>(2 * ((j + span) * dside + (i + span)));
      gradient_[d] = 0.5 * (grey_[g + 1] - grey_[g - 1]);
      gradient_[d + 1] = 0.5 * (grey_[g + static_cast<std::size_t>(gside)] - grey_[g - static_cast<std::size_t>(gside)]);
    }
  }
  for (int ov = -range; ov <= range; ++ov) {
    for (int ou = -range; ou <= range; ++ou) {
      const int c = (ov + range) * (2 * range + 1) + (ou + range);
      double* d = descriptors_.data() + static_cast<std::size_t>(c * size_);
      int w = 0;
      for (int j = -h; j <= h; ++j) {
        for (int i = -h; i <= h; ++i) {
          const std::size_t g = static_cast<std::size_t>(2 * ((ov + j + span) * dside + (ou + i + span)));
          d[w++] = gradient_[g];
          d[w++] = gradient_[g + 1];
        }
      }
      normalise_abs(d, size_);
    }
  }
}

Eigen::Map<const Eigen::VectorXd> ProfileSampler::descriptor(int c) const {
  return Eigen::Map<const Eigen::VectorXd>(descriptors_.data() + static_cast<std::size_t>(c * size_), size_);
}

Eigen::Vector2i ProfileSampler::offset(int c) const {
  if (kind_ == ProfileKind::kNormal1d) return {c - range_, 0};
  const int side = 2 * range_ + 1;
  return {c % side - range_, c / side - range_};
}

Eigen::Vector2d ProfileSampler::image_offset(int c) const {
  const Eigen::Vector2i o = offset(c);
  const Eigen::Vector2d v(-u_.y(), u_.x());
  return o.x() * u_ + o.y() * v;
}

Eigen::VectorXd sample_descriptor(const cv::Mat& level_image, ProfileKind kind, const ProfileLevel& level, const Eigen::Vector2d& point,
                                  const Eigen::Vector2d& direction) {
  ProfileSampler s;
  s.sample(level_image, kind, level, point, direction, 0);
  return s.descriptor(0);
}

double mahalanobis(const ProfileModel& model, const Eigen::Ref<const Eigen::VectorXd>& g, Eigen::VectorXd& scratch) {
  const Eigen::Index n = g.size();
  AVATEER_CHECK(model.mean.size() == n && model.inv_covariance.rows() == n)
      << "avateer::asm_core::mahalanobis: descriptor has " << n << " values, model " << model.mean.size();
  if (scratch.size() < 2 * n) scratch.resize(2 * n);
  // d = g - mean, y = A d (column by column: contiguous, vectorisable), cost = d . y. Plain loops:
  // for D of a few dozen, Eigen's dynamic-size dot per column cost more than the arithmetic.
  double* d = scratch.data();
  double* y = d + n;
  const double* m = model.mean.data();
  for (Eigen::Index k = 0; k < n; ++k) d[k] = g[k] - m[k], y[k] = 0;
  const double* a = model.inv_covariance.data();
  for (Eigen::Index j = 0; j < n; ++j, a += n) {
    const double dj = d[j];
    for (Eigen::Index k = 0; k < n; ++k) y[k] += a[k] * dj;
  }
  double cost = 0;
  for (Eigen::Index k = 0; k < n; ++k) cost += d[k] * y[k];
  return cost;
}

}  // namespace avateer::asm_core
