#include "avateer/data_schema/landmark_packing.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace avateer::schema {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "", field, what); }

double step_of(float extent, int bits) { return bits == 0 ? 0.0 : static_cast<double>(extent) / static_cast<double>((std::uint64_t{1} << bits) - 1); }

std::uint64_t quantise(double v, float origin, double step, int bits) {
  if (bits == 0) return 0;
  const double maxq = static_cast<double>((std::uint64_t{1} << bits) - 1);
  const double q = std::round((v - static_cast<double>(origin)) / step);
  return static_cast<std::uint64_t>(std::clamp(q, 0.0, maxq));
}

// Fewest bits for one axis whose decoded RMS error is at most max_rms. Uniform quantisation has an
// RMS error of about step / sqrt(12); the search starts two bits below that estimate and walks up,
// measuring the real error of each candidate.
Result<int> choose_bits(const Eigen::VectorXd& v, float origin, float extent, double max_rms, double* rms_out) {
  const double n = static_cast<double>(v.size());
  const double levels = static_cast<double>(extent) / (std::sqrt(12.0) * max_rms) + 1.0;
  const int estimate = levels > 1 ? static_cast<int>(std::ceil(std::log2(levels))) : 0;
  for (int bits = std::max(0, estimate - 2); bits <= 32; ++bits) {
    const double step = step_of(extent, bits);
    double sum = 0;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const double d = static_cast<double>(origin) + static_cast<double>(quantise(v[i], origin, step, bits)) * step - v[i];
      sum += d * d;
    }
    const double rms = std::sqrt(sum / n);
    if (rms <= max_rms) {
      *rms_out = rms;
      return bits;
    }
  }
  return invalid("landmarks", "cannot reach the RMS target with 32 bits");
}

// LSB-first bit packing through a 64-bit accumulator.
class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void put(std::uint64_t v, int bits) {
    if (bits == 0) return;
    acc_ |= (v & ((std::uint64_t{1} << bits) - 1)) << filled_;  // bits <= 32, filled_ < 8
    filled_ += bits;
    while (filled_ >= 8) {
      out_.push_back(static_cast<std::uint8_t>(acc_));
      acc_ >>= 8;
      filled_ -= 8;
    }
  }
  void flush() {
    if (filled_ > 0) out_.push_back(static_cast<std::uint8_t>(acc_));
    acc_ = 0;
    filled_ = 0;
  }

 private:
  std::vector<std::uint8_t>& out_;
  std::uint64_t acc_ = 0;
  int filled_ = 0;
};

class BitReader {
 public:
  explicit BitReader(const std::vector<std::uint8_t>& in) : in_(in) {}
  // Bits left to read.
  std::uint64_t left() const { return (in_.size() - pos_) * 8 + static_cast<std::uint64_t>(filled_); }
  // The remaining bits are all zero (the padding of the last byte).
  bool rest_is_zero() const { return acc_ == 0 && pos_ == in_.size(); }
  // Requires: the caller checked that the data holds every bit it will ask for.
  std::uint64_t get(int bits) {
    if (bits == 0) return 0;
    while (filled_ < bits) {
      acc_ |= static_cast<std::uint64_t>(in_[pos_++]) << filled_;
      filled_ += 8;
    }
    const std::uint64_t v = acc_ & ((std::uint64_t{1} << bits) - 1);
    acc_ >>= bits;
    filled_ -= bits;
    return v;
  }

 private:
  const std::vector<std::uint8_t>& in_;
  std::size_t pos_ = 0;
  std::uint64_t acc_ = 0;
  int filled_ = 0;
};

// The prediction of q_i from the values before it: order 1, the previous value; order 2, the line
// through the two previous values (the first values fall back to lower orders, q_(-1) = 0).
std::int64_t predict(const std::vector<std::int64_t>& q, std::size_t i, int order) {
  if (i == 0) return 0;
  if (order == 1 || i == 1) return q[i - 1];
  return 2 * q[i - 1] - q[i - 2];
}

std::uint64_t zigzag(std::int64_t d) { return d >= 0 ? static_cast<std::uint64_t>(d) << 1 : (static_cast<std::uint64_t>(-(d + 1)) << 1) | 1u; }
std::int64_t unzigzag(std::uint64_t z) { return (z & 1u) ? -static_cast<std::int64_t>(z >> 1) - 1 : static_cast<std::int64_t>(z >> 1); }

