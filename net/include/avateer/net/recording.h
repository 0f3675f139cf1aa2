// avateer/net/recording.h — record channels to a file, and replay a recording with its timing.
//
// A `Recorder` subscribes to a set of patterns (a room: room_pattern("lab"); chosen users:
// filter_subjects(...)) and writes every raw message it receives — subject, payload bytes exactly
// as published, arrival time on std::chrono::steady_clock relative to the start — to a recording
// file (data_schema/recording.h, docs/recording.md) through a RecordingWriter, until stop().
// `replay()` publishes a recording's messages at their original time offsets (or faster, or
// slower), optionally into another room. Together they serve tests, demos and debugging.
//
//   Result<std::string> room = room_pattern("lab");
//   Result<Recorder> rec = Recorder::start(client, {*room}, "session.avrec");
//   ...                                             // messages arrive and are written as they come
//   Result<RecorderStats> done = rec->stop();       // session.avrec now holds them all
//
//   Result<schema::Recording> r = schema::read_recording("session.avrec");
//   Result<ReplayStats> s = replay(client, *r, {.room = "demo", .speed = 2.0});
//   // or in the background, stoppable:
//   std::jthread t([&](std::stop_token st) { (void)replay(client, *r, {.loop = true, .stop = st}); });
//
// Ownership: a Recorder owns its Subscription and its RecordingWriter, not the Client: the
// Client is used only in start(), and may be destroyed before the Recorder (recording then
// simply stops receiving). Movable, not copyable; a moved-from Recorder may only be assigned to
// or destroyed.
// Threading: the Recorder's callback runs on libnats's delivery thread and takes the Recorder's
// lock around each write, so the file sees one message at a time, in arrival order. stats() may
// be called from any thread while recording; stop(), abandon(), moving and destroying must not
// race with another call on the same Recorder (nor be made from the callback).
// replay() blocks the calling thread until the recording is done, stopped or fails; it may run
// concurrently with other use of the same Client.
// Failures are returned, never thrown or printed (kInvalid: bad patterns, path or options;
// kIo: the file or the connection; kTooLarge: a payload above the server's max_payload).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stop_token>
#include <string>
#include <vector>

#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/client.h"
#include "avateer/net/subscription.h"

namespace avateer::net {

struct RecorderOptions {
  // libnats's queue limits for the recorder's subscription (max_message_bytes and on_malformed
  // are not used: every message is recorded as it is, up to schema::kMaxMessageBytes).
  SubscribeOptions subscribe;
  // start() waits this long for the server to confirm the subscription (a flush), so that every
  // message published after start() returns is recorded.
  std::chrono::milliseconds flush_timeout{2000};
  // Told why a received message was not recorded (a payload above schema::kMaxMessageBytes, a
  // subject above 1024 bytes). Runs on the delivery thread under the Recorder's lock; must not
  // throw and must not call the Recorder. May be empty.
  std::function<void(const Error&)> on_refused;
};

// Counters since start(). received = messages + refused (+ what arrived after an I/O error).
struct RecorderStats {
  std::uint64_t messages = 0;  // messages written to the recording
  std::uint64_t bytes = 0;     // their payload bytes
  std::uint64_t refused = 0;   // received but not recordable (see RecorderOptions::on_refused)
  std::uint64_t dropped = 0;   // discarded by libnats because the recorder fell behind
  bool failed = false;         // an I/O error stopped the recording; stop() returns it
  bool operator==(const RecorderStats&) const = default;
};

class Recorder {
 public:
  // Subscribes `client` to `patterns` (1..256 NATS subscription subjects, wildcards allowed) and
  // starts writing `path` (through "<path>.<pid>-<n>.partial", renamed into place by stop()).
  // The recording's start — offset 0 and header.start_wall_clock_ns — is taken just before the
  // subscription is made. Fails (kInvalid) on bad patterns, (kIo) when the file cannot be
  // created, the connection is closed or the flush times out; nothing is left on disk then.
  static Result<Recorder> start(Client& client, const std::vector<std::string>& patterns, const std::filesystem::path& path,
                                const RecorderOptions& options = {});

  Recorder(Recorder&&) noexcept;
  Recorder& operator=(Recorder&&) noexcept;  // abandons this one first
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  ~Recorder();  // abandon() unless stopped: a recording is kept only by an explicit stop()

