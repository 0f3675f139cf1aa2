// FrameSource: spec checks, the dispatch to the per-kind readers, the video reader, and what
// every frame goes through (numbering, 8-bit BGR, the finished state).
#include "avateer/tracker/frame_source.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

#include "avateer/data_schema/check.h"
#include "avateer/data_schema/names.h"
#include "frame_source_readers.h"

namespace avateer::tracker {

using frame_source_detail::CameraDevice;
using frame_source_detail::FrameReader;
using frame_source_detail::OpenedReader;
using frame_source_detail::RawFrame;

namespace {

constexpr const char* kSpecSource = "frame source spec";

// A video file through VideoSource; its frames are already numbered, timed and BGR.
class VideoReader final : public FrameReader {
 public:
  explicit VideoReader(VideoSource video) : video_(std::move(video)) {}
  Result<std::optional<RawFrame>> read(std::int64_t) override {
    Result<std::optional<Frame>> f = video_.next();
    if (!f) return f.error();
    if (!f->has_value()) return std::optional<RawFrame>();
    return std::optional<RawFrame>(RawFrame{(*f)->capture_time_ns, std::move((*f)->image)});
  }

 private:
  VideoSource video_;
};

Result<OpenedReader> open_video(const SourceSpec& spec) {
  Result<VideoSource> v = VideoSource::open(spec.path);
  if (!v) return v.error();
  SourceInfo info;
  info.kind = SourceSpec::Kind::kVideo;
  info.name = "video " + spec.path.string();
  info.live = false;
  info.fps = v->info().fps;
  info.frame_count = v->info().frame_count;
  info.width = v->info().width;
  info.height = v->info().height;
  return OpenedReader{std::make_unique<VideoReader>(std::move(v).value()), std::move(info)};
}

Error bad_field(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, kSpecSource, field, what); }

// The fields a kind uses; the others must stay empty.
struct FieldUse {
  bool device = false, path = false, user = false, size = false, fps = false;
};

FieldUse fields_of(SourceSpec::Kind kind) {
  switch (kind) {
    case SourceSpec::Kind::kCamera: return {.device = true, .size = true, .fps = true};
    case SourceSpec::Kind::kVideo: return {.path = true};
    case SourceSpec::Kind::kImages: return {.path = true, .fps = true};
    case SourceSpec::Kind::kReplay: return {.path = true, .user = true};
  }
  return {};
}

}  // namespace

namespace frame_source_detail {

Result<CameraDevice> parse_device(std::string_view text) {
  const auto expected = [&] {
    return Error(ErrorKind::kInvalid, "camera device", "",
                 "expected a camera index (0.." + std::to_string(kMaxCameraIndex) + ") or an absolute device path such as /dev/video0, found '" +
                     std::string(text) + "'");
  };
  if (text.empty()) return expected();
  if (text.front() == '/') {
    if (text.find('\0') != std::string_view::npos) return expected();
    return CameraDevice{-1, std::string(text)};
  }
  if (!std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) return expected();
  int index = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (ec != std::errc() || end != text.data() + text.size() || index > kMaxCameraIndex) return expected();
  return CameraDevice{index, ""};
}

cv::Mat to_bgr8(const cv::Mat& image) {
  if (image.empty()) return {};
  cv::Mat eight;
  switch (image.depth()) {
    case CV_8U: eight = image; break;
    case CV_8S: image.convertTo(eight, CV_8U, 1.0, 128.0); break;
    case CV_16U: image.convertTo(eight, CV_8U, 1.0 / 256.0); break;
    case CV_16S: image.convertTo(eight, CV_8U, 1.0 / 256.0, 128.0); break;
    case CV_32F:
    case CV_64F: image.convertTo(eight, CV_8U, 255.0); break;
    default: return {};
  }
  cv::Mat bgr;
  switch (eight.channels()) {
    case 1: cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR); break;
    case 3: bgr = eight; break;
    case 4: cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR); break;
    default: return {};
  }
  return bgr;
}

}  // namespace frame_source_detail

const char* to_string(SourceSpec::Kind kind) {
  switch (kind) {
    case SourceSpec::Kind::kCamera: return "camera";
    case SourceSpec::Kind::kVideo: return "video";
    case SourceSpec::Kind::kImages: return "images";
    case SourceSpec::Kind::kReplay: return "replay";
  }
  return "unknown";
}

bool is_frame_image_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* known : {".jpg", ".jpeg", ".png", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp"}) {
    if (ext == known) return true;
  }
  return false;
}

Result<SourceSpec> parse_camera_device(std::string_view text) {
  Result<CameraDevice> d = frame_source_detail::parse_device(text);
  if (!d) return d.error();
  SourceSpec spec;
  spec.kind = SourceSpec::Kind::kCamera;
  spec.device = std::string(text);
  return spec;
}

