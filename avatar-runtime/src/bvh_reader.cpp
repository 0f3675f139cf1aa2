// The BVH reader: HIERARCHY (an explicit stack, so nesting depth costs no call stack) and MOTION
// (one row per line). Every failure is returned as an Error naming the line and the field.
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "avateer/avatar_runtime/bvh.h"
#include "avateer/data_schema/files.h"
#include "bvh_text.h"

namespace avateer::avatar {
namespace {

using detail::quote;
using detail::TextCursor;
using detail::Token;

std::string describe(const Token& t) { return t.end() ? std::string("the end of the input") : quote(t.text); }

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

std::optional<BvhChannel> channel_from_name(std::string_view s) {
  for (BvhChannel c : {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition, BvhChannel::kXrotation, BvhChannel::kYrotation,
                       BvhChannel::kZrotation}) {
    if (equals_ignoring_case(s, to_string(c))) return c;
  }
  return std::nullopt;
}

// A ROOT, JOINT or End Site whose '{' has been read and whose '}' has not.
struct Open {
  int joint = 0;  // index in joints; for an End Site, the joint it ends
  bool end_site = false;
  int line = 0;  // line of its keyword
  bool has_offset = false;
  bool has_channels = false;
  bool has_children = false;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& source, const BvhReadOptions& options) : cursor_(text), source_(source), options_(options) {
    motion_.metres_per_unit = options.metres_per_unit;
  }

  Result<BvhMotion> run() {
    if (Status s = parse_hierarchy(); !s) return s.error();
    if (Status s = parse_motion(); !s) return s.error();
    return std::move(motion_);
  }

 private:
  Error fail(ErrorKind kind, int line, const std::string& field, const std::string& what) const {
    return Error(kind, source_, "line " + std::to_string(line) + ": " + field, what);
  }
  std::string joint_field(int joint, const std::string& field) const {
    return "joint " + quote(motion_.joints[joint].name, 80) + (field.empty() ? "" : ": " + field);
  }
  std::string open_field(const Open& o, const std::string& field) const {
    return joint_field(o.joint, o.end_site ? (field.empty() ? "End Site" : "End Site: " + field) : field);
  }

  Status parse_hierarchy();
  Status parse_tree(const Token& root);
  Status open_joint(const Token& keyword, std::optional<int> parent, std::vector<Open>& stack);
  Status read_offset(const Open& o, int line, Eigen::Vector3d& out);
  Status read_channels(const Open& o, int line);
  Status check_before_child(const Open& o, const Token& child);
  Status parse_motion();
  Result<Token> read_label(std::initializer_list<std::string_view> words, const std::string& label);
  Status parse_row(std::string_view line, int line_number, int frame, double* out);

