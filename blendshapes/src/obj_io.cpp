// OBJ reading and writing (obj_io.h). Two passes over the text: the first counts statements and
// triangles so that every limit is checked before anything is allocated, the second parses.
#include "avateer/blendshapes/obj_io.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <vector>

#include "avateer/data_schema/files.h"

namespace avateer::face {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The statements the reader skips, and those it knows but refuses.
constexpr std::array<std::string_view, 5> kIgnored = {"o", "g", "s", "usemtl", "mtllib"};
constexpr std::array<std::string_view, 14> kUnsupported = {"l",    "p",     "vp",   "cstype", "deg",  "bmat", "step",
                                                           "curv", "curv2", "surf", "parm",   "trim", "hole", "end"};

template <std::size_t K>
bool one_of(std::string_view s, const std::array<std::string_view, K>& set) {
  for (std::string_view e : set) {
    if (s == e) return true;
  }
  return false;
}

// One line split into whitespace-separated tokens, comment removed. Tokens view the text.
struct Line {
  int number = 0;  // 1-based
  std::vector<std::string_view> tokens;
};

// Walks the text line by line.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  bool next(Line& line) {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view s = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    line.number = ++number_;
    line.tokens.clear();
    if (std::size_t hash = s.find('#'); hash != std::string_view::npos) s = s.substr(0, hash);
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && is_space(s[i])) ++i;
      std::size_t j = i;
      while (j < s.size() && !is_space(s[j])) ++j;
      if (j > i) line.tokens.push_back(s.substr(i, j - i));
      i = j;
    }
    return true;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

std::string quoted(std::string_view s) {
  constexpr std::size_t kShown = 40;
  std::string out = "\"";
  for (char c : s.substr(0, kShown)) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  if (s.size() > kShown) out += "...";
  return out + "\"";
}

// The corner form of a face: which indices each corner carries.
struct CornerForm {
  bool uv = false;
  bool normal = false;
  bool operator==(const CornerForm&) const = default;
};

