// avateer/data_schema/ibug_pts.h — the iBUG .pts landmark format (300-W, HELEN, LFPW, 300-VW).
//
// On disk (see docs/ibug-pts.md):
//     version: 1          (also accepted: "version: 1.0")
//     n_points: 68        (any count from 1 to kMaxPtsPoints)
//     {
//     x y                 (one point per line, floating point)
//     ...
//     }
// Line endings may be LF or CRLF. Coordinates on disk are 1-BASED (300-W convention: the centre of
// the top-left pixel is (1, 1)). In memory, everywhere in avateer, pixel centres are 0-BASED: the
// reader subtracts 1 and the writer adds 1, and nothing else converts.
//
//   Result<Eigen::MatrixX2d> p = read_pts("helen/18489332_4.pts");   // N x 2, 0-based pixels
//   Status s = write_pts("out.pts", p.value());
//
// Round trip: read_pts(write_pts(p)) equals p to within one ulp of (x + 1): the writer prints the
// shortest decimal that reads back as the same double x + 1.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr int kMaxPtsPoints = 100000;  // far above any dense scheme (500-5000 points)

// Parses .pts text. `source` names the input in errors (a file path, or "<memory>").
// Returns N x 2 points in 0-based pixels. Fails (kParse / kInvalid / kVersion / kTooLarge) on a
// missing or malformed header, a version other than 1, a count that differs from n_points, a
// non-finite or non-numeric coordinate, or anything after the closing brace.
Result<Eigen::MatrixX2d> parse_pts(std::string_view text, const std::string& source);

// Reads a .pts file (limit: kMaxTextFileBytes).
Result<Eigen::MatrixX2d> read_pts(const std::filesystem::path& path);

// Formats N x 2 points (0-based pixels) as .pts text with LF endings. Fails (kInvalid) on an empty
// set, more than kMaxPtsPoints points, or a non-finite coordinate.
Result<std::string> format_pts(const Eigen::MatrixX2d& points);

// Writes a .pts file atomically.
Status write_pts(const std::filesystem::path& path, const Eigen::MatrixX2d& points);

}  // namespace avateer::schema