// Bits of one zigzagged difference in the Rice code of parameter k (escape included).
std::uint64_t rice_cost(std::uint64_t z, int k, int bits) {
  const std::uint64_t quotient = z >> k;
  if (quotient >= static_cast<std::uint64_t>(kRiceEscape)) return static_cast<std::uint64_t>(kRiceEscape + bits + 2);
  return quotient + 1 + static_cast<std::uint64_t>(k);
}

void put_rice(BitWriter& w, std::uint64_t z, int k, int bits) {
  const std::uint64_t quotient = z >> k;
  if (quotient >= static_cast<std::uint64_t>(kRiceEscape)) {
    for (int i = 0; i < kRiceEscape; ++i) w.put(1, 1);
    w.put(z, bits + 2);
    return;
  }
  for (std::uint64_t i = 0; i < quotient; ++i) w.put(1, 1);
  w.put(0, 1);
  w.put(z & ((std::uint64_t{1} << k) - 1), k);
}

// One zigzagged difference; fails when the data ends first.
Result<std::uint64_t> get_rice(BitReader& r, int k, int bits) {
  std::uint64_t quotient = 0;
  for (;;) {
    if (r.left() < 1) return invalid("landmarks.data", "the delta-Rice code ends inside a value");
    if (r.get(1) == 0) break;
    if (++quotient == static_cast<std::uint64_t>(kRiceEscape)) {
      if (r.left() < static_cast<std::uint64_t>(bits + 2)) return invalid("landmarks.data", "the delta-Rice code ends inside an escaped value");
      return r.get(bits + 2);
    }
  }
  if (r.left() < static_cast<std::uint64_t>(k)) return invalid("landmarks.data", "the delta-Rice code ends inside a value");
  return (quotient << k) | r.get(k);
}

}  // namespace