std::string form_name(CornerForm f) {
  if (f.uv && f.normal) return "v/vt/vn";
  if (f.uv) return "v/vt";
  if (f.normal) return "v//vn";
  return "v";
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& source, const ObjReadOptions& options) : text_(text), source_(source), options_(options) {}

  Result<ObjMesh> run() {
    if (text_.size() > options_.max_bytes) {
      return Error(ErrorKind::kTooLarge, source_, "",
                   std::to_string(text_.size()) + " bytes, over the limit of " + std::to_string(options_.max_bytes));
    }
    if (Status s = count(); !s) return s.error();
    if (Status s = parse(); !s) return s.error();
    return std::move(mesh_);
  }

 private:
  Error error(ErrorKind kind, int line, const std::string& field, const std::string& what) const {
    return Error(kind, source_, "line " + std::to_string(line) + ": " + field, what);
  }

  // Pass 1: statement counts and the triangle count, checked against the limits.
  Status count() {
    LineReader reader(text_);
    Line line;
    std::int64_t triangles = 0;
    while (reader.next(line)) {
      if (line.tokens.empty()) continue;
      const std::string_view key = line.tokens[0];
      if (key == "v") {
        ++n_v_;
      } else if (key == "vt") {
        ++n_vt_;
      } else if (key == "vn") {
        ++n_vn_;
      } else if (key == "f") {
        if (line.tokens.size() < 4) {
          return error(ErrorKind::kParse, line.number, "f",
                       "a face needs at least 3 corners, found " + std::to_string(line.tokens.size() - 1) + " (truncated face?)");
        }
        triangles += static_cast<std::int64_t>(line.tokens.size()) - 3;
      } else if (!one_of(key, kIgnored)) {
        if (one_of(key, kUnsupported)) {
          return error(ErrorKind::kUnsupported, line.number, std::string(key),
                       "OBJ statement not supported in a face mesh (only v, vt, vn, f and o, g, s, usemtl, mtllib)");
        }
        return error(ErrorKind::kParse, line.number, "statement", "unknown OBJ statement " + quoted(key));
      }
      if (Status s = check_limit(n_v_, options_.max_vertices, "v", line.number); !s) return s;
      if (Status s = check_limit(n_vt_, options_.max_uvs, "vt", line.number); !s) return s;
      if (Status s = check_limit(n_vn_, options_.max_normals, "vn", line.number); !s) return s;
      if (Status s = check_limit(triangles, options_.max_triangles, "f", line.number); !s) return s;
    }
    if (n_v_ == 0) return Error(ErrorKind::kInvalid, source_, "v", "the file has no vertices (no v lines)");
    n_f_ = triangles;
    return Ok{};
  }

  Status check_limit(std::int64_t n, int limit, const char* what, int line) const {
    if (n <= limit) return Ok{};
    return error(ErrorKind::kTooLarge, line, what,
                 std::string("more than ") + std::to_string(limit) + " " + (std::string(what) == "f" ? "triangles" : std::string(what) + " lines"));
  }

  // Pass 2.
  Status parse() {
    mesh_.positions.resize(n_v_, 3);
    mesh_.uvs.resize(n_vt_, 2);
    mesh_.normals.resize(n_vn_, 3);
    mesh_.triangles.resize(n_f_, 3);
    LineReader reader(text_);
    Line line;
    while (reader.next(line)) {
      if (line.tokens.empty()) continue;
      const std::string_view key = line.tokens[0];
      Status s = Ok{};
      if (key == "v") {
        s = parse_vertex(line);
      } else if (key == "vt") {
        s = parse_uv(line);
      } else if (key == "vn") {
        s = parse_normal(line);
      } else if (key == "f") {
        s = parse_face(line);
      }
      if (!s) return s;
    }
    if (!form_) form_ = CornerForm{};
    if (!form_->uv) mesh_.uv_triangles.resize(0, 3);
    if (!form_->normal) mesh_.normal_triangles.resize(0, 3);
    return Ok{};
  }

  Result<double> number(const Line& line, std::size_t k, const std::string& field) const {
    std::string_view t = line.tokens[k];
    if (t.size() > 1 && t[0] == '+' && t[1] != '-' && t[1] != '+') t.remove_prefix(1);
    double value = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec == std::errc::result_out_of_range) {
      return error(ErrorKind::kInvalid, line.number, field, quoted(line.tokens[k]) + " is out of the range of a double");
    }
    if (ec != std::errc() || end != t.data() + t.size()) {
      return error(ErrorKind::kParse, line.number, field, "expected a number, found " + quoted(line.tokens[k]));
    }
    if (!std::isfinite(value)) return error(ErrorKind::kInvalid, line.number, field, "not a finite number: " + quoted(line.tokens[k]));
    return value;
  }

  // Reads tokens [1, 1 + count) into out; `names` names each field.
  Status numbers(const Line& line, const char* key, const char* const* names, std::size_t count, double* out) const {
    for (std::size_t k = 0; k < count; ++k) {
      auto v = number(line, k + 1, std::string(key) + "." + names[k]);
      if (!v) return v.error();
      out[k] = *v;
    }
    return Ok{};
  }

  Status parse_vertex(const Line& line) {
    static constexpr const char* kNames[] = {"x", "y", "z", "w", "r", "g", "b"};
    const std::size_t n = line.tokens.size() - 1;
    if (n != 3 && n != 4 && n != 6 && n != 7) {
      return error(ErrorKind::kParse, line.number, "v", "expected x y z [w] or x y z r g b [a], found " + std::to_string(n) + " numbers");
    }
    std::array<double, 7> values{};
    static constexpr const char* kColourNames[] = {"x", "y", "z", "r", "g", "b", "a"};
    if (Status s = numbers(line, "v", n >= 6 ? kColourNames : kNames, n, values.data()); !s) return s;
    mesh_.positions.row(v_) << values[0], values[1], values[2];
    ++v_;
    return Ok{};
  }

  Status parse_uv(const Line& line) {
    static constexpr const char* kNames[] = {"u", "v", "w"};
    const std::size_t n = line.tokens.size() - 1;
    if (n < 1 || n > 3) return error(ErrorKind::kParse, line.number, "vt", "expected u [v [w]], found " + std::to_string(n) + " numbers");
    std::array<double, 3> values{};
    if (Status s = numbers(line, "vt", kNames, n, values.data()); !s) return s;
    mesh_.uvs.row(vt_) << values[0], values[1];
    ++vt_;
    return Ok{};
  }

  Status parse_normal(const Line& line) {
    static constexpr const char* kNames[] = {"x", "y", "z"};
    const std::size_t n = line.tokens.size() - 1;
    if (n != 3) return error(ErrorKind::kParse, line.number, "vn", "expected x y z, found " + std::to_string(n) + " numbers");
    std::array<double, 3> values{};
    if (Status s = numbers(line, "vn", kNames, n, values.data()); !s) return s;
    mesh_.normals.row(vn_) << values[0], values[1], values[2];
    ++vn_;
    return Ok{};
  }

  // One OBJ index (1-based or negative) -> 0-based. `defined` elements precede this line,
  // `total` are in the file.
  Result<int> index(const Line& line, std::string_view text, const std::string& field, int defined, int total, const char* kind) const {
    std::int64_t i = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), i);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
      return error(ErrorKind::kParse, line.number, field, "expected an index, found " + quoted(text));
    }
    if (i == 0) return error(ErrorKind::kInvalid, line.number, field, "index 0 is invalid (OBJ indices start at 1, or count back from -1)");
    if (i > 0) {
      if (i > total) {
        return error(ErrorKind::kInvalid, line.number, field,
                     "index " + std::to_string(i) + " is out of range: the file has " + std::to_string(total) + " " + kind + " lines");
      }
      return static_cast<int>(i - 1);
    }
    if (-i > defined) {
      return error(ErrorKind::kInvalid, line.number, field,
                   "relative index " + std::to_string(i) + " is out of range: only " + std::to_string(defined) + " " + kind + " lines precede it");
    }
    return static_cast<int>(defined + i);
  }

  struct Corner {
    int v = 0, vt = 0, vn = 0;
  };

  Status parse_face(const Line& line) {
    corners_.clear();
    std::optional<CornerForm> face_form;
    for (std::size_t k = 1; k < line.tokens.size(); ++k) {
      const std::string_view t = line.tokens[k];
      const std::string f = "f[" + std::to_string(k - 1) + "]";
      std::array<std::string_view, 3> parts;
      std::size_t n_parts = 0;
      std::size_t start = 0;
      while (true) {
        const std::size_t slash = t.find('/', start);
        if (n_parts == 3) return error(ErrorKind::kParse, line.number, f, "expected v, v/vt, v//vn or v/vt/vn, found " + quoted(t));
        parts[n_parts++] = t.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
        if (slash == std::string_view::npos) break;
        start = slash + 1;
      }
      CornerForm form;
      form.uv = n_parts >= 2 && !parts[1].empty();
      form.normal = n_parts == 3;
      if (parts[0].empty() || (n_parts == 2 && parts[1].empty()) || (n_parts == 3 && parts[2].empty())) {
        return error(ErrorKind::kParse, line.number, f, "expected v, v/vt, v//vn or v/vt/vn, found " + quoted(t));
      }
      if (face_form && !(*face_form == form)) {
        return error(ErrorKind::kParse, line.number, f,
                     "corner form " + form_name(form) + " differs from the face's first corner (" + form_name(*face_form) + ")");
      }
      face_form = form;
      Corner c;
      auto v = index(line, parts[0], f + ".v", v_, n_v_, "v");
      if (!v) return v.error();
      c.v = *v;
      if (form.uv) {
        auto vt = index(line, parts[1], f + ".vt", vt_, n_vt_, "vt");
        if (!vt) return vt.error();
        c.vt = *vt;
      }
      if (form.normal) {
        auto vn = index(line, parts[2], f + ".vn", vn_, n_vn_, "vn");
        if (!vn) return vn.error();
        c.vn = *vn;
      }
      corners_.push_back(c);
    }
    if (!form_) {
      form_ = face_form;
      form_line_ = line.number;
      if (form_->uv) mesh_.uv_triangles.resize(n_f_, 3);
      if (form_->normal) mesh_.normal_triangles.resize(n_f_, 3);
    } else if (!(*form_ == *face_form)) {
      return error(ErrorKind::kInvalid, line.number, "f",
                   "this face is " + form_name(*face_form) + " but the face on line " + std::to_string(form_line_) + " is " + form_name(*form_) +
                       ": texture and normal indices must be on every face or on none");
    }
    for (std::size_t k = 1; k + 1 < corners_.size(); ++k) {
      const Corner& a = corners_[0];
      const Corner& b = corners_[k];
      const Corner& c = corners_[k + 1];
      mesh_.triangles.row(f_) << a.v, b.v, c.v;
      if (form_->uv) mesh_.uv_triangles.row(f_) << a.vt, b.vt, c.vt;
      if (form_->normal) mesh_.normal_triangles.row(f_) << a.vn, b.vn, c.vn;
      ++f_;
    }
    return Ok{};
  }

  std::string_view text_;
  const std::string& source_;
  const ObjReadOptions& options_;
  int n_v_ = 0, n_vt_ = 0, n_vn_ = 0;    // totals (pass 1)
  int n_f_ = 0;                          // triangles after fan triangulation
  int v_ = 0, vt_ = 0, vn_ = 0, f_ = 0;  // defined so far (pass 2)
  std::optional<CornerForm> form_;       // the file's corner form, from its first face
  int form_line_ = 0;
  std::vector<Corner> corners_;
  ObjMesh mesh_;
};

