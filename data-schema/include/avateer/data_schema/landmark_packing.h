// avateer/data_schema/landmark_packing.h — the bit-packed landmarks of a FaceFrame.
//
// Each axis is quantised uniformly inside the landmarks' bounding box with the fewest bits (0..32)
// that keep that axis's RMS error at or below max_rms_px (the error is measured on the actual
// decoded values, not estimated). For a 300 px face that is 11 bits per coordinate.
//   step_a = extent_a / (2^bits_a - 1),   decoded = origin_a + q * step_a
// Bits are packed least-significant first: landmark 0's q_x, then its q_y, then landmark 1's, ...
// Two codings of the same q's; pack_landmarks() keeps the shorter:
//   kFixed      every q in bits_a bits;
//   kDeltaRice  every q as d = q_i - q_(i-1) (q_(-1) = 0), zigzagged (z = 2d or -2d - 1), in a
//               Rice code of parameter k_a: z >> k_a ones, a zero, then the low k_a bits of z. A
//               quotient of kRiceEscape or more is written as kRiceEscape ones followed by z in
//               bits_a + 2 bits (a second-order residual reaches +-2 (2^bits - 1)), so no value
//               costs more than kRiceEscape + 34 bits to read.
//   kDelta2Rice the same, with d = q_i - (2 q_(i-1) - q_(i-2)): the line through the two previous
//               values predicts q_i (q_1 is predicted by q_0, q_0 by 0).
//               Neighbouring template vertices lie close together and evenly spaced along the
//               template's rows, so the differences are small.
// Coordinates: pixels, x right, y down, 0-based pixel centres.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::uint32_t kMaxPackedLandmarks = 100000;
inline constexpr double kMaxLandmarkCoordinate = 1e6;  // |x|, |y| in pixels
inline constexpr int kRiceEscape = 24;

enum class LandmarkCoding : std::uint8_t { kFixed = 0, kDeltaRice = 1, kDelta2Rice = 2 };

struct PackedLandmarks {
  std::uint32_t count = 0;
  float origin_x = 0, origin_y = 0;
  float extent_x = 0, extent_y = 0;
  std::uint8_t bits_x = 0, bits_y = 0;
  LandmarkCoding coding = LandmarkCoding::kFixed;
  std::uint8_t rice_k_x = 0, rice_k_y = 0;  // kDeltaRice: 0..bits_a
  // kFixed: exactly ceil(count * (bits_x + bits_y) / 8) bytes; kDeltaRice: the code, padded with
  // zero bits to a whole byte (no byte more).
  std::vector<std::uint8_t> data;
  bool operator==(const PackedLandmarks&) const = default;
};

struct PackingReport {
  double rms_x = 0, rms_y = 0;  // RMS error after decoding, pixels
  double max_error = 0;         // largest absolute coordinate error, pixels
};

// Packs N x 2 landmarks. Fails (kInvalid) on N = 0 or N > kMaxPackedLandmarks, non-finite or
// out-of-range coordinates, or when even 32 bits cannot reach max_rms_px.
Result<PackedLandmarks> pack_landmarks(const Eigen::MatrixX2d& points, double max_rms_px = 0.05, PackingReport* report = nullptr);

// Unpacks, validating every field (count, bits, the exact data length, finite origin and extent).
Result<Eigen::MatrixX2d> unpack_landmarks(const PackedLandmarks& packed);

}  // namespace avateer::schema
