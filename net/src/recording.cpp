// Recording channels to a file (Recorder) and replaying a recording with its timing (replay).
#include "avateer/net/recording.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <utility>

#include "avateer/data_schema/names.h"
#include "avateer/net/assets.h"
#include "avateer/net/channel.h"
#include "avateer/net/stream_stats.h"

namespace avateer::net {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kMinSpeed = 0.001;
constexpr double kMaxSpeed = 1000.0;
constexpr std::int64_t kMinLoopPassNs = 1'000'000;  // a looped pass lasts at least 1 ms: no busy loop

Error invalid(std::string source, std::string field, std::string what) {
  return Error(ErrorKind::kInvalid, std::move(source), std::move(field), std::move(what));
}

}  // namespace

// --- Recorder ------------------------------------------------------------------------------------

struct Recorder::State {
  State(schema::RecordingWriter w, schema::RecordingHeader h, Clock::time_point t0, std::function<void(const Error&)> refused)
      : writer(std::move(w)), header(std::move(h)), start(t0), on_refused(std::move(refused)) {}

  // On the delivery thread: one message into the file.
  void record(const MessageView& m) {
    std::lock_guard lock(mu);
    if (stopped || stats.failed) return;
    const std::int64_t offset = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
    Status s = writer.append(m.subject, offset, m.data);
    if (s) {
      ++stats.messages;
      stats.bytes += m.data.size();
    } else if (s.error().kind() == ErrorKind::kIo) {
      stats.failed = true;
      error = s.error();
    } else {
      ++stats.refused;
      if (on_refused) on_refused(s.error());
    }
  }

  mutable std::mutex mu;
  schema::RecordingWriter writer;  // under mu
  const schema::RecordingHeader header;
  const Clock::time_point start;
  const std::function<void(const Error&)> on_refused;
  RecorderStats stats;         // under mu; dropped is filled in on reading
  std::optional<Error> error;  // under mu: the I/O error that broke the file
  bool stopped = false;        // under mu: stop() or abandon() has run
};

Result<Recorder> Recorder::start(Client& client, const std::vector<std::string>& patterns, const std::filesystem::path& path,
                                 const RecorderOptions& options) {
  if (patterns.empty()) return invalid("recorder", "patterns", "no patterns to record");
  for (std::size_t i = 0; i < patterns.size(); ++i) {
    if (!is_valid_subject(patterns[i], SubjectUse::kSubscribe)) {
      return invalid(printable_subject(patterns[i]), "patterns[" + std::to_string(i) + "]", "not a NATS subscription pattern");
    }
  }
  schema::RecordingHeader header;
  header.patterns = patterns;
  header.start_wall_clock_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  const Clock::time_point t0 = Clock::now();
  Result<schema::RecordingWriter> writer = schema::RecordingWriter::create(path, header);
  if (!writer) return writer.error();
  auto state = std::make_shared<State>(std::move(writer).value(), std::move(header), t0, options.on_refused);
  Result<Subscription> sub = client.subscribe(
      patterns, [state](const MessageView& m) { state->record(m); }, options.subscribe);
  if (!sub) return sub.error();  // ~State abandons the file
  if (Status f = client.flush(options.flush_timeout); !f) return f.error();
  return Recorder(std::move(state), std::move(sub).value());
}

Recorder::Recorder(std::shared_ptr<State> state, Subscription subscription) : state_(std::move(state)), subscription_(std::move(subscription)) {}

Recorder::Recorder(Recorder&&) noexcept = default;

Recorder& Recorder::operator=(Recorder&& other) noexcept {
  if (this != &other) {
    abandon();
    subscription_ = std::move(other.subscription_);
    state_ = std::move(other.state_);
  }
  return *this;
}

Recorder::~Recorder() { abandon(); }

RecorderStats Recorder::stats() const {
  if (!state_) return {};
  // The subscription's counters first, without our lock (the callback takes it).
  const std::uint64_t dropped = subscription_.active() ? subscription_.stats().dropped : 0;
  std::lock_guard lock(state_->mu);
  RecorderStats s = state_->stats;
  if (!state_->stopped) s.dropped = dropped;
  return s;
}