Result<PackedLandmarks> pack_landmarks(const Eigen::MatrixX2d& points, double max_rms_px, PackingReport* report) {
  const Eigen::Index n = points.rows();
  if (n < 1 || n > kMaxPackedLandmarks)
    return invalid("landmarks", "expected 1.." + std::to_string(kMaxPackedLandmarks) + " landmarks, found " + std::to_string(n));
  if (!(max_rms_px > 0) || !std::isfinite(max_rms_px)) return invalid("max_rms_px", "expected a finite number > 0");
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int c = 0; c < 2; ++c) {
      if (!std::isfinite(points(i, c)) || std::abs(points(i, c)) > kMaxLandmarkCoordinate) {
        return invalid("landmarks[" + std::to_string(i) + "]", "coordinate is not finite or beyond 1e6 px");
      }
    }
  }
  PackedLandmarks p;
  p.count = static_cast<std::uint32_t>(n);
  double rms[2] = {0, 0};
  int bits[2] = {0, 0};
  for (int c = 0; c < 2; ++c) {
    const Eigen::VectorXd v = points.col(c);
    // The float origin is rounded down, and the extent up, so the box covers every value.
    float origin = static_cast<float>(v.minCoeff());
    if (static_cast<double>(origin) > v.minCoeff()) origin = std::nextafter(origin, -INFINITY);
    float extent = static_cast<float>(v.maxCoeff() - static_cast<double>(origin));
    if (static_cast<double>(origin) + static_cast<double>(extent) < v.maxCoeff()) extent = std::nextafter(extent, INFINITY);
    auto b = choose_bits(v, origin, extent, max_rms_px, &rms[c]);
    if (!b) return b.error();
    bits[c] = *b;
    // The fewest bits usually leave the error well under the target. A larger box at the same bits
    // spends that margin on a coarser step, whose smaller q's cost less in the delta-Rice codings:
    // the largest box (up to 1.5 times) whose measured error is still within the target.
    if (bits[c] > 0) {
      for (double m = 1.5; m > 1.0; m -= 0.025) {
        const float wider = static_cast<float>(static_cast<double>(extent) * m);
        if (static_cast<double>(origin) + static_cast<double>(wider) > kMaxLandmarkCoordinate) continue;
        const double step = step_of(wider, bits[c]);
        double sum = 0;
        for (Eigen::Index i = 0; i < v.size(); ++i) {
          const double d = static_cast<double>(origin) + static_cast<double>(quantise(v[i], origin, step, bits[c])) * step - v[i];
          sum += d * d;
        }
        const double r = std::sqrt(sum / static_cast<double>(v.size()));
        if (r <= max_rms_px) {
          extent = wider;
          rms[c] = r;
          break;
        }
      }
    }
    (c == 0 ? p.origin_x : p.origin_y) = origin;
    (c == 0 ? p.extent_x : p.extent_y) = extent;
  }
  p.bits_x = static_cast<std::uint8_t>(bits[0]);
  p.bits_y = static_cast<std::uint8_t>(bits[1]);
  const double sx = step_of(p.extent_x, bits[0]), sy = step_of(p.extent_y, bits[1]);
  std::vector<std::uint64_t> q[2];
  for (Eigen::Index i = 0; i < n; ++i) {
    q[0].push_back(quantise(points(i, 0), p.origin_x, sx, bits[0]));
    q[1].push_back(quantise(points(i, 1), p.origin_y, sy, bits[1]));
  }
  // The predictor order and Rice parameters with the fewest bits, and whether they beat fixed width.
  std::vector<std::int64_t> qi[2];
  for (int c = 0; c < 2; ++c) qi[c].assign(q[c].begin(), q[c].end());
  std::uint64_t rice_bits = UINT64_MAX;
  int best_order = 1, best_k[2] = {0, 0};
  for (int order = 1; order <= 2; ++order) {
    std::uint64_t total = 0;
    int ks[2] = {0, 0};
    for (int c = 0; c < 2; ++c) {
      std::uint64_t best = UINT64_MAX;
      for (int k = 0; k <= bits[c]; ++k) {
        std::uint64_t cost = 0;
        for (std::size_t i = 0; i < qi[c].size(); ++i) cost += rice_cost(zigzag(qi[c][i] - predict(qi[c], i, order)), k, bits[c]);
        if (cost < best) {
          best = cost;
          ks[c] = k;
        }
      }
      total += best;
    }
    if (total < rice_bits) {
      rice_bits = total;
      best_order = order;
      best_k[0] = ks[0];
      best_k[1] = ks[1];
    }
  }
  BitWriter w(p.data);
  // The coding's three extra fields cost about 8 bytes in a FaceFrame: worth it only beyond that.
  if (rice_bits + 64 < static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(bits[0] + bits[1])) {
    p.coding = best_order == 1 ? LandmarkCoding::kDeltaRice : LandmarkCoding::kDelta2Rice;
    p.rice_k_x = static_cast<std::uint8_t>(best_k[0]);
    p.rice_k_y = static_cast<std::uint8_t>(best_k[1]);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (int c = 0; c < 2; ++c) {
        const std::size_t j = static_cast<std::size_t>(i);
        put_rice(w, zigzag(qi[c][j] - predict(qi[c], j, best_order)), best_k[c], bits[c]);
      }
    }
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      w.put(q[0][static_cast<std::size_t>(i)], bits[0]);
      w.put(q[1][static_cast<std::size_t>(i)], bits[1]);
    }
  }
  w.flush();
  if (report) {
    auto back = unpack_landmarks(p);
    report->rms_x = rms[0];
    report->rms_y = rms[1];
    if (!back) return back.error();  // a packing its own reader refuses is a bug: say so, never send it
    report->max_error = (back.value() - points).cwiseAbs().maxCoeff();
  }
  return p;
}

