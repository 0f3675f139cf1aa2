#include "avateer/net/channel.h"

#include <algorithm>
#include <array>

#include "avateer/data_schema/names.h"

namespace avateer::net {
namespace {

constexpr std::size_t kPrintableSubjectBytes = 80;

Error invalid(std::string source, std::string field, std::string what) {
  return Error(ErrorKind::kInvalid, std::move(source), std::move(field), std::move(what));
}

Status check_name(std::string_view name, const std::string& source, const std::string& field) {
  if (!schema::is_valid_channel_name(name)) {
    return invalid(source, field, "\"" + printable_subject(name) + "\" is not 1-64 of [A-Za-z0-9_-]");
  }
  return Ok{};
}

std::string join(std::string_view room, std::string_view user_or_star, std::string_view last) {
  std::string s;
  s.reserve(kSubjectPrefix.size() + room.size() + user_or_star.size() + last.size() + 3);
  s.append(kSubjectPrefix).append(".").append(room).append(".").append(user_or_star).append(".").append(last);
  return s;
}

}  // namespace

const char* to_string(Stream stream) {
  switch (stream) {
    case Stream::kBody: return "body";
    case Stream::kFace: return "face";
    case Stream::kTexture: return "texture";
    case Stream::kAnnounce: return "announce";
  }
  return "?";
}

std::optional<Stream> parse_stream(std::string_view token) {
  for (Stream s : kAllStreams) {
    if (token == to_string(s)) return s;
  }
  return std::nullopt;
}

Result<std::string> channel_subject(std::string_view room, std::string_view user, Stream stream) {
  if (Status s = check_name(room, "channel", "room"); !s) return s.error();
  if (Status s = check_name(user, "channel", "user"); !s) return s.error();
  return join(room, user, to_string(stream));
}

Result<std::string> channel_subject(const Channel& channel) { return channel_subject(channel.room, channel.user, channel.stream); }

Result<Channel> parse_channel_subject(std::string_view subject) {
  const std::string source = printable_subject(subject);
  if (subject.size() > kMaxChannelSubjectBytes) {
    return invalid(source, "",
                   std::to_string(subject.size()) + " bytes, longer than any channel subject (" + std::to_string(kMaxChannelSubjectBytes) + ")");
  }
  std::array<std::string_view, 4> tokens;
  std::size_t count = 0, start = 0;
  for (std::size_t i = 0; i <= subject.size(); ++i) {
    if (i == subject.size() || subject[i] == '.') {
      if (count == tokens.size()) return invalid(source, "", "more than 4 tokens (expected avateer.<room>.<user>.<stream>)");
      tokens[count++] = subject.substr(start, i - start);
      start = i + 1;
    }
  }
  if (count != tokens.size()) {
    return invalid(source, "", std::to_string(count) + " tokens, expected 4 (avateer.<room>.<user>.<stream>)");
  }
  if (tokens[0] != kSubjectPrefix) return invalid(source, "prefix", "expected \"avateer\"");
  if (Status s = check_name(tokens[1], source, "room"); !s) return s.error();
  if (Status s = check_name(tokens[2], source, "user"); !s) return s.error();
  const std::optional<Stream> stream = parse_stream(tokens[3]);
  if (!stream) return invalid(source, "stream", "expected body, face, texture or announce");
  return Channel{std::string(tokens[1]), std::string(tokens[2]), *stream};
}

Result<std::string> room_pattern(std::string_view room, std::optional<Stream> stream) {
  if (Status s = check_name(room, "channel pattern", "room"); !s) return s.error();
  return join(room, "*", stream ? to_string(*stream) : "*");
}

Result<std::string> user_pattern(std::string_view room, std::string_view user, std::optional<Stream> stream) {
  if (Status s = check_name(room, "channel pattern", "room"); !s) return s.error();
  if (Status s = check_name(user, "channel pattern", "user"); !s) return s.error();
  return join(room, user, stream ? to_string(*stream) : "*");
}

bool ChannelFilter::matches(const Channel& channel) const {
  if (channel.room != room) return false;
  return users.empty() || std::find(users.begin(), users.end(), channel.user) != users.end();
}

Result<std::vector<std::string>> filter_subjects(const ChannelFilter& filter, std::optional<Stream> stream) {
  if (Status s = check_name(filter.room, "channel filter", "room"); !s) return s.error();
  if (filter.users.empty()) return std::vector<std::string>{join(filter.room, "*", stream ? to_string(*stream) : "*")};
  if (filter.users.size() > kMaxFilterUsers) {
    return invalid(
        "channel filter", "users",
        std::to_string(filter.users.size()) + " users, the limit is " + std::to_string(kMaxFilterUsers) + " (subscribe to the room instead)");
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < filter.users.size(); ++i) {
    const std::string& user = filter.users[i];
    if (Status s = check_name(user, "channel filter", "users[" + std::to_string(i) + "]"); !s) return s.error();
    std::string subject = join(filter.room, user, stream ? to_string(*stream) : "*");
    if (std::find(out.begin(), out.end(), subject) == out.end()) out.push_back(std::move(subject));
  }
  return out;
}

bool is_valid_subject(std::string_view subject, SubjectUse use) { return schema::is_valid_nats_subject(subject, use == SubjectUse::kSubscribe); }

std::string printable_subject(std::string_view subject) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  const std::size_t n = std::min(subject.size(), kPrintableSubjectBytes);
  out.reserve(n + 8);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(subject[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out.push_back(static_cast<char>(c));
    } else {
      out.append("\\x").push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  if (subject.size() > n) out.append("...");
  return out;
}

}  // namespace avateer::net