Result<RecorderStats> Recorder::stop() {
  if (!state_) return invalid("recorder", "", "empty (moved from)");
  {
    std::lock_guard lock(state_->mu);
    if (state_->stopped) return invalid(state_->writer.path().string(), "", "already stopped");
  }
  const std::uint64_t dropped = subscription_.stats().dropped;
  subscription_.reset();  // waits for a running callback; none runs after this
  std::lock_guard lock(state_->mu);
  state_->stopped = true;
  state_->stats.dropped = dropped;
  if (state_->error) {
    state_->writer.abandon();
    return *state_->error;
  }
  if (Status s = state_->writer.finish(); !s) {
    state_->stats.failed = true;
    state_->error = s.error();
    return s.error();
  }
  return state_->stats;
}

void Recorder::abandon() {
  if (!state_) return;
  subscription_.reset();
  std::lock_guard lock(state_->mu);
  state_->stopped = true;
  state_->writer.abandon();
}

const std::filesystem::path& Recorder::path() const { return state_->writer.path(); }
const schema::RecordingHeader& Recorder::header() const { return state_->header; }

// --- replay --------------------------------------------------------------------------------------

Result<std::string> subject_in_room(std::string_view subject, std::string_view room) {
  const std::string source = printable_subject(subject);
  if (!schema::is_valid_channel_name(room)) {
    return invalid(source, "room", "cannot replay into room \"" + printable_subject(room) + "\": not 1-64 of [A-Za-z0-9_-]");
  }
  const std::size_t first = subject.find('.');
  const std::size_t second = first == std::string_view::npos ? first : subject.find('.', first + 1);
  const bool shaped = second != std::string_view::npos && subject.substr(0, first) == kSubjectPrefix &&
                      schema::is_valid_channel_name(subject.substr(first + 1, second - first - 1)) && second + 1 < subject.size();
  if (!shaped) {
    return invalid(source, "room", "not an avateer.<room>.<...> subject, so it cannot be moved to room \"" + std::string(room) + "\"");
  }
  std::string out;
  out.reserve(subject.size() + room.size());
  out.append(kSubjectPrefix).append(".").append(room).append(subject.substr(second));
  if (!is_valid_subject(out, SubjectUse::kPublish)) {
    return invalid(source, "room", "in room \"" + std::string(room) + "\" it is not a valid subject (" + std::to_string(out.size()) + " bytes)");
  }
  return out;
}

namespace {

// What replay() publishes for each message: the subject, and a rewritten payload when one is
// needed (announces moved to another room).
struct Plan {
  std::vector<std::string> subjects;                               // empty: the recorded subjects
  std::vector<std::optional<std::vector<std::uint8_t>>> payloads;  // empty, or one per message
};

Result<Plan> plan_replay(const schema::Recording& recording, const std::string& room) {
  Plan plan;
  if (room.empty()) return plan;
  plan.subjects.reserve(recording.messages.size());
  plan.payloads.resize(recording.messages.size());
  for (std::size_t i = 0; i < recording.messages.size(); ++i) {
    const schema::RecordedMessage& m = recording.messages[i];
    Result<std::string> subject = subject_in_room(m.subject, room);
    if (!subject)
      return invalid("recording", "messages[" + std::to_string(i) + "].subject", subject.error().source() + ": " + subject.error().what());
    Result<Channel> channel = parse_channel_subject(*subject);
    if (channel && channel->stream == Stream::kAnnounce) {
      // A receiver checks the announce's room against the subject's: move it too. A payload that
      // does not decode is replayed as recorded (receivers refuse it either way).
      Result<schema::ChannelAnnounce> a = schema::decode_channel_announce(m.payload, m.subject);
      if (a) {
        a->room = room;
        if (auto bytes = schema::encode_channel_announce(*a)) plan.payloads[i] = std::move(bytes).value();
      }
    }
    plan.subjects.push_back(std::move(subject).value());
  }
  return plan;
}

}  // namespace

