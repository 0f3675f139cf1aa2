// avateer/tracker/face_publisher.h — what a face capturer sends: a FaceFrame per tracked frame,
// the camera frame as a TextureFrame (JPEG) at a chosen rate, and a ChannelAnnounce that offers
// the template as an asset; optionally a recording of all of it, in net/'s format.
//
// On the user's channels (net/channel.h):
//   avateer.<room>.<user>.face      every frame, sequence 0, 1, 2, ... with no gaps. A frame in
//                                   which the tracker found no face carries no landmarks, no head
//                                   pose and fit_quality 0 (so a renderer can tell a loss from a
//                                   dropped message).
//   avateer.<room>.<user>.texture   the frame as JPEG, face_sequence = that FaceFrame's sequence,
//                                   texture_hz per second of capture time on a schedule (0: never;
//                                   at most one per frame).
//   avateer.<room>.<user>.announce  a ChannelAnnounce (presence.h's Announcer, every second)
//                                   listing the streams, template_id, and the template as two
//                                   assets: "<id>.glb" (kind "template") and "<id>.manifest.json"
//                                   (kind "template-manifest"), fetched with net::fetch_asset.
// Offline (no client) nothing is sent; a recording still gets every message.
// Recording: the announce first (offset 0, listing the two template assets), then each asset's
// chunks as the AssetServer's replies on its subject avateer.<room>.<user>._asset.<id> (offset 0;
// data-schema/docs/recording.md, "Assets in a recording"), then the exact bytes of every
// FaceFrame and TextureFrame, with their subjects, at their send times (offsets on the monotonic
// clock from the start), through schema::RecordingWriter (atomic: a temporary file renamed by
// finish()). Offline too: the recording carries the template either way. net::replay plays it
// back (the asset records are published as recorded; renderers skip `_asset` subjects), and
// FrameSource replays its textures.
// Times: a camera's frame keeps its capture_time_ns (the machine's monotonic clock, steady_clock).
// A file source's frame (options.media_times: a video, a folder of images, a replay, whose Frame
// times are the file's own, from 0) is sent with capture_time_ns = start() time on the monotonic
// clock (net::monotonic_ns) + its media time, and the media time itself in media_time_ns, so that
// a renderer relates it to its own clock (the announce's wall_clock_offset_ns) and shows a latency.
//
//   Result<FacePublisher> pub = FacePublisher::start(&client, tmpl, {.user = "alice", .room = "lab"});
//   for (...) { pub->publish(tracked, frame.image); }
//   Result<PublisherStats> done = pub->finish();      // flushes, closes the recording
//
// Failure: start() fails (kInvalid) on bad names or options, (kIo) when the template cannot be
// serialised or the recording cannot be created; publish() returns an encoding error (a frame
// the wire format refuses; its sequence number is not used) or the recording's error. A publish
// the connection refuses (e.g. while reconnecting) is counted in PublisherStats::publish_failed,
// not returned: the stream goes on. Thread safety: one thread's. Nothing is printed.
// Tests: tests/integration/track_channel_test.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/tracker/face_tracker.h"

namespace avateer::net {
class Client;
}

namespace avateer::tracker {

struct PublisherOptions {
  std::string user, room;
  double texture_hz = 5.0;                      // >= 0; 0: no TextureFrames
  int jpeg_quality = 85;                        // 1..100
  int texture_max_side = 640;                   // >= 16: larger frames are shrunk before JPEG (aspect kept)
  schema::FaceEncodeOptions encode;             // landmark quantisation
  std::optional<std::filesystem::path> record;  // a recording of everything sent
  bool announce = true;                         // the template assets (served with a client, and recorded) and the Announcer
  bool media_times = false;                     // the frames' times are a file's own (see Times)
};

struct PublisherStats {
  std::uint64_t face_frames = 0;  // FaceFrames sent (or recorded, offline)
  std::uint64_t texture_frames = 0;
  std::uint64_t bytes = 0;           // payload bytes
  std::uint64_t publish_failed = 0;  // publishes the connection refused
  std::uint64_t recorded = 0;        // messages in the recording
};

// The FaceFrame of a tracked frame (see the header comment for a frame without a face).
schema::FaceFrame to_face_frame(const TrackedFace& f, const std::string& user, const std::string& template_id, std::uint64_t sequence);

// A frame as JPEG bytes, shrunk to max_side first. Fails (kInvalid) on an empty image.
Result<std::vector<std::uint8_t>> encode_jpeg(const cv::Mat& bgr, int quality, int max_side);

class FacePublisher {
 public:
  // `client` may be null (offline); else it must outlive the publisher.
  static Result<FacePublisher> start(net::Client* client, const face::FaceTemplate& t, const PublisherOptions& options);

  Status publish(const TrackedFace& face, const cv::Mat& image);
  std::int64_t start_ns() const;  // net::monotonic_ns() at start()
  // Flushes the connection (up to 2 s) and finishes the recording.
  Result<PublisherStats> finish();
  const PublisherStats& stats() const;

  FacePublisher(FacePublisher&&) noexcept;
  FacePublisher& operator=(FacePublisher&&) noexcept;
  ~FacePublisher();

 private:
  struct Impl;
  explicit FacePublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avateer::tracker
