#include "avateer/data_schema/names.h"

namespace avateer::schema {
namespace {

bool is_alnum(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); }
bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

}  // namespace

bool is_valid_id(std::string_view s) {
  if (s.empty() || s.size() > 64 || s.front() == '.' || s.front() == '-') return false;
  for (char c : s) {
    if (!is_alnum(c) && c != '_' && c != '.' && c != '-') return false;
  }
  return true;
}

bool is_valid_channel_name(std::string_view s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    if (!is_alnum(c) && c != '_' && c != '-') return false;
  }
  return true;
}

bool is_valid_blendshape_name(std::string_view s) {
  if (s.empty() || s.size() > 64 || !is_alpha(s.front())) return false;
  for (char c : s) {
    if (!is_alnum(c) && c != '_') return false;
  }
  return true;
}

Side blendshape_side(std::string_view name) {
  if (name.size() > 2 && name.substr(name.size() - 2) == "_L") return Side::kLeft;
  if (name.size() > 2 && name.substr(name.size() - 2) == "_R") return Side::kRight;
  return Side::kNone;
}

std::string mirror_blendshape_name(std::string_view name) {
  std::string out(name);
  switch (blendshape_side(name)) {
    case Side::kLeft: out.back() = 'R'; break;
    case Side::kRight: out.back() = 'L'; break;
    case Side::kNone: break;
  }
  return out;
}

bool is_valid_nats_subject(std::string_view s, bool wildcards) {
  if (s.empty() || s.size() > kMaxNatsSubjectBytes) return false;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && s[i] != '.') {
      const auto c = static_cast<unsigned char>(s[i]);
      if (c <= 0x20 || c == 0x7f) return false;
      continue;
    }
    const std::string_view token = s.substr(start, i - start);
    if (token.empty()) return false;
    if (token.find_first_of("*>") != std::string_view::npos) {
      if (!wildcards || token.size() != 1) return false;
      if (token == ">" && i != s.size()) return false;
    }
    start = i + 1;
  }
  return true;
}

}  // namespace avateer::schema