namespace {

// The delta-Rice data of a header unpack_landmarks() has checked.
Result<Eigen::MatrixX2d> unpack_delta_rice(const PackedLandmarks& p) {
  if (p.rice_k_x > p.bits_x || p.rice_k_y > p.bits_y) return invalid("landmarks.rice_k", "expected at most the axis's bits");
  // Every value costs at least one bit: a short buffer is refused before any work.
  if (p.data.size() * 8 < 2ull * p.count) return invalid("landmarks.data", "too short for " + std::to_string(p.count) + " landmarks");
  Eigen::MatrixX2d out(p.count, 2);
  const double step[2] = {step_of(p.extent_x, p.bits_x), step_of(p.extent_y, p.bits_y)};
  const float origin[2] = {p.origin_x, p.origin_y};
  const int bits[2] = {p.bits_x, p.bits_y}, k[2] = {p.rice_k_x, p.rice_k_y};
  const int order = p.coding == LandmarkCoding::kDeltaRice ? 1 : 2;
  std::vector<std::int64_t> q[2];
  q[0].reserve(p.count);
  q[1].reserve(p.count);
  BitReader r(p.data);
  for (std::uint32_t i = 0; i < p.count; ++i) {
    for (int c = 0; c < 2; ++c) {
      auto z = get_rice(r, k[c], bits[c]);
      if (!z) return z.error();
      if (*z > (std::uint64_t{1} << 34)) return invalid("landmarks.data", "a difference beyond the axis's range at landmark " + std::to_string(i));
      // Every decoded value is inside [0, 2^bits), so predictions stay within a few times that.
      const std::int64_t v = predict(q[c], i, order) + unzigzag(*z);
      if (v < 0 || v > static_cast<std::int64_t>((std::uint64_t{1} << bits[c]) - 1)) {
        return invalid("landmarks.data", "landmark " + std::to_string(i) + " decodes outside its box");
      }
      q[c].push_back(v);
      out(i, c) = static_cast<double>(origin[c]) + static_cast<double>(v) * step[c];
    }
  }
  if (r.left() >= 8 || !r.rest_is_zero()) return invalid("landmarks.data", "bytes after the last landmark's code");
  return out;
}

}  // namespace

Result<Eigen::MatrixX2d> unpack_landmarks(const PackedLandmarks& p) {
  if (p.count < 1 || p.count > kMaxPackedLandmarks)
    return invalid("landmarks.count", "expected 1.." + std::to_string(kMaxPackedLandmarks) + ", found " + std::to_string(p.count));
  if (p.bits_x > 32 || p.bits_y > 32) return invalid("landmarks.bits", "expected at most 32 bits per coordinate");
  for (float v : {p.origin_x, p.origin_y}) {
    if (!std::isfinite(v) || std::abs(v) > kMaxLandmarkCoordinate) return invalid("landmarks.origin", "not finite or beyond 1e6 px");
  }
  for (float v : {p.extent_x, p.extent_y}) {
    if (!std::isfinite(v) || v < 0 || v > 2 * kMaxLandmarkCoordinate) return invalid("landmarks.extent", "expected a finite number in [0, 2e6]");
  }
  if (static_cast<double>(p.origin_x) + p.extent_x > kMaxLandmarkCoordinate ||
      static_cast<double>(p.origin_y) + p.extent_y > kMaxLandmarkCoordinate) {
    return invalid("landmarks.extent", "the box reaches beyond 1e6 px");
  }
  if (p.coding == LandmarkCoding::kDeltaRice || p.coding == LandmarkCoding::kDelta2Rice) return unpack_delta_rice(p);
  if (p.coding != LandmarkCoding::kFixed) {
    return invalid("landmarks.coding", "expected 0 (fixed), 1 or 2 (delta-Rice), found " + std::to_string(static_cast<int>(p.coding)));
  }
  const std::uint64_t total_bits = static_cast<std::uint64_t>(p.count) * (p.bits_x + p.bits_y);
  const std::uint64_t expected = (total_bits + 7) / 8;
  if (p.data.size() != expected) {
    return invalid("landmarks.data", "expected " + std::to_string(expected) + " bytes for " + std::to_string(p.count) + " landmarks at " +
                                         std::to_string(p.bits_x) + "+" + std::to_string(p.bits_y) + " bits, found " + std::to_string(p.data.size()));
  }
  Eigen::MatrixX2d out(p.count, 2);
  const double sx = step_of(p.extent_x, p.bits_x), sy = step_of(p.extent_y, p.bits_y);
  BitReader r(p.data);
  for (std::uint32_t i = 0; i < p.count; ++i) {
    out(i, 0) = static_cast<double>(p.origin_x) + static_cast<double>(r.get(p.bits_x)) * sx;
    out(i, 1) = static_cast<double>(p.origin_y) + static_cast<double>(r.get(p.bits_y)) * sy;
  }
  return out;
}

}  // namespace avateer::schema