template <class M>
bool same(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
}

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "OBJ mesh", field, what); }

Status check_indices(const Eigen::MatrixX3i& t, Eigen::Index rows_expected, Eigen::Index n, const char* field, const char* target) {
  if (t.rows() != rows_expected) {
    return invalid(field, "expected " + std::to_string(rows_expected) + " rows (one per triangle), found " + std::to_string(t.rows()));
  }
  for (Eigen::Index r = 0; r < t.rows(); ++r) {
    for (int c = 0; c < 3; ++c) {
      if (t(r, c) < 0 || t(r, c) >= n) {
        return invalid(std::string(field) + "[" + std::to_string(r) + "][" + std::to_string(c) + "]",
                       "index " + std::to_string(t(r, c)) + " is outside 0.." + std::to_string(n - 1) + " (" + target + ")");
      }
    }
  }
  return Ok{};
}

void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  out.append(buf, r.ptr);
}

}  // namespace

bool ObjMesh::operator==(const ObjMesh& o) const {
  return same(positions, o.positions) && same(uvs, o.uvs) && same(normals, o.normals) && same(triangles, o.triangles) &&
         same(uv_triangles, o.uv_triangles) && same(normal_triangles, o.normal_triangles);
}

Result<ObjMesh> parse_obj(std::string_view text, const std::string& source, const ObjReadOptions& options) {
  return Parser(text, source, options).run();
}

