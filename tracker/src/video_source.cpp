#include "avateer/tracker/video_source.h"

#include <opencv2/videoio.hpp>

#include <cmath>
#include <string>

namespace avateer::tracker {

namespace {
// A stream may end this many frames before its declared count without being called truncated
// (containers' counts are estimates, often off by one at the end).
constexpr std::int64_t kFrameCountSlack = 2;
}  // namespace

struct VideoSource::Impl {
  std::string path;
  cv::VideoCapture capture;
  std::int64_t next_index = 0;
  bool ended = false;
};

VideoSource::VideoSource(std::unique_ptr<Impl> impl, VideoInfo info) : impl_(std::move(impl)), info_(info) {}
VideoSource::VideoSource(VideoSource&&) noexcept = default;
VideoSource& VideoSource::operator=(VideoSource&&) noexcept = default;
VideoSource::~VideoSource() = default;

Result<VideoSource> VideoSource::open(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return Error(ErrorKind::kIo, path.string(), "", "no such video file");
  auto impl = std::make_unique<Impl>();
  impl->path = path.string();
  try {
    if (!impl->capture.open(impl->path, cv::CAP_FFMPEG)) {
      return Error(ErrorKind::kIo, impl->path, "", "cannot open as a video (damaged, truncated, or not a video FFmpeg decodes)");
    }
  } catch (const cv::Exception& e) {
    return Error(ErrorKind::kIo, impl->path, "", std::string("cannot open as a video: ") + e.what());
  }
  VideoInfo info;
  info.width = static_cast<int>(impl->capture.get(cv::CAP_PROP_FRAME_WIDTH));
  info.height = static_cast<int>(impl->capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  info.fps = impl->capture.get(cv::CAP_PROP_FPS);
  const double count = impl->capture.get(cv::CAP_PROP_FRAME_COUNT);
  info.frame_count = std::isfinite(count) && count > 0 ? static_cast<std::int64_t>(count) : 0;
  if (info.width <= 0 || info.height <= 0) return Error(ErrorKind::kIo, impl->path, "frame size", "the video declares no frame size");
  return VideoSource(std::move(impl), info);
}

Result<std::optional<Frame>> VideoSource::next() {
  Impl& s = *impl_;
  if (s.ended) return std::optional<Frame>();
  Frame f;
  f.index = s.next_index;
  bool ok = false;
  try {
    ok = s.capture.read(f.image);
  } catch (const cv::Exception& e) {
    s.ended = true;
    return Error(ErrorKind::kParse, s.path, "frame " + std::to_string(f.index), std::string("decoding failed: ") + e.what());
  }
  if (!ok || f.image.empty()) {
    s.ended = true;
    if (info_.frame_count > 0 && f.index < info_.frame_count - kFrameCountSlack) {
      return Error(ErrorKind::kParse, s.path, "frame " + std::to_string(f.index),
                   "the stream ends here, but the file declares " + std::to_string(info_.frame_count) + " frames (truncated or damaged)");
    }
    return std::optional<Frame>();
  }
  if (f.image.cols != info_.width || f.image.rows != info_.height || f.image.type() != CV_8UC3) {
    s.ended = true;
    return Error(ErrorKind::kParse, s.path, "frame " + std::to_string(f.index),
                 "decoded a " + std::to_string(f.image.cols) + "x" + std::to_string(f.image.rows) + " frame, expected " +
                     std::to_string(info_.width) + "x" + std::to_string(info_.height) + " BGR");
  }
  const double ms = s.capture.get(cv::CAP_PROP_POS_MSEC);
  f.capture_time_ns = std::isfinite(ms) && ms >= 0 ? static_cast<std::int64_t>(std::llround(ms * 1e6))
                                                   : (info_.fps > 0 ? static_cast<std::int64_t>(std::llround(f.index * 1e9 / info_.fps)) : 0);
  ++s.next_index;
  return std::optional<Frame>(std::move(f));
}

}  // namespace avateer::tracker
