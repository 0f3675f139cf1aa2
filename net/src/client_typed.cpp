// Client's typed helpers: our four wire messages, encoded on publish and verified on receipt.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "client_impl.h"

namespace avateer::net {
namespace {

constexpr std::size_t kMaxTrackedSubjects = 4096;  // bounds the memory a hostile publisher can make us use

// Per-subject sequence tracking for SubscriptionStats::lost and sequence_resets. Used only on
// the (serialised) delivery path of one Subscription.
class SequenceTracker {
 public:
  void observe(std::string_view subject, std::uint64_t sequence, SubscriptionCounters& c) {
    key_.assign(subject);
    auto it = last_.find(key_);
    if (it == last_.end()) {
      if (last_.size() < kMaxTrackedSubjects) last_.emplace(key_, sequence);
      return;
    }
    const std::uint64_t previous = it->second;
    if (sequence > previous) {
      if (sequence - previous > 1) c.lost.fetch_add(sequence - previous - 1, std::memory_order_relaxed);
    } else {
      c.sequence_resets.fetch_add(1, std::memory_order_relaxed);
    }
    it->second = sequence;
  }

 private:
  std::string key_;  // reused, so that a known subject costs no allocation
  std::unordered_map<std::string, std::uint64_t> last_;
};

// libnats hands over a payload that directly follows its subject in one allocation, so its
// address has no alignment (it depends on the subject's length). FlatBuffers reads scalars in
// place and needs the buffer aligned, so a misaligned payload is copied into `scratch` first
// (reused: no allocation once it is large enough).
std::span<const std::uint8_t> aligned(std::span<const std::uint8_t> data, std::vector<std::max_align_t>& scratch) {
  if (reinterpret_cast<std::uintptr_t>(data.data()) % alignof(std::max_align_t) == 0) return data;
  scratch.resize((data.size() + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t));
  std::memcpy(scratch.data(), data.data(), data.size());
  return {reinterpret_cast<const std::uint8_t*>(scratch.data()), data.size()};
}

void reject(SubscriptionCounters& c, const std::function<void(const Error&)>& on_malformed, const Error& e) {
  c.malformed.fetch_add(1, std::memory_order_relaxed);
  if (on_malformed) on_malformed(e);
}

// The size limit and the subject's channel, before any decoding.
Result<Channel> check_envelope(const MessageView& m, Stream stream, std::size_t max_bytes) {
  if (m.data.size() > max_bytes) {
    return Error(ErrorKind::kTooLarge, printable_subject(m.subject), "",
                 std::to_string(m.data.size()) + " bytes, the limit is " + std::to_string(max_bytes));
  }
  Result<Channel> ch = parse_channel_subject(m.subject);
  if (!ch) return ch.error();
  if (ch->stream != stream) {
    return Error(ErrorKind::kInvalid, printable_subject(m.subject), "stream",
                 std::string("expected ") + to_string(stream) + ", found " + to_string(ch->stream));
  }
  return ch;
}

Status check_same(const std::string& subject, const char* field, const std::string& in_message, const std::string& in_subject) {
  if (in_message == in_subject) return Ok{};
  return Error(ErrorKind::kInvalid, subject, field,
               "the message says \"" + printable_subject(in_message) + "\" but the subject says \"" + in_subject + "\"");
}

// A DeliveryHandler that checks, decodes and validates one message type, then calls `cb`.
// Decode: Result<T>(span, source). Check: Status(const Channel&, const T&, subject).
// Sequence: optional<uint64_t>(const T&) for gap counting.
// Frames with a capture time: the time (monotonic ns on the capturer), for StreamStats.
std::optional<std::int64_t> capture_time_of(const schema::SkeletonFrame& f) { return f.capture_time_ns; }
std::optional<std::int64_t> capture_time_of(const schema::FaceFrame& f) { return f.capture_time_ns; }
template <class T>
std::optional<std::int64_t> capture_time_of(const T&) {
  return std::nullopt;
}

template <class T, class Decode, class Check, class Sequence>
DeliveryHandler typed_handler(std::function<void(const Channel&, T)> cb, Stream stream, const SubscribeOptions& options, Decode decode, Check check,
                              Sequence sequence) {
  return [cb = std::move(cb), stream, max = options.max_message_bytes, on_bad = options.on_malformed, decode, check, sequence,
          stats = options.channel_stats, offset_of = options.capture_clock_offset, local_offset = wall_clock_offset_ns(), tracker = SequenceTracker{},
          scratch = std::vector<std::max_align_t>{}](natsConnection*, const MessageView& m, SubscriptionCounters& c) mutable {
    Result<Channel> ch = check_envelope(m, stream, max);
    if (!ch) return reject(c, on_bad, ch.error());
    const std::string subject(m.subject);
    Result<T> value = decode(aligned(m.data, scratch), subject);
    if (!value) return reject(c, on_bad, value.error());
    if (Status s = check(*ch, *value, subject); !s) return reject(c, on_bad, s.error());
    const std::optional<std::uint64_t> seq = sequence(*value);
    if (seq) tracker.observe(m.subject, *seq, c);
    if (stats && seq) {
      if (const std::optional<std::int64_t> captured = capture_time_of(*value)) {
        const std::int64_t offset = offset_of ? offset_of(*ch) : local_offset;
        std::int64_t captured_wall = 0;  // a hostile capture time or offset may not overflow
        if (!__builtin_add_overflow(*captured, offset, &captured_wall)) {
          stats->on_frame(*ch, *seq, captured_wall, wall_clock_ns(), m.data.size());
        }
      }
    }
    c.delivered.fetch_add(1, std::memory_order_relaxed);
    cb(*ch, std::move(value).value());
  };
}

template <class T>
Status check_user(const Channel& ch, const T& v, const std::string& subject) {
  return check_same(subject, "user", v.user, ch.user);
}

Result<std::vector<std::string>> subjects_for(const ChannelFilter& filter, Stream stream) { return filter_subjects(filter, stream); }

}  // namespace

// --- publish

namespace {
Status publish_encoded(Client& client, Result<std::vector<std::uint8_t>> bytes, Result<std::string> subject) {
  if (!subject) return subject.error();
  if (!bytes) return bytes.error().with_source(subject.value());
  return client.publish(subject.value(), bytes.value());
}
}  // namespace

Status Client::publish_body(std::string_view room, const schema::SkeletonFrame& frame) {
  return publish_encoded(*this, schema::encode_skeleton_frame(frame), channel_subject(room, frame.user, Stream::kBody));
}

Status Client::publish_face(std::string_view room, const schema::FaceFrame& frame, const schema::FaceEncodeOptions& encode) {
  return publish_encoded(*this, schema::encode_face_frame(frame, encode), channel_subject(room, frame.user, Stream::kFace));
}

Status Client::publish_texture(std::string_view room, const schema::TextureFrame& frame) {
  return publish_encoded(*this, schema::encode_texture_frame(frame), channel_subject(room, frame.user, Stream::kTexture));
}

Status Client::publish_announce(const schema::ChannelAnnounce& announce) {
  return publish_encoded(*this, schema::encode_channel_announce(announce), channel_subject(announce.room, announce.user, Stream::kAnnounce));
}

// --- subscribe

Result<Subscription> Client::subscribe_body(const ChannelFilter& filter, SkeletonHandler handler, const SubscribeOptions& options) {
  if (!handler) return Error(ErrorKind::kInvalid, "subscribe_body", "handler", "empty callback");
  Result<std::vector<std::string>> subjects = subjects_for(filter, Stream::kBody);
  if (!subjects) return subjects.error();
  auto deliver = typed_handler<schema::SkeletonFrame>(std::move(handler), Stream::kBody, options, schema::decode_skeleton_frame,
                                                      check_user<schema::SkeletonFrame>,
                                                      [](const schema::SkeletonFrame& f) { return std::optional<std::uint64_t>(f.sequence); });
  return detail::SubscriptionFactory::make(impl_->nc, subjects.value(), std::move(deliver), options);
}

Result<Subscription> Client::subscribe_face(const ChannelFilter& filter, FaceHandler handler, const SubscribeOptions& options) {
  if (!handler) return Error(ErrorKind::kInvalid, "subscribe_face", "handler", "empty callback");
  Result<std::vector<std::string>> subjects = subjects_for(filter, Stream::kFace);
  if (!subjects) return subjects.error();
  auto deliver =
      typed_handler<schema::FaceFrame>(std::move(handler), Stream::kFace, options, schema::decode_face_frame, check_user<schema::FaceFrame>,
                                       [](const schema::FaceFrame& f) { return std::optional<std::uint64_t>(f.sequence); });
  return detail::SubscriptionFactory::make(impl_->nc, subjects.value(), std::move(deliver), options);
}

Result<Subscription> Client::subscribe_texture(const ChannelFilter& filter, TextureHandler handler, const SubscribeOptions& options) {
  if (!handler) return Error(ErrorKind::kInvalid, "subscribe_texture", "handler", "empty callback");
  Result<std::vector<std::string>> subjects = subjects_for(filter, Stream::kTexture);
  if (!subjects) return subjects.error();
  auto deliver = typed_handler<schema::TextureFrame>(std::move(handler), Stream::kTexture, options, schema::decode_texture_frame,
                                                     check_user<schema::TextureFrame>,
                                                     [](const schema::TextureFrame&) { return std::optional<std::uint64_t>(); });
  return detail::SubscriptionFactory::make(impl_->nc, subjects.value(), std::move(deliver), options);
}

Result<Subscription> Client::subscribe_announce(const ChannelFilter& filter, AnnounceHandler handler, const SubscribeOptions& options) {
  if (!handler) return Error(ErrorKind::kInvalid, "subscribe_announce", "handler", "empty callback");
  Result<std::vector<std::string>> subjects = subjects_for(filter, Stream::kAnnounce);
  if (!subjects) return subjects.error();
  auto check = [](const Channel& ch, const schema::ChannelAnnounce& a, const std::string& subject) -> Status {
    if (Status s = check_same(subject, "room", a.room, ch.room); !s) return s;
    return check_same(subject, "user", a.user, ch.user);
  };
  auto deliver = typed_handler<schema::ChannelAnnounce>(std::move(handler), Stream::kAnnounce, options, schema::decode_channel_announce, check,
                                                        [](const schema::ChannelAnnounce&) { return std::optional<std::uint64_t>(); });
  return detail::SubscriptionFactory::make(impl_->nc, subjects.value(), std::move(deliver), options);
}

}  // namespace avateer::net