  TextCursor cursor_;
  const std::string& source_;
  const BvhReadOptions& options_;
  BvhMotion motion_;
  std::unordered_map<std::string, int> joint_by_name_;
};

Status Parser::parse_hierarchy() {
  const Token first = cursor_.next();
  if (first.text != "HIERARCHY") {
    return fail(ErrorKind::kParse, first.line, "HIERARCHY", "expected the keyword HIERARCHY at the start of a BVH file, found " + describe(first));
  }
  while (true) {
    const Token t = cursor_.next();
    if (t.text == "ROOT") {
      if (Status s = parse_tree(t); !s) return s;
    } else if (t.text == "MOTION") {
      break;
    } else if (t.end()) {
      return fail(ErrorKind::kParse, t.line, "MOTION",
                  motion_.joints.empty() ? "the input ends before any ROOT and before its MOTION section"
                                         : "the input ends after the hierarchy: the MOTION section is missing");
    } else if (t.text == "JOINT" || t.text == "}" || t.text == "{") {
      return fail(ErrorKind::kParse, t.line, "HIERARCHY", "found " + describe(t) + " outside any ROOT: expected ROOT or MOTION (an extra '}'?)");
    } else {
      return fail(ErrorKind::kParse, t.line, "HIERARCHY", "unknown keyword " + describe(t) + ": expected ROOT or MOTION");
    }
  }
  if (motion_.joints.empty()) {
    return fail(ErrorKind::kInvalid, cursor_.line(), "HIERARCHY", "the hierarchy has no ROOT");
  }
  if (motion_.channel_count == 0) {
    return fail(ErrorKind::kInvalid, cursor_.line(), "HIERARCHY", "no joint has channels: a motion needs at least one channel");
  }
  return Ok{};
}

Status Parser::open_joint(const Token& keyword, std::optional<int> parent, std::vector<Open>& stack) {
  if (static_cast<int>(motion_.joints.size()) >= options_.max_joints) {
    return fail(ErrorKind::kTooLarge, keyword.line, std::string(keyword.text),
                "more than max_joints = " + std::to_string(options_.max_joints) + " joints");
  }
  if (static_cast<int>(stack.size()) >= options_.max_depth) {
    return fail(ErrorKind::kTooLarge, keyword.line, std::string(keyword.text),
                "joints nested deeper than max_depth = " + std::to_string(options_.max_depth));
  }
  // The name: the rest of the keyword's line, up to '{'.
  std::string name;
  while (!cursor_.rest_of_line_blank()) {
    const Token p = cursor_.peek();
    if (p.text == "{" || p.text == "}") break;
    if (!name.empty()) name += ' ';
    name += cursor_.next().text;
  }
  if (name.empty()) {
    return fail(ErrorKind::kParse, keyword.line, std::string(keyword.text),
                "expected a joint name on the same line, found " +
                    (cursor_.rest_of_line_blank() ? std::string("the end of the line") : describe(cursor_.peek())));
  }
  if (const auto it = joint_by_name_.find(name); it != joint_by_name_.end()) {
    return fail(ErrorKind::kInvalid, keyword.line, std::string(keyword.text) + " " + quote(name, 80),
                "duplicate joint name: joint " + std::to_string(it->second) + " at line " + std::to_string(motion_.joints[it->second].line) +
                    " has it already");
  }
  const Token brace = cursor_.next();
  if (brace.text != "{") {
    return fail(ErrorKind::kParse, brace.line, std::string(keyword.text) + " " + quote(name, 80),
                "expected '{' after the joint's name, found " + describe(brace));
  }
  const int index = static_cast<int>(motion_.joints.size());
  joint_by_name_.emplace(name, index);
  BvhJoint joint;
  joint.name = std::move(name);
  joint.parent = parent;
  joint.line = keyword.line;
  motion_.joints.push_back(std::move(joint));
  stack.push_back(Open{.joint = index, .end_site = false, .line = keyword.line});
  return Ok{};
}

Status Parser::read_offset(const Open& o, int line, Eigen::Vector3d& out) {
  for (int i = 0; i < 3; ++i) {
    const Token t = cursor_.next();
    const detail::Number n = detail::parse_number(t.text, kMaxBvhAbsValue);
    const std::string field = open_field(o, "OFFSET");
    const std::string which = "value " + std::to_string(i + 1) + " of 3";
    switch (n.status) {
      case detail::NumberStatus::kOk: break;
      case detail::NumberStatus::kNotANumber: return fail(ErrorKind::kParse, line, field, which + ": expected a number, found " + describe(t));
      case detail::NumberStatus::kNotFinite:
        return fail(ErrorKind::kInvalid, line, field, which + ": expected a finite number, found " + describe(t));
      case detail::NumberStatus::kTooLarge: return fail(ErrorKind::kInvalid, line, field, which + ": magnitude above 1e12, found " + describe(t));
    }
    out[i] = n.value * options_.metres_per_unit;
  }
  return Ok{};
}

Status Parser::read_channels(const Open& o, int line) {
  const std::string field = open_field(o, "CHANNELS");
  const Token count_token = cursor_.next();
  bool overflow = false;
  const auto count = detail::parse_count(count_token.text, 6, &overflow);
  if (!count) {
    return fail(ErrorKind::kInvalid, line, field, "expected a channel count from 0 to 6, found " + describe(count_token));
  }
  BvhJoint& joint = motion_.joints[o.joint];
  for (std::int64_t i = 0; i < *count; ++i) {
    const Token t = cursor_.peek();
    const auto channel = channel_from_name(t.text);
    if (!channel) {
      return fail(ErrorKind::kInvalid, line, field,
                  "declares " + std::to_string(*count) + " channels but lists " + std::to_string(i) +
                      ": expected a channel name (Xposition ... Zrotation), found " + describe(t));
    }
    cursor_.next();
    for (BvhChannel c : joint.channels) {
      if (c == *channel) {
        return fail(ErrorKind::kInvalid, line, field, std::string(to_string(c)) + " is listed twice");
      }
    }
    joint.channels.push_back(*channel);
  }
  if (const Token extra = cursor_.peek(); channel_from_name(extra.text)) {
    return fail(
        ErrorKind::kInvalid, line, field,
        "declares " + std::to_string(*count) + " channels but lists more: found " + describe(extra) + " as channel " + std::to_string(*count + 1));
  }
  joint.first_column = motion_.channel_count;
  motion_.channel_count += static_cast<int>(*count);
  return Ok{};
}

Status Parser::check_before_child(const Open& o, const Token& child) {
  const std::string what = " before its first child (" + std::string(child.text) + " at line " + std::to_string(child.line) + ")";
  if (!o.has_offset) return fail(ErrorKind::kInvalid, o.line, joint_field(o.joint, "OFFSET"), "missing" + what);
  if (!o.has_channels) return fail(ErrorKind::kInvalid, o.line, joint_field(o.joint, "CHANNELS"), "missing" + what);
  return Ok{};
}

Status Parser::parse_tree(const Token& root) {
  std::vector<Open> stack;
  if (Status s = open_joint(root, std::nullopt, stack); !s) return s;
  while (!stack.empty()) {
    const Token t = cursor_.next();
    Open& top = stack.back();
    if (t.text == "OFFSET") {
      if (top.has_offset) return fail(ErrorKind::kInvalid, t.line, open_field(top, "OFFSET"), "given twice");
      if (top.has_children) {
        return fail(ErrorKind::kParse, t.line, open_field(top, "OFFSET"), "must come before the joint's children");
      }
      BvhJoint& joint = motion_.joints[top.joint];
      Eigen::Vector3d offset;
      if (Status s = read_offset(top, t.line, offset); !s) return s;
      if (top.end_site) {
        joint.end_site = offset;
      } else {
        joint.offset = offset;
      }
      top.has_offset = true;
    } else if (t.text == "CHANNELS") {
      if (top.end_site) {
        return fail(ErrorKind::kParse, t.line, open_field(top, "CHANNELS"), "an End Site has no channels");
      }
      if (top.has_channels) return fail(ErrorKind::kInvalid, t.line, open_field(top, "CHANNELS"), "given twice");
      if (top.has_children) {
        return fail(ErrorKind::kParse, t.line, open_field(top, "CHANNELS"), "must come before the joint's children");
      }
      if (Status s = read_channels(top, t.line); !s) return s;
      top.has_channels = true;
    } else if (t.text == "JOINT" && !top.end_site) {
      if (Status s = check_before_child(top, t); !s) return s;
      top.has_children = true;
      const int parent = top.joint;
      if (Status s = open_joint(t, parent, stack); !s) return s;  // invalidates `top`
    } else if (t.text == "End" && !top.end_site) {
      const Token site = cursor_.next();
      if (!equals_ignoring_case(site.text, "Site")) {
        return fail(ErrorKind::kParse, site.line, joint_field(top.joint, "End Site"), "expected \"Site\" after \"End\", found " + describe(site));
      }
      if (Status s = check_before_child(top, t); !s) return s;
      if (motion_.joints[top.joint].end_site) {
        return fail(ErrorKind::kInvalid, t.line, joint_field(top.joint, "End Site"), "a joint has at most one End Site");
      }
      const Token brace = cursor_.next();
      if (brace.text != "{") {
        return fail(ErrorKind::kParse, brace.line, joint_field(top.joint, "End Site"), "expected '{' after End Site, found " + describe(brace));
      }
      if (static_cast<int>(stack.size()) >= options_.max_depth) {
        return fail(ErrorKind::kTooLarge, t.line, joint_field(top.joint, "End Site"),
                    "nested deeper than max_depth = " + std::to_string(options_.max_depth));
      }
      top.has_children = true;
      // A placeholder end site until its OFFSET arrives (checked at its '}').
      motion_.joints[top.joint].end_site = Eigen::Vector3d::Zero();
      const int joint = top.joint;
      stack.push_back(Open{.joint = joint, .end_site = true, .line = t.line});
    } else if (t.text == "}") {
      if (!top.has_offset) {
        return fail(ErrorKind::kInvalid, top.line, open_field(top, "OFFSET"), "missing (the block closes at line " + std::to_string(t.line) + ")");
      }
      if (!top.end_site && !top.has_channels) {
        return fail(ErrorKind::kInvalid, top.line, open_field(top, "CHANNELS"), "missing (the block closes at line " + std::to_string(t.line) + ")");
      }
      stack.pop_back();
    } else if (t.end()) {
      return fail(ErrorKind::kParse, t.line, open_field(top, ""),
                  "the input ends inside this block (opened at line " + std::to_string(top.line) + "): expected '}'; the hierarchy is truncated");
    } else if (t.text == "ROOT" || t.text == "MOTION" || t.text == "HIERARCHY" || t.text == "{") {
      return fail(ErrorKind::kParse, t.line, open_field(top, ""),
                  "found " + describe(t) + " inside this block (opened at line " + std::to_string(top.line) + "): a '}' is missing");
    } else {
      return fail(ErrorKind::kParse, t.line, open_field(top, ""),
                  "unknown keyword " + describe(t) + ": expected " +
                      (top.end_site ? std::string("OFFSET or '}'") : std::string("OFFSET, CHANNELS, JOINT, End Site or '}'")));
    }
  }
  return Ok{};
}

// Reads "Frames:" / "Frame Time:" (the colon may be glued to the value or stand apart) and
// returns the value token.
Result<Token> Parser::read_label(std::initializer_list<std::string_view> words, const std::string& label) {
  const std::string_view last = *(words.end() - 1);
  for (auto it = words.begin(); it + 1 != words.end(); ++it) {
    const Token t = cursor_.next();
    if (t.text != *it) return fail(ErrorKind::kParse, t.line, label, "expected \"" + label + "\", found " + describe(t));
  }
  const Token t = cursor_.next();
  std::string_view rest;
  if (t.text.substr(0, last.size()) == last) {
    rest = t.text.substr(last.size());
  } else {
    return fail(ErrorKind::kParse, t.line, label, "expected \"" + label + "\", found " + describe(t));
  }
  if (rest.empty()) {  // "Frames" ":" ...
    const Token colon = cursor_.next();
    if (colon.text.empty() || colon.text.front() != ':') {
      return fail(ErrorKind::kParse, colon.line, label, "expected ':' after \"" + std::string(last) + "\", found " + describe(colon));
    }
    rest = colon.text;
  }
  if (rest.front() != ':') return fail(ErrorKind::kParse, t.line, label, "expected \"" + label + "\", found " + describe(t));
  rest.remove_prefix(1);
  if (!rest.empty()) return Token{rest, t.line};
  const Token value = cursor_.next();
  if (value.end()) return fail(ErrorKind::kParse, value.line, label, "expected a value, found the end of the input");
  return value;
}

Status Parser::parse_motion() {
  // Frames: N
  const Result<Token> frames_token = read_label({"Frames"}, "Frames:");
  if (!frames_token) return frames_token.error();
  const Token& ft = frames_token.value();
  bool overflow = false;
  const auto frames = detail::parse_count(ft.text, options_.max_frames, &overflow);
  if (overflow) {
    return fail(ErrorKind::kTooLarge, ft.line, "Frames", "found " + describe(ft) + ", more than max_frames = " + std::to_string(options_.max_frames));
  }
  if (!frames) {
    return fail(ErrorKind::kInvalid, ft.line, "Frames", "expected a whole number of frames >= 0, found " + describe(ft));
  }
  motion_.frame_count = static_cast<int>(*frames);

  // Frame Time: T
  const Result<Token> time_token = read_label({"Frame", "Time"}, "Frame Time:");
  if (!time_token) return time_token.error();
  const Token& tt = time_token.value();
  const detail::Number time = detail::parse_number(tt.text, kMaxBvhAbsValue);
  if (time.status != detail::NumberStatus::kOk || !(time.value > 0.0)) {
    return fail(ErrorKind::kInvalid, tt.line, "Frame Time", "expected a finite number of seconds > 0, found " + describe(tt));
  }
  motion_.frame_time = time.value;
  if (!cursor_.rest_of_line_blank()) {
    return fail(ErrorKind::kParse, tt.line, "Frame Time",
                "unexpected " + describe(cursor_.peek()) + " after the frame time: motion rows start on the next line");
  }

  // Limits, before allocating: the value count, and that the text left can hold that many rows
  // (each value needs a character and a separator).
  const std::int64_t channels = motion_.channel_count;
  const std::int64_t count = *frames * channels;
  if (count > options_.max_values) {
    return fail(ErrorKind::kTooLarge, ft.line, "Frames",
                std::to_string(*frames) + " frames x " + std::to_string(channels) + " channels = " + std::to_string(count) +
                    " values, more than max_values = " + std::to_string(options_.max_values));
  }
  const std::int64_t needed = 2 * count - 1;
  if (count > 0 && static_cast<std::int64_t>(cursor_.remaining()) < needed) {
    return fail(ErrorKind::kParse, ft.line, "Frames",
                "declares " + std::to_string(*frames) + " frames of " + std::to_string(channels) + " values, which need at least " +
                    std::to_string(needed) + " bytes, but only " + std::to_string(cursor_.remaining()) +
                    " follow: the data is truncated or the count is wrong");
  }
  motion_.values.assign(static_cast<std::size_t>(count), 0.0);

  for (int f = 0; f < motion_.frame_count; ++f) {
    int line_number = 0;
    const auto line = cursor_.next_nonblank_line(&line_number);
    if (!line) {
      return fail(ErrorKind::kParse, ft.line, "Frames",
                  "declares " + std::to_string(*frames) + " frames but the input ends after " + std::to_string(f) + " rows (at line " +
                      std::to_string(cursor_.line()) + ")");
    }
    if (Status s = parse_row(*line, line_number, f, motion_.values.data() + f * channels); !s) return s;
  }
  int extra_line = 0;
  if (cursor_.next_nonblank_line(&extra_line)) {
    return fail(ErrorKind::kInvalid, extra_line, "MOTION",
                "more data after the " + std::to_string(*frames) + " frames that \"Frames:\" declares (line " + std::to_string(ft.line) + ")");
  }
  return Ok{};
}

Status Parser::parse_row(std::string_view line, int line_number, int frame, double* out) {
  const int channels = motion_.channel_count;
  const std::string row_field = "frame " + std::to_string(frame);
  int column = 0;
  int joint = 0;
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && detail::is_blank(line[i])) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && !detail::is_blank(line[i])) ++i;
    const std::string_view token = line.substr(start, i - start);
    if (column >= channels) {
      int found = column;
      for (std::size_t k = start; k < line.size();) {  // count the rest, for the message
        while (k < line.size() && detail::is_blank(line[k])) ++k;
        if (k < line.size()) ++found;
        while (k < line.size() && !detail::is_blank(line[k])) ++k;
      }
      return fail(ErrorKind::kInvalid, line_number, row_field,
                  "expected " + std::to_string(channels) + " values (one per channel), found " + std::to_string(found));
    }
    while (column >= motion_.joints[joint].first_column + static_cast<int>(motion_.joints[joint].channels.size())) ++joint;
    const BvhChannel channel = motion_.joints[joint].channels[column - motion_.joints[joint].first_column];
    const detail::Number n = detail::parse_number(token, kMaxBvhAbsValue);
    if (n.status != detail::NumberStatus::kOk) {
      const std::string field = row_field + ": column " + std::to_string(column + 1) + " (" + joint_field(joint, to_string(channel)) + ")";
      const char* expected = n.status == detail::NumberStatus::kNotANumber  ? "expected a number"
                             : n.status == detail::NumberStatus::kNotFinite ? "expected a finite number"
                                                                            : "expected a magnitude <= 1e12";
      return fail(ErrorKind::kInvalid, line_number, field, std::string(expected) + ", found " + quote(token));
    }
    out[column] = is_position(channel) ? n.value * options_.metres_per_unit : n.value;
    ++column;
  }
  if (column != channels) {
    return fail(ErrorKind::kInvalid, line_number, row_field,
                "expected " + std::to_string(channels) + " values (one per channel), found " + std::to_string(column));
  }
  return Ok{};
}

