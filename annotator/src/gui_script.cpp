// The parser of annotator scripts (format in annotator/app.h). Scripts come from files the user
// names, so they are untrusted bytes: every token is checked, numbers must be finite and in range,
// and the first bad line fails the whole script with its line number.
#include <GLFW/glfw3.h>

#include <charconv>
#include <cmath>
#include <string>

#include "gui_input.h"

namespace avateer::annotator::gui {
namespace {

constexpr std::size_t kMaxScriptBytes = 1 << 20;
constexpr double kMaxCoordinate = 100000;

// Splits a line into tokens: runs of non-blanks, or "quoted strings" (no escapes).
Result<std::vector<std::string>> tokens_of(std::string_view line, const std::string& where) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    if (line[i] == ' ' || line[i] == '\t' || line[i] == '\r') {
      ++i;
      continue;
    }
    if (line[i] == '#') break;
    if (line[i] == '"') {
      const std::size_t end = line.find('"', i + 1);
      if (end == std::string_view::npos) return Error(ErrorKind::kParse, where, "", "unterminated quoted string");
      out.emplace_back(line.substr(i + 1, end - i - 1));
      i = end + 1;
      continue;
    }
    std::size_t end = i;
    while (end < line.size() && line[end] != ' ' && line[end] != '\t' && line[end] != '\r') ++end;
    out.emplace_back(line.substr(i, end - i));
    i = end;
  }
  return out;
}

Result<double> number_of(const std::string& token, const std::string& where, const std::string& field) {
  double v = 0;
  auto [p, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || p != token.data() + token.size() || !std::isfinite(v) || std::abs(v) > kMaxCoordinate) {
    return Error(ErrorKind::kParse, where, field, "'" + token + "' is not a number in [-1e5, 1e5]");
  }
  return v;
}

Result<int> button_of(const std::string& token, const std::string& where) {
  if (token == "left") return 0;
  if (token == "right") return 1;
  if (token == "middle") return 2;
  return Error(ErrorKind::kParse, where, "button", "'" + token + "' is not left, right or middle");
}

struct Shape {
  std::string_view name;
  ScriptCommand::Kind kind;
  std::size_t numbers;   // required numbers after the name (or after the text, for items)
  bool text_first;       // a text token comes before the numbers
  std::size_t optional;  // how many numbers may follow the required ones
  bool button = false;   // takes a button word: left, right, middle
  bool mods = false;     // takes modifier words: ctrl, shift, alt
};

}  // namespace

Result<std::vector<ScriptCommand>> parse_script(std::string_view text, const std::string& source) {
  using K = ScriptCommand::Kind;
  if (text.size() > kMaxScriptBytes) return Error(ErrorKind::kInvalid, source, "", "script over 1 MiB");
  const Shape shapes[] = {
      {"frames", K::kFrames, 1, false, 0},
      {"sleep", K::kSleep, 1, false, 0},
      {"move", K::kMove, 2, false, 0},
      {"press", K::kPress, 0, false, 0, true},
      {"release", K::kRelease, 0, false, 0, true},
      {"scroll", K::kScroll, 1, false, 0},
      {"key", K::kKey, 0, true, 0, false, true},
      {"type", K::kType, 0, true, 0},
      {"drag", K::kDrag, 4, false, 0, true},
      {"click_item", K::kClickItem, 0, true, 2},
      {"drag_vertex", K::kDragVertex, 3, false, 0, true},
      {"click_vertex", K::kClickVertex, 1, false, 0, false, true},
      {"screenshot", K::kScreenshot, 0, true, 0},
      {"expect", K::kExpect, 1, true, 0},
      {"quit", K::kQuit, 0, false, 0},
  };
  std::vector<ScriptCommand> out;
  int line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    const std::string where = source + ":" + std::to_string(line_no);
    auto toks = tokens_of(line, where);
    if (!toks) return toks.error();
    if (toks->empty()) continue;
    const Shape* shape = nullptr;
    for (const Shape& s : shapes) {
      if (s.name == (*toks)[0]) shape = &s;
    }
    if (!shape) return Error(ErrorKind::kParse, where, "command", "unknown command '" + (*toks)[0] + "'");
    ScriptCommand c;
    c.kind = shape->kind;
    c.line = line_no;
    std::size_t next = 1;
    if (shape->text_first) {
      if (toks->size() < 2) return Error(ErrorKind::kParse, where, std::string(shape->name), "needs an argument");
      c.text = (*toks)[1];
      next = 2;
    }
    // Words that may follow: a button (press, release, drag, drag_vertex), modifiers (key,
    // click_vertex), the rest of the text (type). Everything else must be a number.
    for (std::size_t i = next; i < toks->size(); ++i) {
      const std::string& t = (*toks)[i];
      if (c.kind == K::kType) {
        c.text += " " + t;
      } else if (shape->button && (t == "left" || t == "right" || t == "middle")) {
        auto b = button_of(t, where);
        if (!b) return b.error();
        c.button = *b;
      } else if (shape->mods && (t == "ctrl" || t == "shift" || t == "alt")) {
        c.mods |= t == "ctrl" ? GLFW_MOD_CONTROL : t == "shift" ? GLFW_MOD_SHIFT : GLFW_MOD_ALT;
      } else {
        auto v = number_of(t, where, std::string(shape->name) + " argument " + std::to_string(i));
        if (!v) return v.error();
        c.numbers.push_back(*v);
      }
    }
    if (c.numbers.size() < shape->numbers || c.numbers.size() > shape->numbers + shape->optional) {
      return Error(ErrorKind::kParse, where, std::string(shape->name),
                   "takes " + std::to_string(shape->numbers) +
                       (shape->optional ? " to " + std::to_string(shape->numbers + shape->optional) : std::string()) + " numbers, found " +
                       std::to_string(c.numbers.size()));
    }
    if (c.kind == K::kKey) {
      c.key = key_code(c.text);
      if (c.key < 0) return Error(ErrorKind::kParse, where, "key", "unknown key '" + c.text + "'");
    }
    if ((c.kind == K::kFrames || c.kind == K::kSleep) && c.numbers[0] < 0) {
      return Error(ErrorKind::kParse, where, std::string(shape->name), "must not be negative");
    }
    if ((c.kind == K::kDragVertex || c.kind == K::kClickVertex) && (c.numbers[0] < 0 || c.numbers[0] != std::floor(c.numbers[0]))) {
      return Error(ErrorKind::kParse, where, "vertex", "must be a whole number >= 0");
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace avateer::annotator::gui
