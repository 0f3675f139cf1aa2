// Expression weights by bounded least squares on the linearised projection (expression_weights.h):
// Gauss-Newton outside, an exact active-set solve of the bounded K x K quadratic inside. Eigen only.
#include "avateer/blendshapes/expression_weights.h"
#include "avateer/blendshapes/vertex_selection.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace avateer::face {
namespace {

constexpr const char* kSource = "expression_weights";

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, kSource, field, what); }

// ---------------------------------------------------------------------------------------------
// The bounded quadratic: minimise 1/2 x^T A x - g^T x subject to 0 <= x_k <= hi, A symmetric
// positive definite (K x K). Lawson and Hanson's active-set NNLS (Solving Least Squares Problems,
// 1974, ch. 23), with a second bound: variables are free or held at a bound; the free ones solve
// their equality-constrained subproblem exactly (Cholesky of A_FF), a step that would leave the
// box stops at the first bound met and holds that variable there; when the free solution is
// feasible, the held variable whose gradient most wants into the box is freed; no such variable
// left is the KKT point, the exact minimum.

struct BoxQpSolution {
  Eigen::VectorXd x;
  int steps = 0;  // variables held or freed
};

enum class Bound : char { kFree, kLower, kUpper };

BoxQpSolution solve_box_qp(const Eigen::MatrixXd& a, const Eigen::VectorXd& g, double hi, const Eigen::VectorXd& start) {
  const Eigen::Index k = g.size();
  BoxQpSolution out;
  out.x = start.cwiseMax(0.0).cwiseMin(hi);
  std::vector<Bound> state(static_cast<std::size_t>(k));
  for (Eigen::Index j = 0; j < k; ++j) {
    state[static_cast<std::size_t>(j)] = out.x(j) <= 0 ? Bound::kLower : out.x(j) >= hi ? Bound::kUpper : Bound::kFree;
  }
  const double scale = std::max({1.0, g.cwiseAbs().maxCoeff(), a.diagonal().maxCoeff()});
  const double kkt_tol = 1e-12 * scale;
  const int max_steps = 10 * static_cast<int>(k) + 20;  // a guard; the method ends in far fewer
  std::vector<Eigen::Index> free_set;
  free_set.reserve(static_cast<std::size_t>(k));
  Eigen::VectorXd x = out.x;

  while (out.steps < max_steps) {
    // Solve on the free set, stepping back to feasibility as often as needed.
    while (out.steps < max_steps) {
      free_set.clear();
      for (Eigen::Index j = 0; j < k; ++j) {
        if (state[static_cast<std::size_t>(j)] == Bound::kFree) free_set.push_back(j);
      }
      if (free_set.empty()) break;
      // rhs = g_F - A_{F, held} x_held  ==  g_F - (A x)_F + A_FF x_F
      const Eigen::VectorXd ax = a * x;
      const Eigen::MatrixXd a_ff = a(free_set, free_set);
      const Eigen::VectorXd rhs = g(free_set) - ax(free_set) + a_ff * x(free_set);
      const Eigen::VectorXd z = a_ff.llt().solve(rhs);
      double alpha = 1.0;
      Eigen::Index blocking = -1;  // the variable whose bound stops the step
      for (std::size_t f = 0; f < free_set.size(); ++f) {
        const Eigen::Index j = free_set[f];
        const double xj = x(j), zj = z(static_cast<Eigen::Index>(f));
        const double to_bound = zj < 0 ? xj / (xj - zj) : zj > hi ? (hi - xj) / (zj - xj) : 1.0;
        if (to_bound < alpha) {
          alpha = to_bound;
          blocking = j;
        }
      }
      if (blocking < 0) {
        for (std::size_t f = 0; f < free_set.size(); ++f) x(free_set[f]) = z(static_cast<Eigen::Index>(f));
        break;
      }
      alpha = std::max(alpha, 0.0);
      for (std::size_t f = 0; f < free_set.size(); ++f) {
        const Eigen::Index j = free_set[f];
        const double zj = z(static_cast<Eigen::Index>(f));
        x(j) += alpha * (zj - x(j));
        // Hold every variable that reached (or, by rounding, passed) a bound it was heading for.
        const double eps = 1e-14 * std::max(1.0, std::isfinite(hi) ? hi : 1.0);
        if (zj < 0 && (j == blocking || x(j) <= eps)) {
          x(j) = 0;
          state[static_cast<std::size_t>(j)] = Bound::kLower;
          ++out.steps;
        } else if (zj > hi && (j == blocking || x(j) >= hi - eps)) {
          x(j) = hi;
          state[static_cast<std::size_t>(j)] = Bound::kUpper;
          ++out.steps;
        }
      }
    }
    // KKT: w = -gradient. A variable at 0 wants in when w > 0, one at hi when w < 0.
    const Eigen::VectorXd w = g - a * x;
    Eigen::Index best = -1;
    double most = kkt_tol;
    for (Eigen::Index j = 0; j < k; ++j) {
      const Bound s = state[static_cast<std::size_t>(j)];
      const double v = s == Bound::kLower ? w(j) : s == Bound::kUpper ? -w(j) : 0.0;
      if (v > most) {
        most = v;
        best = j;
      }
    }
    if (best < 0) break;
    state[static_cast<std::size_t>(best)] = Bound::kFree;
    ++out.steps;
  }
  out.x = x.cwiseMax(0.0).cwiseMin(hi);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The chosen landmarks, or the error naming the option that is wrong.
Result<std::vector<int>> chosen_vertices(int n, const ExpressionOptions& o) {
  auto out = select_vertices(n, o.vertices, o.visible, kSource);
  if (!out) return out;
  if (out->empty()) return invalid(!o.vertices.empty() ? "options.vertices" : "options.visible", "no landmark chosen");
  return out;
}

Status validate_solve(const ExpressionBasis& b, const Eigen::MatrixX2d& landmarks, const schema::Pose& pose, const schema::Camera& camera,
                      const ExpressionOptions& o) {
  const Eigen::Index n = b.base.rows(), k = b.shape_count();
  if (n == 0) return invalid("basis.base", "empty basis (make it with make_expression_basis)");
  for (const Eigen::MatrixXd* d : {&b.dx, &b.dy, &b.dz}) {
    if (d->rows() != n || d->cols() != k) return invalid("basis", "deltas are not N x K (make it with make_expression_basis)");
  }
  if (landmarks.rows() != n) {
    return invalid("landmarks", "expected " + std::to_string(n) + " rows (one per template vertex), found " + std::to_string(landmarks.rows()));
  }
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite() || !std::isfinite(pose.scale)) return invalid("pose", "not finite");
  if (pose.rotation.norm() < 1e-12) return invalid("pose.rotation", "zero quaternion");
  if (pose.scale <= 0) return invalid("pose.scale", "expected > 0, found " + std::to_string(pose.scale));
  if (!std::isfinite(camera.focal_px) || camera.focal_px <= 0) {
    return invalid("camera.focal_px", "expected a finite value > 0, found " + std::to_string(camera.focal_px));
  }
  if (!camera.principal_px.allFinite()) return invalid("camera.principal_px", "not finite");
  if (!(o.upper > 0)) return invalid("options.upper", "expected > 0 (or +infinity), found " + std::to_string(o.upper));
  if (!std::isfinite(o.ridge_px) || o.ridge_px < 0)
    return invalid("options.ridge_px", "expected a finite value >= 0, found " + std::to_string(o.ridge_px));
  if (o.max_iterations < 1) return invalid("options.max_iterations", "expected >= 1, found " + std::to_string(o.max_iterations));
  if (!std::isfinite(o.tolerance) || o.tolerance <= 0) return invalid("options.tolerance", "expected a finite value > 0");
  if (o.initial.size() != 0 && o.initial.size() != k) {
    return invalid("options.initial", "expected empty or " + std::to_string(k) + " values (basis order), found " + std::to_string(o.initial.size()));
  }
  if (!o.initial.allFinite()) return invalid("options.initial", "not finite");
  return Ok{};
}