Status check_options(const BvhReadOptions& o, const std::string& source) {
  auto bad = [&](const char* field, const std::string& what) { return Error(ErrorKind::kInvalid, source, std::string("options.") + field, what); };
  if (!(o.metres_per_unit > 0.0 && o.metres_per_unit <= 1000.0)) {
    return bad("metres_per_unit", "expected a finite factor in (0, 1000], found " + std::to_string(o.metres_per_unit));
  }
  if (o.max_joints < 1) return bad("max_joints", "expected >= 1, found " + std::to_string(o.max_joints));
  if (o.max_depth < 1) return bad("max_depth", "expected >= 1, found " + std::to_string(o.max_depth));
  if (o.max_frames < 0) return bad("max_frames", "expected >= 0, found " + std::to_string(o.max_frames));
  if (o.max_values < 0) return bad("max_values", "expected >= 0, found " + std::to_string(o.max_values));
  return Ok{};
}

}  // namespace

Result<BvhMotion> parse_bvh(std::string_view text, const std::string& source, const BvhReadOptions& options) {
  if (Status s = check_options(options, source); !s) return s.error();
  if (text.size() > options.max_file_bytes) {
    return Error(ErrorKind::kTooLarge, source, "",
                 std::to_string(text.size()) + " bytes, more than max_file_bytes = " + std::to_string(options.max_file_bytes));
  }
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  if (text.substr(0, kByteOrderMark.size()) == kByteOrderMark) text.remove_prefix(kByteOrderMark.size());
  Parser parser(text, source, options);
  return parser.run();
}

Result<BvhMotion> read_bvh(const std::filesystem::path& path, const BvhReadOptions& options) {
  if (Status s = check_options(options, path.string()); !s) return s.error();
  const Result<std::string> text = schema::read_file(path, options.max_file_bytes);
  if (!text) return text.error();
  return parse_bvh(text.value(), path.string(), options);
}

}  // namespace avateer::avatar