  // A snapshot of the counters; any thread.
  RecorderStats stats() const;
  // Unsubscribes (waiting for a running callback), then finishes the file: after success the
  // recording is at path(), complete. Messages still in flight are not recorded: to catch
  // everything, flush the publishers and wait until stats().messages says so before stopping.
  // Returns the final counters, or the I/O error that broke the recording (the file is then
  // removed). A second call fails (kInvalid).
  Result<RecorderStats> stop();
  // Unsubscribes and removes the temporary file; nothing is written to path(). Idempotent.
  void abandon();

  const std::filesystem::path& path() const;
  const schema::RecordingHeader& header() const;

  struct State;  // defined in net/src

 private:
  Recorder(std::shared_ptr<State> state, Subscription subscription);
  std::shared_ptr<State> state_;
  Subscription subscription_;
};

struct ReplayOptions {
  // Empty: publish on the recorded subjects. Otherwise the room to replay into (1-64 of
  // [A-Za-z0-9_-]): the second token of every subject `avateer.<room>.<...>` is replaced, and
  // the `room` field of ChannelAnnounce payloads with it (a receiver checks that it matches the
  // subject). A recorded subject of another shape cannot be moved: replay() then fails before
  // publishing anything.
  std::string room;
  // Playback rate: 2 plays twice as fast (offsets halved). Finite, 0.001..1000.
  double speed = 1.0;
  // Start again after the last message, until stopped: each pass lasts the last message's offset
  // (at least 1 ms). Needs a `stop` token that can be stopped.
  bool loop = false;
  // Publish the first message at once instead of waiting for its recorded offset.
  bool skip_leading_silence = false;
  // Ends the replay early (between messages, waking any wait at once). Default: never.
  std::stop_token stop;
  // After the last message, replay() waits this long for the server to have everything (flush).
  std::chrono::milliseconds flush_timeout{2000};
};

struct ReplayStats {
  std::uint64_t messages = 0;                // messages published
  std::uint64_t bytes = 0;                   // their payload bytes
  std::uint64_t passes = 0;                  // complete passes over the recording
  bool stopped = false;                      // ended by options.stop
  std::chrono::nanoseconds elapsed{0};       // from the start to the last publish (or the stop)
  std::chrono::nanoseconds max_lateness{0};  // how far behind schedule the latest publish was
};

// Publishes each message of `recording` at start + (time_offset_ns / speed), sleeping on
// steady_clock in between, then flushes. A message whose time has already passed (the machine
// is slow) is published at once, late, never dropped. Validates the recording and the options
// first (kInvalid, naming "messages[i].subject" or the option); a publish or flush failure stops
// the replay and is returned (its source is the subject).
Result<ReplayStats> replay(Client& client, const schema::Recording& recording, const ReplayOptions& options = {});

// The subject a recorded subject is replayed on in `room`: "avateer.lab.alice.body" ->
// "avateer.demo.alice.body". Fails (kInvalid) when `room` is not a valid room name, or when the
// subject is not `avateer.<room>.<one or more tokens>`. Pure.
Result<std::string> subject_in_room(std::string_view subject, std::string_view room);

// A capturer's recording of what it sends itself (tracker's FacePublisher, room's BodyPublisher):
// a RecordingWriter for the user's channels and asset replies (patterns avateer.<room>.<user>.*
// and avateer.<room>.<user>._asset.>), its header's start on the wall clock = start_monotonic_ns +
// wall_clock_offset_ns(), opened with `announce` on the announce channel at offset 0 (so that a
// replay announces too), then each of `assets` as its AssetServer replies on its asset subject
// (offset 0; data-schema/docs/recording.md, "Assets in a recording"). `records` counts what was
// written. Fails as channel_subject, encode_channel_announce, asset_replies and
// RecordingWriter::create / append do.
struct OwnAsset {
  schema::AssetInfo info;
  std::vector<std::uint8_t> bytes;
};
struct OwnRecording {
  schema::RecordingWriter writer;
  std::uint64_t records = 0;
};
Result<OwnRecording> start_own_recording(const std::filesystem::path& path, const schema::ChannelAnnounce& announce, std::int64_t start_monotonic_ns,
                                         const std::vector<OwnAsset>& assets = {});

}  // namespace avateer::net
