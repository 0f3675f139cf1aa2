#include "avateer/data_schema/ibug_pts.h"

#include <vector>

#include "avateer/data_schema/files.h"
#include "text_util.h"

namespace avateer::schema {
namespace {

using detail::excerpt;
using detail::trim;

// Splits text into lines (LF or CRLF), remembering 1-based line numbers for messages.
struct Line {
  int number;
  std::string_view text;
};

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  int number = 1;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    lines.push_back({number++, trim(text.substr(start, end - start))});
    start = end + 1;
  }
  return lines;
}

Error invalid(const std::string& source, int line, const std::string& field, const std::string& what, ErrorKind kind = ErrorKind::kInvalid) {
  return Error(kind, source, "line " + std::to_string(line) + ": " + field, what);
}

// "key: value" → value, when the line starts with key.
std::optional<std::string_view> header_value(std::string_view line, std::string_view key) {
  if (line.substr(0, key.size()) != key) return std::nullopt;
  std::string_view rest = trim(line.substr(key.size()));
  if (rest.empty() || rest.front() != ':') return std::nullopt;
  return trim(rest.substr(1));
}

}  // namespace

Result<Eigen::MatrixX2d> parse_pts(std::string_view text, const std::string& source) {
  const std::vector<Line> all = split_lines(text);
  std::vector<Line> lines;
  for (const Line& l : all) {
    if (!l.text.empty()) lines.push_back(l);
  }
  if (lines.empty()) return Error(ErrorKind::kParse, source, "version", "empty file, expected a 'version: 1' header");
  std::size_t k = 0;

  // version: 1 | 1.0
  const auto version = header_value(lines[k].text, "version");
  if (!version) {
    return invalid(source, lines[k].number, "version", "expected 'version: 1', found " + excerpt(lines[k].text), ErrorKind::kParse);
  }
  if (*version != "1" && *version != "1.0") {
    return invalid(source, lines[k].number, "version", "this reader knows version 1, found " + excerpt(*version), ErrorKind::kVersion);
  }
  if (++k >= lines.size()) return Error(ErrorKind::kParse, source, "n_points", "truncated after the version line");

  // n_points: N
  const auto count_text = header_value(lines[k].text, "n_points");
  if (!count_text) {
    return invalid(source, lines[k].number, "n_points", "expected 'n_points: N', found " + excerpt(lines[k].text), ErrorKind::kParse);
  }
  const auto count = detail::parse_int(*count_text, 1, kMaxPtsPoints);
  if (!count) {
    return invalid(source, lines[k].number, "n_points",
                   "expected an integer from 1 to " + std::to_string(kMaxPtsPoints) + ", found " + excerpt(*count_text));
  }
  if (++k >= lines.size() || lines[k].text != "{") {
    return Error(ErrorKind::kParse, source, k < lines.size() ? "line " + std::to_string(lines[k].number) + ": {" : "{",
                 k < lines.size() ? "expected '{', found " + excerpt(lines[k].text) : "truncated before '{'");
  }
  ++k;

  Eigen::MatrixX2d points(*count, 2);
  Eigen::Index n = 0;
  for (; k < lines.size() && lines[k].text != "}"; ++k) {
    const std::string field = "point " + std::to_string(n);
    if (n >= *count) {
      return invalid(source, lines[k].number, field, "more points than n_points = " + std::to_string(*count) + " (or a missing '}')");
    }
    const std::string_view t = lines[k].text;
    std::size_t split = 0;
    while (split < t.size() && !detail::is_space(t[split])) ++split;
    const std::string_view xs = t.substr(0, split);
    const std::string_view ys = trim(t.substr(split));
    const auto x = detail::parse_finite_double(xs);
    const auto y = detail::parse_finite_double(ys);
    if (!x) return invalid(source, lines[k].number, field + ".x", "expected a finite number, found " + excerpt(xs));
    if (!y) return invalid(source, lines[k].number, field + ".y", "expected a finite number, found " + excerpt(ys));
    points(n, 0) = *x - 1.0;  // 1-based on disk -> 0-based in memory
    points(n, 1) = *y - 1.0;
    ++n;
  }
  if (k >= lines.size()) {
    return Error(ErrorKind::kParse, source, "}", "truncated: " + std::to_string(n) + " of " + std::to_string(*count) + " points and no closing '}'");
  }
  if (n != *count) {
    return invalid(source, lines[k].number, "n_points", "header says " + std::to_string(*count) + " points, found " + std::to_string(n));
  }
  if (k + 1 < lines.size()) {
    return invalid(source, lines[k + 1].number, "after '}'", "unexpected content " + excerpt(lines[k + 1].text), ErrorKind::kParse);
  }
  return points;
}

Result<Eigen::MatrixX2d> read_pts(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxTextFileBytes);
  if (!text) return text.error();
  return parse_pts(text.value(), path.string());
}

Result<std::string> format_pts(const Eigen::MatrixX2d& points) {
  if (points.rows() < 1 || points.rows() > kMaxPtsPoints) {
    return Error(ErrorKind::kInvalid, "", "n_points",
                 "expected 1 to " + std::to_string(kMaxPtsPoints) + " points, found " + std::to_string(points.rows()));
  }
  std::string out = "version: 1\nn_points: " + std::to_string(points.rows()) + "\n{\n";
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (!std::isfinite(points(i, 0)) || !std::isfinite(points(i, 1))) {
      return Error(ErrorKind::kInvalid, "", "point " + std::to_string(i), "coordinate is not finite");
    }
    out += detail::format_double(points(i, 0) + 1.0);  // 0-based in memory -> 1-based on disk
    out += ' ';
    out += detail::format_double(points(i, 1) + 1.0);
    out += '\n';
  }
  out += "}\n";
  return out;
}

Status write_pts(const std::filesystem::path& path, const Eigen::MatrixX2d& points) {
  auto text = format_pts(points);
  if (!text) return text.error().with_source(path.string());
  return write_file_atomic(path, text.value());
}

}  // namespace avateer::schema