// The problem at weights x: the chosen vertices in camera space and their pixel residuals.
struct State {
  Eigen::MatrixX3d c;         // P x 3 camera points, c_j = s R (base + D x)_{v_j} + t
  Eigen::MatrixX2d residual;  // P x 2 pixels: projected - observed
  double cost = 0;            // sum of squared residuals + ridge^2 |x|^2 (px^2)
  double data_cost = 0;       // the residuals' part
};

// What the solve holds fixed for one frame.
struct Frame {
  const ExpressionBasis& basis;
  const std::vector<int>& idx;  // the chosen vertices (P)
  Eigen::Matrix3d sr;           // scale * R
  Eigen::Vector3d t;
  Eigen::MatrixX2d observed;  // P x 2 pixels
  bool pinhole = true;
  double f = 1, cx = 0, cy = 0, ridge2 = 0;
};

State evaluate(const Frame& fr, const Eigen::VectorXd& x) {
  const ExpressionBasis& b = fr.basis;
  const Eigen::Index p = static_cast<Eigen::Index>(fr.idx.size());
  Eigen::VectorXd ox, oy, oz;  // N: the expression's offsets, template units
  if (x.size() > 0) {
    ox.noalias() = b.dx * x;
    oy.noalias() = b.dy * x;
    oz.noalias() = b.dz * x;
  }
  State s;
  s.c.resize(p, 3);
  s.residual.resize(p, 2);
  for (Eigen::Index j = 0; j < p; ++j) {
    const int v = fr.idx[static_cast<std::size_t>(j)];
    Eigen::Vector3d q = b.base.row(v).transpose();
    if (x.size() > 0) q += Eigen::Vector3d(ox(v), oy(v), oz(v));
    const Eigen::Vector3d c = fr.sr * q + fr.t;
    s.c.row(j) = c.transpose();
    const double d = fr.pinhole ? std::max(std::abs(c.z()), 1e-12) : 1.0;  // projection.h
    s.residual(j, 0) = fr.cx + fr.f * c.x() / d - fr.observed(j, 0);
    s.residual(j, 1) = fr.cy - fr.f * c.y() / d - fr.observed(j, 1);
  }
  s.data_cost = s.residual.squaredNorm();
  s.cost = s.data_cost + fr.ridge2 * x.squaredNorm();
  return s;
}

