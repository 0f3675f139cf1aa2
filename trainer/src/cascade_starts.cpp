// Step 1 of the cascade training: where each training start begins (cascade_training.h), and the
// portable random numbers and parallel loop the training uses.
#include <algorithm>
#include <cmath>
#include <thread>

#include "cascade_internal.h"

namespace avateer::trainer::detail {

std::uint64_t Random::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Random::uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

double Random::normal() {
  const double u1 = 1.0 - uniform(), u2 = uniform();  // u1 in (0, 1]
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

std::uint64_t item_seed(std::uint64_t seed, std::uint64_t index) {
  Random r(seed ^ (0xD1B54A32D192ED03ull * (index + 1)));
  return r.next();
}

std::vector<BoxError> box_errors(const std::vector<Eigen::MatrixX2d>& truths, const std::vector<std::optional<asm_core::FaceBox>>& boxes,
                                 const asm_core::BoxPlacement& placement) {
  std::vector<BoxError> out;
  for (std::size_t i = 0; i < boxes.size() && i < truths.size(); ++i) {
    if (!boxes[i] || !(boxes[i]->width > 0)) continue;
    const asm_core::FaceBox t = asm_core::box_for_shape(placement, truths[i]);
    const asm_core::FaceBox& d = *boxes[i];
    const Eigen::Vector2d off = (t.centre() - d.centre()) / d.width;
    out.push_back({off.x(), off.y(), std::log(t.width / d.width)});
  }
  return out;
}

Eigen::MatrixX2d placed_start(const asm_core::AsmModel& model, const asm_core::FaceBox& box, double angle) {
  Eigen::MatrixX2d s = asm_core::place_in_box(model, box);
  if (angle == 0) return s;
  const Eigen::Vector2d c = box.centre();
  const double ca = std::cos(angle), sa = std::sin(angle);
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    const double x = s(i, 0) - c.x(), y = s(i, 1) - c.y();
    s(i, 0) = c.x() + ca * x - sa * y;
    s(i, 1) = c.y() + sa * x + ca * y;
  }
  return s;
}

namespace {

// A start near the truth: the true shape moved by a small similarity (tracking).
Eigen::MatrixX2d tracking_start(const Eigen::MatrixX2d& truth, Random& r, const CascadeTrainOptions& o) {
  const Eigen::Vector2d c(truth.col(0).mean(), truth.col(1).mean());
  const double radius = std::sqrt(((truth.col(0).array() - c.x()).square() + (truth.col(1).array() - c.y()).square()).mean());
  const double shift = 0.5 * o.start_shift * 2.5 * radius;  // box width ~ 2.5 RMS radii
  const Eigen::Vector2d t(shift * r.normal(), shift * r.normal());
  const double scale = std::exp(0.5 * o.start_log_scale * r.normal());
  const double angle = 0.5 * o.start_rotation_deg * r.normal() * 3.14159265358979 / 180.0;
  const double ca = scale * std::cos(angle), sa = scale * std::sin(angle);
  Eigen::MatrixX2d s(truth.rows(), 2);
  for (Eigen::Index i = 0; i < truth.rows(); ++i) {
    const double x = truth(i, 0) - c.x(), y = truth(i, 1) - c.y();
    s(i, 0) = c.x() + t.x() + ca * x - sa * y;
    s(i, 1) = c.y() + t.y() + sa * x + ca * y;
  }
  return s;
}

}  // namespace

std::vector<Start> make_starts(const std::vector<Eigen::MatrixX2d>& truths, const std::vector<std::optional<asm_core::FaceBox>>& boxes,
                               const asm_core::AsmModel& model, const CascadeTrainOptions& o) {
  const std::vector<BoxError> pool = box_errors(truths, boxes, model.box);
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  std::vector<Start> out;
  out.reserve(truths.size() * static_cast<std::size_t>(o.starts));
  for (std::size_t i = 0; i < truths.size(); ++i) {
    Random r(item_seed(o.seed, i));
    const asm_core::FaceBox truth_box = asm_core::box_for_shape(model.box, truths[i]);
    for (int j = 0; j < o.starts; ++j) {
      Start s;
      s.sample = static_cast<int>(i);
      if (j > 0 && r.uniform() < o.tracking_share) {
        s.shape = tracking_start(truths[i], r, o);
      } else {
        asm_core::FaceBox box;
        double angle = 0;
        if (j == 0 && i < boxes.size() && boxes[i]) {
          box = *boxes[i];
        } else {
          BoxError e;
          if (!pool.empty()) e = pool[static_cast<std::size_t>(r.next() % pool.size())];
          // Mirror the error half of the time: flips make the pool symmetric in expectation.
          if (r.uniform() < 0.5) e.dx = -e.dx;
          const double width = truth_box.width / std::exp(e.log_scale + o.start_log_scale * r.normal());
          const Eigen::Vector2d centre =
              truth_box.centre() - width * Eigen::Vector2d(e.dx + o.start_shift * r.normal(), e.dy + o.start_shift * r.normal());
          box = {centre.x() - 0.5 * width, centre.y() - 0.5 * width, width, width};
          angle = o.start_rotation_deg * kDegree * r.normal();
        }
        s.shape = placed_start(model, box, angle);
      }
      s.centre = Eigen::Vector2d(s.shape.col(0).mean(), s.shape.col(1).mean());
      s.radius = std::sqrt(((s.shape.col(0).array() - s.centre.x()).square() + (s.shape.col(1).array() - s.centre.y()).square()).mean());
      out.push_back(std::move(s));
    }
  }
  return out;
}

void parallel_ranges(int n, int threads, const std::function<void(int, int, int)>& fn) {
  threads = std::max(1, std::min(threads, n));
  if (threads <= 1) {
    if (n > 0) fn(0, n, 0);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    const int begin = static_cast<int>(static_cast<long long>(n) * t / threads);
    const int end = static_cast<int>(static_cast<long long>(n) * (t + 1) / threads);
    pool.emplace_back([&fn, begin, end, t] { fn(begin, end, t); });
  }
  for (std::thread& th : pool) th.join();
}

}  // namespace avateer::trainer::detail
