// avateer/tracker/video_source.h — frames from a video file, each with its capture time.
//
// A VideoSource reads a video file frame by frame through OpenCV (FFmpeg). Each frame carries its
// index and a capture time in nanoseconds: for files, the stream's own timestamp (position in the
// video), so a replay is reproducible; for cameras (a later issue), the monotonic clock at grab.
//
//   Result<VideoSource> v = VideoSource::open("franck.mp4");
//   while (true) {
//     Result<std::optional<Frame>> f = v->next();
//     if (!f) { report(f.error()); break; }      // damaged stream: a clear error, never a crash
//     if (!*f) break;                           // end of the video
//     use((*f)->image);
//   }
//
// Thread safety: one VideoSource per thread. Movable, not copyable.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>

#include "avateer/data_schema/result.h"

namespace avateer::tracker {

struct Frame {
  std::int64_t index = 0;            // 0-based frame number
  std::int64_t capture_time_ns = 0;  // see the header comment
  cv::Mat image;                     // BGR, 8-bit; owned by this Frame
};

struct VideoInfo {
  int width = 0, height = 0;
  double fps = 0;                // as declared by the container (0 when unknown)
  std::int64_t frame_count = 0;  // as declared by the container (may be approximate)
};

class VideoSource {
 public:
  // Opens a video file. Fails (kIo) when the file is missing or cannot be decoded, naming it.
  static Result<VideoSource> open(const std::filesystem::path& path);

  VideoSource(VideoSource&&) noexcept;
  VideoSource& operator=(VideoSource&&) noexcept;
  ~VideoSource();

  const VideoInfo& info() const { return info_; }

  // The next frame; nullopt at the end. A stream that stops early, against its declared frame
  // count, or yields an empty or wrongly sized frame, ends with an Error naming the file and frame.
  Result<std::optional<Frame>> next();

 private:
  struct Impl;
  VideoSource(std::unique_ptr<Impl> impl, VideoInfo info);
  std::unique_ptr<Impl> impl_;
  VideoInfo info_;
};

}  // namespace avateer::tracker
