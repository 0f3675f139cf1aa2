// Kinect v1 skeleton recordings (kinect.h): MSRC-12, UTKinect-Action3D, MSR Action3D.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "avateer/avatar_runtime/kinect.h"
#include "avateer/data_schema/files.h"

namespace avateer::avatar {
namespace {

constexpr const char* kSdkNames[kKinectJointCount] = {
    "HipCenter",  "Spine",     "ShoulderCenter", "Head",     "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",  "ShoulderRight", "ElbowRight",
    "WristRight", "HandRight", "HipLeft",        "KneeLeft", "AnkleLeft",    "FootLeft",  "HipRight",  "KneeRight", "AnkleRight",    "FootRight"};

// One line of the text: its 1-based number and its fields (numbers as text).
struct Line {
  int number = 0;
  std::vector<std::string_view> fields;
};

// Yields the non-blank lines of `text` one at a time, as fields separated by spaces, tabs or
// commas (LF, CRLF or CR line ends; a UTF-8 byte-order mark skipped). One Line is reused.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }
  // The next non-blank line, or nullptr at the end.
  const Line* next() {
    line_.fields.clear();
    while (pos_ < text_.size()) {
      line_.number = number_;
      while (pos_ < text_.size()) {
        const char c = text_[pos_];
        if (c == '\n' || c == '\r') {
          if (c == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
          ++pos_;
          ++number_;
          break;
        }
        if (c == ' ' || c == '\t' || c == ',') {
          ++pos_;
          continue;
        }
        std::size_t j = pos_;
        while (j < text_.size() && text_[j] != ' ' && text_[j] != '\t' && text_[j] != ',' && text_[j] != '\n' && text_[j] != '\r') ++j;
        line_.fields.push_back(text_.substr(pos_, j - pos_));
        pos_ = j;
      }
      if (!line_.fields.empty()) return &line_;
    }
    return nullptr;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int number_ = 1;
  Line line_;
};

std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s.substr(0, 40)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + (s.size() > 40 ? "...\"" : "\"");
}

// Parses one field as a finite number.
std::optional<double> to_number(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  Error error(ErrorKind kind, const Line& line, std::size_t column, const std::string& what_col, const std::string& what) const {
    return Error(kind, source_, "line " + std::to_string(line.number) + ": column " + std::to_string(column + 1) + " (" + what_col + ")", what);
  }

  // Field `column` of `line` as a number.
  Result<double> number(const Line& line, std::size_t column, const std::string& what_col) const {
    const auto v = to_number(line.fields[column]);
    if (!v) return error(ErrorKind::kParse, line, column, what_col, "expected a finite number, found " + quoted(line.fields[column]));
    return *v;
  }
  Result<double> coordinate(const Line& line, std::size_t column, const std::string& what_col) const {
    auto v = number(line, column, what_col);
    if (v && std::abs(*v) > kMaxKinectCoordinate) {
      return error(ErrorKind::kInvalid, line, column, what_col,
                   "a coordinate beyond " + std::to_string(static_cast<int>(kMaxKinectCoordinate)) + " m: " + quoted(line.fields[column]));
    }
    return v;
  }
  Result<double> unit_interval(const Line& line, std::size_t column, const std::string& what_col) const {
    auto v = number(line, column, what_col);
    if (v && (*v < 0 || *v > 1))
      return error(ErrorKind::kInvalid, line, column, what_col, "expected a confidence 0..1, found " + quoted(line.fields[column]));
    return v;
  }
  Status columns(const Line& line, std::size_t expected, const std::string& layout) const {
    if (line.fields.size() == expected) return Ok{};
    return Error(ErrorKind::kParse, source_, "line " + std::to_string(line.number),
                 "expected " + std::to_string(expected) + " columns (" + layout + "), found " + std::to_string(line.fields.size()));
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

std::string axis_name(int sdk, int axis) { return std::string(kSdkNames[sdk]) + " " + "xyz"[axis]; }

struct RawFrame {
  std::array<Eigen::Vector3f, kKinectJointCount> positions{};
  std::array<float, kKinectJointCount> confidence{};
  double seconds = 0;  // before rebasing
  int line = 0;        // first line, for errors
};

bool all_zero(const RawFrame& f) {
  for (const Eigen::Vector3f& p : f.positions) {
    if (p.x() != 0 || p.y() != 0 || p.z() != 0) return false;
  }
  return true;
}

// Reads x y z (and a confidence when `with_confidence`) of SDK joint `sdk` at `column`.
Status read_joint(const Parser& p, const Line& line, std::size_t column, int sdk, const char* confidence_name, RawFrame& f,
                  const std::string& prefix = "") {
  for (int a = 0; a < 3; ++a) {
    auto v = p.coordinate(line, column + a, prefix + axis_name(sdk, a));
    if (!v) return v.error();
    f.positions[sdk][a] = static_cast<float>(*v);
  }
  f.confidence[sdk] = 1.0f;
  if (confidence_name) {
    auto c = p.unit_interval(line, column + 3, prefix + kSdkNames[sdk] + " " + confidence_name);
    if (!c) return c.error();
    f.confidence[sdk] = static_cast<float>(*c);
  }
  return Ok{};
}

Result<std::vector<RawFrame>> parse_rows(std::string_view text, KinectFormat format, const Parser& p, double fps) {
  std::vector<RawFrame> frames;
  LineReader reader(text);
  if (format == KinectFormat::kMsrAction3d) {
    RawFrame raw;
    int k = 0;  // joint line within the frame
    int last_line = 0;
    while (const Line* line = reader.next()) {
      last_line = line->number;
      const std::size_t f = frames.size();
      if (k == 0) {
        raw = RawFrame{};
        raw.line = line->number;
        raw.seconds = static_cast<double>(f) / fps;
      }
      if (Status s = p.columns(*line, 4, "x y z c of joint " + std::to_string(k + 1) + " of a frame"); !s) return s.error();
      const int sdk = kMsrAction3dOrder[k];
      if (Status s = read_joint(p, *line, 0, sdk, "c", raw, "frame " + std::to_string(f + 1) + ", "); !s) return s.error();
      raw.confidence[sdk] = 0.5f + 0.5f * raw.confidence[sdk];
      if (++k == kKinectJointCount) {
        frames.push_back(raw);
        k = 0;
      }
    }
    if (k != 0) {
      return Error(ErrorKind::kParse, p.source(), "line " + std::to_string(last_line),
                   "the file ends inside a frame: this line is joint " + std::to_string(k) + " of 20 of frame " + std::to_string(frames.size() + 1));
    }
    return frames;
  }
  const bool msrc = format == KinectFormat::kMsrc12;
  const std::size_t width = msrc ? 81 : 61;
  const std::string layout = msrc ? "timestamp_usec, then x y z w of 20 joints" : "frameNo, then x y z of 20 joints";
  while (const Line* line = reader.next()) {
    if (Status s = p.columns(*line, width, layout); !s) return s.error();
    RawFrame raw;
    raw.line = line->number;
    auto t = p.number(*line, 0, msrc ? "timestamp_usec" : "frameNo");
    if (!t) return t.error();
    if (*t < 0 || *t > 1e15 || std::floor(*t) != *t) {
      return p.error(ErrorKind::kInvalid, *line, 0, msrc ? "timestamp_usec" : "frameNo",
                     "expected a whole number >= 0, found " + quoted(line->fields[0]));
    }
    raw.seconds = msrc ? *t * 1e-6 : *t / fps;
    for (int j = 0; j < kKinectJointCount; ++j) {
      if (Status s = read_joint(p, *line, 1 + static_cast<std::size_t>(j) * (msrc ? 4 : 3), j, msrc ? "w" : nullptr, raw); !s) return s.error();
    }
    frames.push_back(raw);
  }
  return frames;
}

}  // namespace

const char* to_string(KinectFormat format) {
  switch (format) {
    case KinectFormat::kMsrc12: return "msrc12";
    case KinectFormat::kUtKinect: return "utkinect";
    case KinectFormat::kMsrAction3d: return "msr3d";
  }
  return "?";
}

Result<KinectFormat> parse_kinect_format(std::string_view name) {
  for (KinectFormat f : {KinectFormat::kMsrc12, KinectFormat::kUtKinect, KinectFormat::kMsrAction3d}) {
    if (name == to_string(f)) return f;
  }
  return Error(ErrorKind::kInvalid, "--kinect-format", "--kinect-format", "expected msrc12, utkinect or msr3d, found " + quoted(name));
}

const char* kinect_joint_name(int sdk_index) { return sdk_index >= 0 && sdk_index < kKinectJointCount ? kSdkNames[sdk_index] : "?"; }

JointMap kinect_joint_map() {
  JointMap m;
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    if (kKinectToSkeleton[i] >= 0) m.joints[i] = JointMap::Entry{kSdkNames[kKinectToSkeleton[i]], kKinectToSkeleton[i]};
  }
  return m;
}

schema::SkeletonFrame kinect_to_skeleton(const std::array<Eigen::Vector3f, kKinectJointCount>& positions,
                                         const std::array<float, kKinectJointCount>& confidence, std::int64_t capture_time_ns) {
  schema::SkeletonFrame f;
  f.capture_time_ns = capture_time_ns;
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    const int k = kKinectToSkeleton[i];
    if (k < 0) continue;
    f.joints[i].position = positions[k];
    f.joints[i].confidence = confidence[k];
  }
  return synthesise_collars(f);
}

Result<KinectClip> parse_kinect(std::string_view text, KinectFormat format, const std::string& source, const KinectReadOptions& options) {
  if (!(options.fps >= 0) || !(options.fps <= 1000)) return Error(ErrorKind::kInvalid, source, "options.fps", "expected 0 (the default) .. 1000");
  if (text.size() > options.max_file_bytes) {
    return Error(ErrorKind::kTooLarge, source, "", "larger than the limit of " + std::to_string(options.max_file_bytes) + " bytes");
  }
  const double fps = options.fps > 0 ? options.fps : (format == KinectFormat::kMsrAction3d ? 15.0 : 30.0);
  const Parser p(source);
  auto rows = parse_rows(text, format, p, fps);
  if (!rows) return rows.error();
  if (rows->empty()) return Error(ErrorKind::kParse, source, "", "no data: the file has no frames");

  KinectClip clip;
  clip.source = source;
  clip.format = format;
  clip.rows = rows->size();
  clip.time_base_fps = format == KinectFormat::kMsrc12 ? 0.0 : fps;
  std::vector<const RawFrame*> kept;
  kept.reserve(rows->size());
  for (const RawFrame& r : *rows) {
    if (all_zero(r)) {
      ++clip.untracked_skipped;
      continue;
    }
    if (!kept.empty()) {
      if (r.seconds < kept.back()->seconds) {
        return Error(ErrorKind::kInvalid, source, "line " + std::to_string(r.line) + ": column 1",
                     std::string(format == KinectFormat::kMsrc12 ? "the timestamp" : "the frame number") +
                         " goes back in time (the previous frame is on line " + std::to_string(kept.back()->line) + ")");
      }
      if (r.seconds == kept.back()->seconds) {  // the later row wins
        kept.back() = &r;
        ++clip.duplicates_dropped;
        continue;
      }
    }
    kept.push_back(&r);
  }
  if (kept.empty()) return Error(ErrorKind::kInvalid, source, "", "no tracked skeleton: every frame's coordinates are all zero");
  const double t0 = kept.front()->seconds;
  clip.frames.reserve(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    schema::SkeletonFrame f = kinect_to_skeleton(kept[i]->positions, kept[i]->confidence, std::llround((kept[i]->seconds - t0) * 1e9));
    f.sequence = i;
    clip.frames.push_back(f);
  }
  const double duration = kept.back()->seconds - t0;
  clip.fps = duration > 0 ? static_cast<double>(kept.size() - 1) / duration : 0.0;
  return clip;
}

Result<KinectClip> read_kinect(const std::filesystem::path& path, KinectFormat format, const KinectReadOptions& options) {
  auto text = schema::read_file(path, options.max_file_bytes);
  if (!text) return text.error();
  return parse_kinect(*text, format, path.string(), options);
}

}  // namespace avateer::avatar
