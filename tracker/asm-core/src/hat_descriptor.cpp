// HAT descriptors, the linear update and the off-face score of the regression search (cascade.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "avateer/asm_core/cascade.h"

namespace avateer::asm_core {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;

// Divides v (d values) by its norm (plus a small epsilon), so a flat patch stays all zeros.
void normalise(float* v, int d) {
  double sq = 0;
  for (int i = 0; i < d; ++i) sq += static_cast<double>(v[i]) * v[i];
  const float inv = static_cast<float>(1.0 / (std::sqrt(sq) + 1e-6));
  for (int i = 0; i < d; ++i) v[i] *= inv;
}
}  // namespace

void hat_descriptor(const cv::Mat& magnitude, const cv::Mat& direction, const HatLayout& layout, const Eigen::Vector2d& point, double half,
                    float* out) {
  const int cells = layout.cells, bins = layout.bins, d = layout.size();
  std::memset(out, 0, sizeof(float) * static_cast<std::size_t>(d));
  const int x0 = std::max(0, static_cast<int>(std::ceil(point.x() - half)));
  const int x1 = std::min(magnitude.cols - 1, static_cast<int>(std::floor(point.x() + half)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(point.y() - half)));
  const int y1 = std::min(magnitude.rows - 1, static_cast<int>(std::floor(point.y() + half)));
  if (x0 > x1 || y0 > y1 || !(half > 0)) return;
  const double to_cell = cells / (2.0 * half);  // cells per pixel
  const double to_bin = bins / kTwoPi;
  const double inv_two_sigma2 = 1.0 / (2.0 * half * half);
  // The Gaussian weight and the cell coordinate factor into x and y: tabulate the columns once.
  constexpr int kMaxTable = 1024;
  std::array<double, kMaxTable> gx{}, fxs{};
  std::array<int, kMaxTable> i0s{};
  const bool tabulated = x1 - x0 + 1 <= kMaxTable;
  const int step = half > kHatDenseHalf ? 2 : 1;  // every other pixel of a large patch
  if (tabulated) {
    for (int x = x0; x <= x1; x += step) {
      const double dx = x - point.x();
      const double cx = (dx + half) * to_cell - 0.5;
      const int i0 = static_cast<int>(std::floor(cx));
      gx[x - x0] = std::exp(-dx * dx * inv_two_sigma2);
      i0s[x - x0] = i0;
      fxs[x - x0] = cx - i0;
    }
  }
  for (int y = y0; y <= y1; y += step) {
    const float* mag = magnitude.ptr<float>(y);
    const float* dir = direction.ptr<float>(y);
    const double dy = y - point.y();
    const double gy = std::exp(-dy * dy * inv_two_sigma2);
    const double cy = (dy + half) * to_cell - 0.5;
    const int j0 = static_cast<int>(std::floor(cy));
    const double fy = cy - j0;
    for (int x = x0; x <= x1; x += step) {
      const double m = mag[x];
      if (m <= 0) continue;
      int i0;
      double fx, g;
      if (tabulated) {
        i0 = i0s[x - x0], fx = fxs[x - x0], g = gx[x - x0];
      } else {
        const double dx = x - point.x();
        const double cx = (dx + half) * to_cell - 0.5;
        i0 = static_cast<int>(std::floor(cx));
        fx = cx - i0;
        g = std::exp(-dx * dx * inv_two_sigma2);
      }
      const double value = m * g * gy;
      const double o = dir[x] * to_bin;
      int b0 = static_cast<int>(std::floor(o));
      const double fo = o - b0;
      b0 = ((b0 % bins) + bins) % bins;
      const int b1 = b0 + 1 == bins ? 0 : b0 + 1;
      for (int dj = 0; dj < 2; ++dj) {
        const int j = j0 + dj;
        if (j < 0 || j >= cells) continue;
        const double wy = dj ? fy : 1 - fy;
        for (int di = 0; di < 2; ++di) {
          const int i = i0 + di;
          if (i < 0 || i >= cells) continue;
          const double w = value * wy * (di ? fx : 1 - fx);
          float* cell = out + (j * cells + i) * bins;
          cell[b0] += static_cast<float>(w * (1 - fo));
          cell[b1] += static_cast<float>(w * fo);
        }
      }
    }
  }
  normalise(out, d);
  for (int i = 0; i < d; ++i) out[i] = std::min(out[i], kHatClip);
  normalise(out, d);
}

void regress_update(const CascadeStage& stage, const float* phi, Eigen::Index phi_size, Eigen::VectorXd& u) {
  const Eigen::MatrixXf& w = stage.regressor;
  const Eigen::Index count = w.cols();
  u.resize(count);
  const Eigen::Map<const Eigen::VectorXf> x(phi, phi_size);
  for (Eigen::Index j = 0; j < count; ++j) {
    u[j] = static_cast<double>(w.col(j).head(phi_size).dot(x)) + static_cast<double>(w(phi_size, j));
  }
}

double quality_score(const RegressionCascade& cascade, const float* phi, Eigen::Index phi_size) {
  if (cascade.quality_weights.size() != phi_size + 1) return 0;
  const Eigen::Map<const Eigen::VectorXf> x(phi, phi_size);
  return static_cast<double>(cascade.quality_weights.head(phi_size).dot(x)) + static_cast<double>(cascade.quality_weights[phi_size]) -
         cascade.quality_threshold;
}

double quality_of_score(double score) { return 1.0 / (1.0 + std::exp(-score)); }

}  // namespace avateer::asm_core
