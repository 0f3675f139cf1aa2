// Step 2 of the search: conform a suggested shape to the shape model (search.h).
#include <algorithm>
#include <cmath>
#include <string>

#include "avateer/asm_core/search.h"
#include "search_conform.h"

namespace avateer::asm_core::detail {

void apply_similarity(const numerics::Similarity2d& s, const Eigen::VectorXd& in, Eigen::VectorXd& out) {
  const Eigen::Index n = in.size() / 2;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = in[2 * i], y = in[2 * i + 1];
    out[2 * i] = s.a * x - s.b * y + s.t.x();
    out[2 * i + 1] = s.b * x + s.a * y + s.t.y();
  }
}

bool conform(const ConformInputs& in, const Eigen::VectorXd& suggested, int rounds, ConformBuffers& io) {
  const ShapeModel& model = *in.model;
  const Eigen::Index n = model.mean.size() / 2;
  bool ok = true;
  for (int round = 0; round < rounds; ++round) {
    io.model_xy.noalias() = model.eigenvectors * io.b;
    io.model_xy += model.mean;
    numerics::Similarity2d pose;
    if (!numerics::fit_similarity_2d_interleaved(io.model_xy, suggested, *in.weights, pose)) {
      ok = false;
      break;
    }
    io.pose = pose;
    apply_similarity(pose.inverse(), suggested, io.local);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double w = (*in.weights)[i];
      io.residual[2 * i] = w * (io.local[2 * i] - model.mean[2 * i]);
      io.residual[2 * i + 1] = w * (io.local[2 * i + 1] - model.mean[2 * i + 1]);
    }
    io.rhs.noalias() = model.eigenvectors.transpose() * io.residual;
    if (in.uniform) {
      io.rhs /= (*in.weights)[0];
    } else {
      in.llt->solveInPlace(io.rhs);
    }
    for (Eigen::Index k = 0; k < io.rhs.size(); ++k) {
      io.b[k] = std::clamp(io.rhs[k], -(*in.limit)[k], (*in.limit)[k]);
    }
  }
  io.model_xy.noalias() = model.eigenvectors * io.b;
  io.model_xy += model.mean;
  apply_similarity(io.pose, io.model_xy, io.xy);
  return ok;
}

void prepare(const ShapeModel& model, const Eigen::VectorXd& weights, double clamp_sigmas, Eigen::VectorXd& limit, Eigen::LLT<Eigen::MatrixXd>& llt,
             bool& uniform) {
  limit = clamp_sigmas * model.eigenvalues.cwiseSqrt();
  uniform = (weights.array() == weights[0]).all();
  if (!uniform) {
    const Eigen::Index n = weights.size();
    Eigen::VectorXd w2(2 * n);
    for (Eigen::Index i = 0; i < n; ++i) w2[2 * i] = w2[2 * i + 1] = weights[i];
    const Eigen::MatrixXd normal = model.eigenvectors.transpose() * w2.asDiagonal() * model.eigenvectors;
    llt.compute(normal);
  }
}

void resize_buffers(Eigen::Index n, Eigen::Index m, ConformBuffers& io) {
  io.model_xy.resize(2 * n);
  io.local.resize(2 * n);
  io.residual.resize(2 * n);
  io.xy.resize(2 * n);
  io.rhs.resize(m);
  io.b = Eigen::VectorXd::Zero(m);
}

}  // namespace avateer::asm_core::detail

namespace avateer::asm_core {

Eigen::MatrixX2d model_shape(const ShapeModel& model, const Eigen::VectorXd& b) {
  const Eigen::VectorXd x = model.mean + model.eigenvectors * b;
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(x.data(), x.size() / 2, 2);
}

Result<Conformed> conform_to_model(const ShapeModel& model, const Eigen::MatrixX2d& suggested, const Eigen::VectorXd& weights, double clamp_sigmas,
                                   int rounds) {
  auto invalid = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "conform_to_model", field, what); };
  const Eigen::Index n = model.mean.size() / 2;
  if (n < 2 || model.eigenvectors.rows() != 2 * n || model.eigenvectors.cols() != model.eigenvalues.size()) {
    return invalid("model", "mean, eigenvectors and eigenvalues disagree in size");
  }
  if (suggested.rows() != n) return invalid("suggested", "expected " + std::to_string(n) + " points, found " + std::to_string(suggested.rows()));
  if (!suggested.allFinite()) return invalid("suggested", "non-finite coordinate");
  const Eigen::VectorXd w = weights.size() == 0 ? Eigen::VectorXd::Ones(n) : weights;
  if (w.size() != n || !(w.array() > 0).all()) return invalid("weights", "expected " + std::to_string(n) + " values > 0");
  if (!(clamp_sigmas > 0)) return invalid("clamp_sigmas", "expected > 0, found " + std::to_string(clamp_sigmas));
  if (rounds < 1) return invalid("rounds", "expected >= 1, found " + std::to_string(rounds));
  Eigen::VectorXd limit;
  Eigen::LLT<Eigen::MatrixXd> llt;
  bool uniform = true;
  detail::prepare(model, w, clamp_sigmas, limit, llt, uniform);
  detail::ConformBuffers buf;
  detail::resize_buffers(n, model.mode_count(), buf);
  Eigen::VectorXd y(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) y[2 * i] = suggested(i, 0), y[2 * i + 1] = suggested(i, 1);
  const detail::ConformInputs in{&model, &w, &limit, &llt, uniform};
  if (!detail::conform(in, y, rounds, buf)) return invalid("suggested", "all points coincide (zero size)");
  Conformed c;
  c.shape = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(buf.xy.data(), n, 2);
  c.b = buf.b;
  c.pose = buf.pose;
  return c;
}

}  // namespace avateer::asm_core
