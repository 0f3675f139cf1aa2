// Private to avatar-runtime: the lexical layer of the BVH reader. A cursor over the text that
// yields whitespace-separated tokens with their 1-based line numbers, and whole lines for the
// MOTION rows; number parsing; printable excerpts of untrusted bytes for error messages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace avateer::avatar::detail {

struct Token {
  std::string_view text;  // empty at the end of the input
  int line = 0;           // 1-based line on which the token starts
  bool end() const { return text.empty(); }
};

// Line ends are LF, CRLF or a lone CR. Whitespace is space, tab, VT, FF and the line ends.
// '{' and '}' are tokens of their own even when glued to a word.
class TextCursor {
 public:
  explicit TextCursor(std::string_view text);

  Token next();  // the next token, consuming it
  Token peek();  // the next token, not consuming it
  int line() const { return line_; }
  std::size_t remaining() const { return text_.size() - pos_; }

  // True when only blanks (no token) remain before the next line end or the end of input.
  bool rest_of_line_blank() const;

  // The next line that holds a token (consuming everything up to and including its line end), or
  // nullopt at the end of input. *line_number receives its 1-based line.
  std::optional<std::string_view> next_nonblank_line(int* line_number);

 private:
  void skip_blanks();  // whitespace, counting lines
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

bool is_blank(char c);  // whitespace, including line ends

// The whole of s as a decimal or scientific number.
enum class NumberStatus { kOk, kNotANumber, kNotFinite, kTooLarge };
struct Number {
  NumberStatus status = NumberStatus::kNotANumber;
  double value = 0.0;
};
// Accepts an optional sign, digits with an optional '.', an optional exponent. NaN and inf are
// kNotFinite, values that overflow a double or exceed max_abs in magnitude are kTooLarge.
Number parse_number(std::string_view s, double max_abs);

// The whole of s as a non-negative decimal integer (optional '+'), at most max; nullopt otherwise.
// *overflow is set when s is all digits but larger than max.
std::optional<std::int64_t> parse_count(std::string_view s, std::int64_t max, bool* overflow);

// A short, printable, quoted excerpt of untrusted text ("\"JOINT\"", bytes outside ASCII as \xNN).
std::string quote(std::string_view s, std::size_t max_len = 40);

}  // namespace avateer::avatar::detail