struct NormalEquations {
  Eigen::MatrixXd jtj;  // K x K, J^T J
  Eigen::VectorXd jtr;  // K, J^T r
};

// J^T J and J^T r at state s, J the 2P x K Jacobian of the pixels with respect to the weights:
// J_j = dpixel/dc (c_j) * s R * D_{v_j}. Formed a block of vertices at a time, so that no
// P x K matrix is ever allocated (small buffers, reused: no page faults for large P).
NormalEquations normal_equations(const Frame& fr, const State& s) {
  constexpr Eigen::Index kBlock = 96;
  const ExpressionBasis& b = fr.basis;
  const Eigen::Index p = static_cast<Eigen::Index>(fr.idx.size()), k = b.shape_count();
  NormalEquations ne;
  ne.jtj = Eigen::MatrixXd::Zero(k, k);
  ne.jtr = Eigen::VectorXd::Zero(k);
  Eigen::MatrixXd j(2 * kBlock, k);
  Eigen::VectorXd r(2 * kBlock);
  Eigen::ArrayXd au(kBlock), bu(kBlock), av(kBlock), bv(kBlock);
  const Eigen::Matrix3d& m = fr.sr;
  for (Eigen::Index start = 0; start < p; start += kBlock) {
    const Eigen::Index nb = std::min(kBlock, p - start);
    // dpixel/dc: du = au dc.x + bu dc.z, dv = av dc.y + bv dc.z (pinhole, depth d = -c.z:
    // au = f/d, bu = f c.x/d^2, av = -f/d, bv = -f c.y/d^2; weak perspective: f, 0, -f, 0).
    for (Eigen::Index jj = 0; jj < nb; ++jj) {
      const Eigen::Index row = start + jj;
      r(jj) = s.residual(row, 0);
      r(nb + jj) = s.residual(row, 1);
      if (fr.pinhole) {
        const double inv_d = 1.0 / std::max(std::abs(s.c(row, 2)), 1e-12);
        au(jj) = fr.f * inv_d;
        bu(jj) = fr.f * s.c(row, 0) * inv_d * inv_d;
        av(jj) = -au(jj);
        bv(jj) = -fr.f * s.c(row, 1) * inv_d * inv_d;
      } else {
        au(jj) = fr.f;
        bu(jj) = 0;
        av(jj) = -fr.f;
        bv(jj) = 0;
      }
    }
    for (Eigen::Index kk = 0; kk < k; ++kk) {
      for (Eigen::Index jj = 0; jj < nb; ++jj) {
        const int v = fr.idx[static_cast<std::size_t>(start + jj)];
        const double dx = b.dx(v, kk), dy = b.dy(v, kk), dz = b.dz(v, kk);
        const double mx = m(0, 0) * dx + m(0, 1) * dy + m(0, 2) * dz;
        const double my = m(1, 0) * dx + m(1, 1) * dy + m(1, 2) * dz;
        const double mz = m(2, 0) * dx + m(2, 1) * dy + m(2, 2) * dz;
        j(jj, kk) = au(jj) * mx + bu(jj) * mz;
        j(nb + jj, kk) = av(jj) * my + bv(jj) * mz;
      }
    }
    const auto jb = j.topRows(2 * nb);
    ne.jtj.selfadjointView<Eigen::Lower>().rankUpdate(jb.transpose());
    ne.jtr.noalias() += jb.transpose() * r.head(2 * nb);
  }
  ne.jtj = Eigen::MatrixXd(ne.jtj.selfadjointView<Eigen::Lower>());
  return ne;
}

}  // namespace

