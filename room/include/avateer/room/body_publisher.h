// avateer/room/body_publisher.h — what a body capturer sends: a SkeletonFrame per captured frame
// and a ChannelAnnounce that offers the avatar to show it with (and the avatar's bone map) as
// assets; optionally a recording of all of it, in net/'s format. The body side of the tracker's
// FacePublisher (tracker/face_publisher.h).
//
// On the user's channels (net/channel.h):
//   avateer.<room>.<user>.body      every frame, sequence 0, 1, 2, ... with no gaps, user set.
//   avateer.<room>.<user>.announce  a ChannelAnnounce (presence.h's Announcer, every second)
//                                   listing the body stream and, with `avatar`, the assets:
//                                   the avatar file under its file name (kind "avatar"; also the
//                                   announce's avatar_id) and, with `bone_map`, the bone map
//                                   under "<avatar stem>.bone-map.json" (kind "bone-map"), both
//                                   fetched with net::fetch_asset (wire.md, "Assets").
// Offline (no client) nothing is sent; a recording still gets every message.
//
// Times. publish(frame, media_ns) stamps capture_time_ns = start_ns() + media_ns: this machine's
// monotonic clock (net::monotonic_ns) at the publisher's start plus the frame's time in its
// source (a clip's time since its first frame; for a live sensor, the time since the start), and,
// unless options.live, the media time itself in media_time_ns (wire.md). With the announce's
// wall_clock_offset_ns a renderer on another machine turns it into its own time and shows the
// latency. The recording's offsets are the send times (monotonic since the start), or,
// offline, the media times (an offline run does not wait for them).
// Recording: the announce first (offset 0, its assets listed), then the assets' chunks as the
// AssetServer's replies (data-schema/docs/recording.md, "Assets in a recording"), then the exact
// bytes of every SkeletonFrame with its subject, through schema::RecordingWriter (atomic: a
// temporary file renamed by finish()).
//
//   Result<BodyPublisher> pub = BodyPublisher::start(&client, {.user = "bob", .room = "lab", .avatar = "Fox.glb"});
//   while (auto f = source->next(); f && *f) pub->publish(**f, (*f)->capture_time_ns);
//   Result<BodyPublisherStats> done = pub->finish();   // flushes, closes the recording
//
// Failure: start() fails (kInvalid) on bad names, a bone map without an avatar, (kIo) when an
// asset file cannot be read or the recording cannot be created; publish() returns an encoding
// error (naming the frame) or the recording's. A publish the connection refuses is counted in
// BodyPublisherStats::publish_failed, not returned. Thread safety: one thread's. Nothing is printed.
// Tests: tests/room/body_publisher_test.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::net {
class Client;
}

namespace avateer::room {

struct BodyPublisherOptions {
  std::string user, room;
  std::optional<std::filesystem::path> avatar;    // offered as an asset (kind "avatar")
  std::optional<std::filesystem::path> bone_map;  // the avatar's bone map (kind "bone-map"); needs avatar
  std::optional<std::filesystem::path> record;    // a recording of everything sent
  bool announce = true;                           // the Announcer and the assets (with a client)
  bool live = false;                              // a live sensor: no media_time_ns
};

struct BodyPublisherStats {
  std::uint64_t frames = 0;          // SkeletonFrames sent (or recorded, offline)
  std::uint64_t bytes = 0;           // their payload bytes
  std::uint64_t publish_failed = 0;  // publishes the connection refused
  std::uint64_t recorded = 0;        // messages in the recording
};

class BodyPublisher {
 public:
  // `client` may be null (offline); else it must outlive the publisher.
  static Result<BodyPublisher> start(net::Client* client, const BodyPublisherOptions& options);

  // Sets user, sequence and capture_time_ns (above), encodes, records and sends.
  Status publish(schema::SkeletonFrame frame, std::int64_t media_ns);
  // Flushes the connection (up to 2 s) and finishes the recording.
  Result<BodyPublisherStats> finish();
  const BodyPublisherStats& stats() const;
  std::int64_t start_ns() const;  // net::monotonic_ns() at start()
  const schema::ChannelAnnounce& announce() const;
  const std::string& subject() const;  // avateer.<room>.<user>.body

  BodyPublisher(BodyPublisher&&) noexcept;
  BodyPublisher& operator=(BodyPublisher&&) noexcept;
  ~BodyPublisher();

 private:
  struct Impl;
  explicit BodyPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avateer::room