Result<ObjMesh> read_obj(const std::filesystem::path& path, const ObjReadOptions& options) {
  auto text = schema::read_file(path, options.max_bytes);
  if (!text) return text.error();
  return parse_obj(*text, path.string(), options);
}

Result<std::string> format_obj(const ObjMesh& m) {
  const Eigen::Index f = m.triangles.rows();
  if (m.positions.rows() == 0) return invalid("positions", "no vertices");
  if (!m.positions.allFinite()) return invalid("positions", "non-finite coordinate");
  if (!m.uvs.allFinite()) return invalid("uvs", "non-finite coordinate");
  if (!m.normals.allFinite()) return invalid("normals", "non-finite coordinate");
  if (Status s = check_indices(m.triangles, f, m.positions.rows(), "triangles", "positions"); !s) return s.error();
  const bool uv = m.uv_triangles.rows() != 0, normal = m.normal_triangles.rows() != 0;
  if (uv) {
    if (Status s = check_indices(m.uv_triangles, f, m.uvs.rows(), "uv_triangles", "uvs"); !s) return s.error();
  }
  if (normal) {
    if (Status s = check_indices(m.normal_triangles, f, m.normals.rows(), "normal_triangles", "normals"); !s) return s.error();
  }
  std::string out = "# avateer OBJ: " + std::to_string(m.positions.rows()) + " vertices, " + std::to_string(f) + " triangles\n";
  out.reserve(out.size() + 40 * static_cast<std::size_t>(m.positions.rows() + m.uvs.rows() + m.normals.rows() + f));
  auto rows = [&out](const auto& matrix, const char* key) {
    for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
      out += key;
      for (Eigen::Index c = 0; c < matrix.cols(); ++c) {
        out += ' ';
        append_number(out, matrix(r, c));
      }
      out += '\n';
    }
  };
  rows(m.positions, "v");
  rows(m.uvs, "vt");
  rows(m.normals, "vn");
  for (Eigen::Index r = 0; r < f; ++r) {
    out += 'f';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      out += std::to_string(m.triangles(r, c) + 1);
      if (uv || normal) out += '/';
      if (uv) out += std::to_string(m.uv_triangles(r, c) + 1);
      if (normal) out += '/' + std::to_string(m.normal_triangles(r, c) + 1);
    }
    out += '\n';
  }
  return out;
}

Status write_obj(const std::filesystem::path& path, const ObjMesh& mesh) {
  auto text = format_obj(mesh);
  if (!text) return text.error().with_source(path.string());
  return schema::write_file_atomic(path, *text);
}

}  // namespace avateer::face