Result<ExpressionBasis> make_expression_basis(const FaceTemplate& t, const Weights& held, const std::vector<std::string>& shapes) {
  const schema::TemplateManifest& m = t.manifest;
  const Eigen::Index n = t.neutral.rows();
  if (n == 0) return invalid("template.neutral", "empty template");
  std::set<std::string> chosen;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const std::string field = "shapes[" + std::to_string(i) + "]";
    if (!m.find_blendshape(shapes[i])) return invalid(field, "template \"" + m.id + "\" has no blendshape \"" + shapes[i] + "\"");
    if (!chosen.insert(shapes[i]).second) return invalid(field, "\"" + shapes[i] + "\" listed twice");
  }
  if (shapes.empty()) {
    for (const schema::BlendshapeInfo& b : m.blendshapes) {
      if (b.group == schema::BlendshapeGroup::kExpression) chosen.insert(b.name);
    }
  }
  for (const auto& [name, w] : held) {
    if (!m.find_blendshape(name)) return invalid("held." + name, "template \"" + m.id + "\" has no blendshape of that name");
    if (!std::isfinite(w)) return invalid("held." + name, "not finite");
    if (chosen.count(name)) return invalid("held." + name, "also solved for: a shape is either held or solved");
  }

  ExpressionBasis out;
  out.held = held;
  Result<Eigen::MatrixX3d> base = evaluate_shape(t, held);
  if (!base) return base.error();
  out.base = std::move(base).value();
  for (const schema::BlendshapeInfo& b : m.blendshapes) {
    if (chosen.count(b.name)) out.names.push_back(b.name);
  }
  const Eigen::Index k = static_cast<Eigen::Index>(out.names.size());
  out.dx = Eigen::MatrixXd::Zero(n, k);
  out.dy = Eigen::MatrixXd::Zero(n, k);
  out.dz = Eigen::MatrixXd::Zero(n, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const std::string& name = out.names[static_cast<std::size_t>(j)];
    const schema::BlendshapeInfo* info = m.find_blendshape(name);
    for (const auto& [part, c] : info->combination) {
      if (chosen.count(part)) {
        return invalid("shapes", "\"" + name + "\" is a combination of \"" + part + "\", which is also solved for: the two are not separable");
      }
    }
    Result<Weights> parts = expand_weights(t, {{name, 1.0}});
    if (!parts) return parts.error();
    for (const auto& [part, c] : *parts) {
      const Morph* morph = t.find_morph(part);
      if (!morph || morph->deltas.rows() != n) return invalid("template.morphs." + part, "missing, or not N x 3 (validate(template) fails)");
      out.dx.col(j) += c * morph->deltas.col(0);
      out.dy.col(j) += c * morph->deltas.col(1);
      out.dz.col(j) += c * morph->deltas.col(2);
    }
  }
  return out;
}

std::vector<schema::NamedWeight> ExpressionFit::named_weights() const {
  std::vector<schema::NamedWeight> out;
  out.reserve(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) out.push_back({names[k], static_cast<float>(values(static_cast<Eigen::Index>(k)))});
  return out;
}

