// avateer/net/channel.h — channel names: the NATS subjects that avateer's messages travel on.
//
// A channel is one stream of one user in one room, and its subject is
//
//     avateer.<room>.<user>.<stream>        stream = body | face | texture | announce
//
// Rooms and users are 1-64 characters of [A-Za-z0-9_-] (data_schema/names.h), so a name can never
// contain '.', '*', '>' or white space, and a subject built here always has exactly four tokens.
// A capturer owns `avateer.<room>.<me>.*`; a renderer subscribes to a whole room
// (`avateer.<room>.*.*`) or to chosen users (one pattern per user, `avateer.<room>.<user>.*`).
//
//   Result<std::string> s = channel_subject("lab", "alice", Stream::kBody);  // "avateer.lab.alice.body"
//   Result<Channel> c = parse_channel_subject(msg.subject);                  // validates every token
//   if (!c) { /* a hostile or foreign subject: c.error() names it */ }
//   Result<std::vector<std::string>> subs = filter_subjects({"lab", {"alice", "bob"}}, Stream::kFace);
//   // {"avateer.lab.alice.face", "avateer.lab.bob.face"}
//
// Everything here is a pure function of its arguments (no network); thread-safe.
// Failures return an Error of kind kInvalid whose source is the offending subject (or "channel")
// and whose field is the token ("room", "user", "stream", ...).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/names.h"
#include "avateer/data_schema/result.h"

namespace avateer::net {

// The first token of every avateer subject.
inline constexpr std::string_view kSubjectPrefix = "avateer";
// The longest subject parse_channel_subject() looks at: "avateer." + 64 + "." + 64 + "." + "announce".
// Anything longer is rejected before it is split, so a hostile subject costs O(1).
inline constexpr std::size_t kMaxChannelSubjectBytes = 7 + 1 + 64 + 1 + 64 + 1 + 8;
// The longest subject Client accepts for publish or subscribe (NATS itself has no fixed limit).
inline constexpr std::size_t kMaxSubjectBytes = schema::kMaxNatsSubjectBytes;

// The last token of a channel subject.
enum class Stream { kBody, kFace, kTexture, kAnnounce };
inline constexpr Stream kAllStreams[] = {Stream::kBody, Stream::kFace, Stream::kTexture, Stream::kAnnounce};

// "body", "face", "texture", "announce".
const char* to_string(Stream stream);
// The stream a token names, or nullopt for anything else (case-sensitive: "Body" is not a stream).
std::optional<Stream> parse_stream(std::string_view token);

// One channel: who (room, user) and what (stream).
struct Channel {
  std::string room;
  std::string user;
  Stream stream = Stream::kBody;
  bool operator==(const Channel&) const = default;
};

// `avateer.<room>.<user>.<stream>`. Fails (kInvalid, field "room" or "user") when a name is not
// 1-64 of [A-Za-z0-9_-].
Result<std::string> channel_subject(std::string_view room, std::string_view user, Stream stream);
Result<std::string> channel_subject(const Channel& channel);

// The channel a subject names. Strict: exactly four '.'-separated tokens, the first exactly
// "avateer", valid room and user names, a known stream. Wildcards, empty tokens, white space,
// control bytes, upper-case prefixes and over-long input are all rejected (kInvalid, with the
// subject, shortened to 80 bytes and with non-printable bytes escaped, as the source).
Result<Channel> parse_channel_subject(std::string_view subject);

// `avateer.<room>.*.*` (every user, every stream), or `avateer.<room>.*.<stream>` when a stream
// is given. Fails when the room name is invalid.
Result<std::string> room_pattern(std::string_view room, std::optional<Stream> stream = std::nullopt);

// `avateer.<room>.<user>.*`, or the exact channel subject when a stream is given.
Result<std::string> user_pattern(std::string_view room, std::string_view user, std::optional<Stream> stream = std::nullopt);

// Which channels a renderer wants: a whole room (users empty) or chosen users in it.
struct ChannelFilter {
  std::string room;
  std::vector<std::string> users;  // empty: everyone in the room
  bool operator==(const ChannelFilter&) const = default;

  // Whether a channel passes this filter (same room; user listed, or the list empty).
  bool matches(const Channel& channel) const;
};

// The subscription subjects for a filter: one room pattern when users is empty, else one
// user pattern per distinct user (in first-seen order; duplicates are dropped). With a stream,
// every pattern names that stream only. Fails on an invalid room or user name (the field is
// "users[i]"), or when more than kMaxFilterUsers users are listed.
inline constexpr std::size_t kMaxFilterUsers = 256;
Result<std::vector<std::string>> filter_subjects(const ChannelFilter& filter, std::optional<Stream> stream = std::nullopt);

// What a subject may be used for: publishing needs a literal subject; subscribing may use the
// NATS wildcards '*' (one whole token) and '>' (the whole last token).
enum class SubjectUse { kPublish, kSubscribe };

// Whether `subject` is a well-formed NATS subject for `use`: 1..kMaxSubjectBytes bytes,
// non-empty '.'-separated tokens, no white space or control bytes, wildcards only as whole tokens
// (and only for kSubscribe). This is the generic NATS rule; channel subjects are stricter.
bool is_valid_subject(std::string_view subject, SubjectUse use);

// A subject made safe to quote in an error message: at most 80 bytes (then "..."), with bytes
// outside printable ASCII written as \xNN.
std::string printable_subject(std::string_view subject);

}  // namespace avateer::net