Status validate(const SourceSpec& spec) {
  const int k = static_cast<int>(spec.kind);
  if (k < 0 || k > static_cast<int>(SourceSpec::Kind::kReplay)) return bad_field("kind", "unknown source kind " + std::to_string(k));
  const FieldUse use = fields_of(spec.kind);
  const std::string kind = to_string(spec.kind);
  const auto not_for = [&](const std::string& field, const std::string& applies) {
    return bad_field(field, "applies to " + applies + ", not to a " + kind + " source (leave it empty)");
  };
  if (!use.device && !spec.device.empty()) return not_for("device", "cameras");
  if (!use.path && !spec.path.empty()) return not_for("path", "video, images and replay sources");
  if (!use.user && !spec.user.empty()) return not_for("user", "replay sources");
  if (!use.size && (spec.width != 0 || spec.height != 0)) return not_for(spec.width != 0 ? "width" : "height", "cameras");
  if (!use.fps && spec.fps != 0) return not_for("fps", "cameras and image folders");

  if (use.device) {
    if (Result<CameraDevice> d = frame_source_detail::parse_device(spec.device); !d) return bad_field("device", d.error().what());
  }
  if (use.path && spec.path.empty())
    return bad_field("path", "missing: a " + kind + " source reads a " + (spec.kind == SourceSpec::Kind::kImages ? "folder" : "file"));
  if (use.user && !spec.user.empty() && !schema::is_valid_channel_name(spec.user)) {
    return bad_field("user", "expected a user name of 1-64 characters [A-Za-z0-9_-], found '" + spec.user + "'");
  }
  for (const auto& [field, side] : {std::pair{"width", spec.width}, std::pair{"height", spec.height}}) {
    if (side < 0 || side > kMaxRequestedSide) {
      return bad_field(field,
                       "expected 0 (the camera's default) or 1.." + std::to_string(kMaxRequestedSide) + " pixels, found " + std::to_string(side));
    }
  }
  if (!std::isfinite(spec.fps) || spec.fps < 0 || spec.fps > kMaxFps) {
    return bad_field("fps", "expected 0 (the default) or a rate up to " + std::to_string(static_cast<int>(kMaxFps)) + " frames per second, found " +
                                std::to_string(spec.fps));
  }
  return Ok{};
}

struct FrameSource::Impl {
  std::unique_ptr<FrameReader> reader;
  bool finished = false;
  std::optional<std::int64_t> last_time_ns;
};

FrameSource::FrameSource(std::unique_ptr<Impl> impl, SourceInfo info) : impl_(std::move(impl)), info_(std::move(info)) {}
FrameSource::FrameSource(FrameSource&&) noexcept = default;
FrameSource& FrameSource::operator=(FrameSource&&) noexcept = default;
FrameSource::~FrameSource() = default;

Result<FrameSource> FrameSource::open(const SourceSpec& spec) {
  if (Status s = validate(spec); !s) return s.error();
  Result<OpenedReader> opened = [&]() -> Result<OpenedReader> {
    switch (spec.kind) {
      case SourceSpec::Kind::kCamera: return frame_source_detail::open_camera(spec);
      case SourceSpec::Kind::kVideo: return open_video(spec);
      case SourceSpec::Kind::kImages: return frame_source_detail::open_image_folder(spec);
      case SourceSpec::Kind::kReplay: return frame_source_detail::open_replay(spec);
    }
    return bad_field("kind", "unknown source kind");
  }();
  if (!opened) return opened.error();
  auto impl = std::make_unique<Impl>();
  impl->reader = std::move(opened->reader);
  return FrameSource(std::move(impl), std::move(opened->info));
}

Result<std::optional<Frame>> FrameSource::next() {
  AVATEER_CHECK(impl_) << "avateer::tracker::FrameSource::next() called on a moved-from source";
  Impl& s = *impl_;
  if (s.finished) return std::optional<Frame>();
  Result<std::optional<RawFrame>> raw = [&]() -> Result<std::optional<RawFrame>> {
    try {
      return s.reader->read(frames_read_);
    } catch (const cv::Exception& e) {  // the readers catch OpenCV's exceptions; this is the edge's guard
      return Error(ErrorKind::kIo, info_.name, "frame " + std::to_string(frames_read_), std::string("OpenCV failed: ") + e.what());
    }
  }();
  if (!raw || !raw->has_value()) {
    s.finished = true;
    if (!raw) return raw.error();
    return std::optional<Frame>();
  }
  Frame f;
  f.index = frames_read_;
  // Times only increase (the header's promise; a container's timestamps or a replay's offsets can
  // repeat): a time at or before the last one becomes the last one + 1 ns.
  f.capture_time_ns = (*raw)->capture_time_ns;
  if (s.last_time_ns && f.capture_time_ns <= *s.last_time_ns) f.capture_time_ns = *s.last_time_ns + 1;
  s.last_time_ns = f.capture_time_ns;
  cv::Mat bgr;
  try {
    bgr = frame_source_detail::to_bgr8((*raw)->image);
  } catch (const cv::Exception&) {
    bgr = cv::Mat();  // reported below
  }
  if (bgr.empty()) {
    s.finished = true;
    const cv::Mat& in = (*raw)->image;
    return Error(ErrorKind::kUnsupported, info_.name, "frame " + std::to_string(f.index),
                 "a " + std::to_string(in.cols) + "x" + std::to_string(in.rows) + " image with " + std::to_string(in.channels()) +
                     " channels of depth " + std::to_string(in.depth()) + " cannot be made 8-bit BGR");
  }
  f.image = std::move(bgr);  // readers hand over images they do not keep (frame_source_readers.h)
  ++frames_read_;
  return std::optional<Frame>(std::move(f));
}

}  // namespace avateer::tracker