Result<ExpressionFit> solve_expression_weights(const ExpressionBasis& basis, const Eigen::MatrixX2d& landmarks, const schema::Pose& pose,
                                               const schema::Camera& camera, const ExpressionOptions& options) {
  if (Status s = validate_solve(basis, landmarks, pose, camera, options); !s) return s.error();
  Result<std::vector<int>> chosen = chosen_vertices(basis.vertex_count(), options);
  if (!chosen) return chosen.error();
  const std::vector<int>& idx = *chosen;
  const Eigen::Index p = static_cast<Eigen::Index>(idx.size()), k = basis.shape_count();
  for (const int v : idx) {
    if (!landmarks.row(v).allFinite()) return invalid("landmarks[" + std::to_string(v) + "]", "not finite");
  }
  Frame fr{basis, idx, pose.scale * pose.rotation.normalized().toRotationMatrix(), pose.translation, landmarks(idx, Eigen::all)};
  fr.pinhole = camera.model == schema::CameraModel::kPinhole;
  fr.f = camera.focal_px;
  fr.cx = camera.principal_px.x();
  fr.cy = camera.principal_px.y();
  fr.ridge2 = options.ridge_px * options.ridge_px;

  ExpressionFit out;
  out.names = basis.names;
  out.points = static_cast<int>(p);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(k);
  if (options.initial.size() == k) x = options.initial.cwiseMax(0.0).cwiseMin(options.upper);
  State st = evaluate(fr, x);
  if (fr.pinhole) {
    // At the start shape (the held shape for a cold start) every chosen vertex must be in front.
    for (Eigen::Index j = 0; j < p; ++j) {
      if (!(st.c(j, 2) < 0)) {
        return invalid("pose", "vertex " + std::to_string(idx[static_cast<std::size_t>(j)]) +
                                   " is at or behind the camera (c.z = " + std::to_string(st.c(j, 2)) + "; the camera looks down -Z)");
      }
    }
  }
  out.initial_rms_px = std::sqrt(st.data_cost / static_cast<double>(p));

  for (int it = 0; it < options.max_iterations && k > 0; ++it) {
    // Minimise |r + J (x' - x)|^2 + ridge^2 |x'|^2 over the box:
    // (J^T J + ridge^2 I) x' = J^T J x - J^T r, a bounded quadratic in x'.
    NormalEquations ne = normal_equations(fr, st);
    const Eigen::VectorXd g = ne.jtj * x - ne.jtr;
    const double eps = 1e-12 * std::max(1.0, ne.jtj.trace() / static_cast<double>(k));  // keeps A_FF definite
    ne.jtj.diagonal().array() += fr.ridge2 + eps;
    const BoxQpSolution qp = solve_box_qp(ne.jtj, g, options.upper, x);
    out.active_set_steps += qp.steps;
    ++out.iterations;

    // Accept the step, halving it while the true cost rises (rare: the divide is mild).
    Eigen::VectorXd step = qp.x - x;
    State next = evaluate(fr, qp.x);
    for (int h = 0; h < 8 && next.cost > st.cost; ++h) {
      step *= 0.5;
      next = evaluate(fr, x + step);
    }
    if (next.cost > st.cost) break;  // no descent left: x is the answer
    x += step;
    st = std::move(next);
    // Weak perspective: the problem is exactly this quadratic, solved.
    if (!fr.pinhole || step.cwiseAbs().maxCoeff() <= options.tolerance) break;
  }

  out.values = x;
  out.rms_px = std::sqrt(st.data_cost / static_cast<double>(p));
  for (Eigen::Index j = 0; j < k; ++j) out.weights[out.names[static_cast<std::size_t>(j)]] = x(j);
  return out;
}

Result<ExpressionFit> solve_expression_weights(const FaceTemplate& t, const Weights& held, const Eigen::MatrixX2d& landmarks,
                                               const schema::Pose& pose, const schema::Camera& camera, const ExpressionOptions& options) {
  Result<ExpressionBasis> basis = make_expression_basis(t, held);
  if (!basis) return basis.error();
  return solve_expression_weights(*basis, landmarks, pose, camera, options);
}

}  // namespace avateer::face