Result<ReplayStats> replay(Client& client, const schema::Recording& recording, const ReplayOptions& options) {
  if (!std::isfinite(options.speed) || options.speed < kMinSpeed || options.speed > kMaxSpeed) {
    return invalid("replay", "speed", std::to_string(options.speed) + ", expected 0.001..1000");
  }
  if (options.loop && !options.stop.stop_possible()) return invalid("replay", "loop", "a looping replay needs a stop token");
  if (Status s = schema::validate(recording); !s) return s.error();
  Result<Plan> plan = plan_replay(recording, options.room);
  if (!plan) return plan.error();

  const auto& messages = recording.messages;
  ReplayStats stats;
  const Clock::time_point t0 = Clock::now();
  if (messages.empty()) {
    stats.passes = 1;
    return stats;
  }
  const std::int64_t lead = options.skip_leading_silence ? messages.front().time_offset_ns : 0;
  const std::int64_t pass_ns = std::max(messages.back().time_offset_ns - lead, kMinLoopPassNs);
  std::mutex mu;  // only for the interruptible wait
  std::condition_variable_any cv;
  std::int64_t pass_start = 0;  // recording time at the start of this pass, ns
  Clock::time_point last = t0;
  for (;;) {
    for (std::size_t i = 0; i < messages.size() && !stats.stopped; ++i) {
      const schema::RecordedMessage& m = messages[i];
      const double at_ns = static_cast<double>(pass_start + (m.time_offset_ns - lead)) / options.speed;
      const Clock::time_point deadline = t0 + std::chrono::nanoseconds(std::llround(at_ns));
      if (options.stop.stop_requested()) {
        stats.stopped = true;
        break;
      }
      if (deadline > Clock::now()) {
        std::unique_lock lock(mu);
        cv.wait_until(lock, options.stop, deadline, [] { return false; });
        if (options.stop.stop_requested()) {
          stats.stopped = true;
          break;
        }
      }
      const std::string& subject = plan->subjects.empty() ? m.subject : plan->subjects[i];
      const std::vector<std::uint8_t>& payload = !plan->payloads.empty() && plan->payloads[i] ? *plan->payloads[i] : m.payload;
      if (Status s = client.publish(subject, payload); !s) return s.error();
      last = Clock::now();
      stats.max_lateness = std::max(stats.max_lateness, std::chrono::duration_cast<std::chrono::nanoseconds>(last - deadline));
      ++stats.messages;
      stats.bytes += payload.size();
    }
    if (stats.stopped) break;
    ++stats.passes;
    if (!options.loop) break;
    pass_start += pass_ns;
  }
  stats.elapsed = std::chrono::duration_cast<std::chrono::nanoseconds>((stats.stopped ? Clock::now() : last) - t0);
  if (stats.messages > 0) {
    if (Status f = client.flush(options.flush_timeout); !f) return f.error();
  }
  return stats;
}

Result<OwnRecording> start_own_recording(const std::filesystem::path& path, const schema::ChannelAnnounce& announce, std::int64_t start_monotonic_ns,
                                         const std::vector<OwnAsset>& assets) {
  auto pattern = user_pattern(announce.room, announce.user);
  if (!pattern) return pattern.error();
  auto subject = channel_subject(announce.room, announce.user, Stream::kAnnounce);
  if (!subject) return subject.error();
  auto bytes = schema::encode_channel_announce(announce);
  if (!bytes) return bytes.error();
  schema::RecordingHeader h;
  // The id's dots make more tokens after _asset: hence ">".
  h.patterns = {*pattern, std::string(kSubjectPrefix) + "." + announce.room + "." + announce.user + "." + std::string(kAssetToken) + ".>"};
  h.start_wall_clock_ns = start_monotonic_ns + wall_clock_offset_ns();
  auto w = schema::RecordingWriter::create(path, h);
  if (!w) return w.error();
  OwnRecording r{std::move(w).value(), 0};
  if (Status s = r.writer.append(*subject, 0, *bytes); !s) return s.error();
  ++r.records;
  for (const OwnAsset& a : assets) {
    auto asset = asset_subject(announce.room, announce.user, a.info.id);
    if (!asset) return asset.error();
    auto replies = asset_replies(a.bytes);
    if (!replies) return replies.error();
    for (const std::vector<std::uint8_t>& reply : *replies) {
      if (Status s = r.writer.append(*asset, 0, reply); !s) return s.error();
      ++r.records;
    }
  }
  return r;
}

}  // namespace avateer::net
