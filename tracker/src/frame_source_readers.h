// frame_source_readers.h (private) — the per-kind readers behind FrameSource.
//
// Each open_*() checks its input, opens it and returns a reader with the SourceInfo it fills.
// FrameSource owns the reader, numbers the frames, converts their images to 8-bit BGR and
// finishes the source after the end or an error; readers only produce the next image and its
// capture time. open_*() receive a spec that validate() accepted.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>

#include "avateer/data_schema/result.h"
#include "avateer/tracker/frame_source.h"

namespace avateer::tracker::frame_source_detail {

// One frame as a reader gives it: any depth and channel count OpenCV decodes.
struct RawFrame {
  std::int64_t capture_time_ns = 0;
  cv::Mat image;
};

class FrameReader {
 public:
  virtual ~FrameReader() = default;
  // The next frame, nullopt at the end, or an error (after which it is not called again).
  // `index` is the number FrameSource gives the frame, for messages. The image is the caller's:
  // the reader keeps no reference to its pixels (a fresh Mat each call, never a shared buffer).
  virtual Result<std::optional<RawFrame>> read(std::int64_t index) = 0;
};

struct OpenedReader {
  std::unique_ptr<FrameReader> reader;
  SourceInfo info;
};

Result<OpenedReader> open_camera(const SourceSpec& spec);        // frame_source_camera.cpp
Result<OpenedReader> open_image_folder(const SourceSpec& spec);  // frame_source_files.cpp
Result<OpenedReader> open_replay(const SourceSpec& spec);        // frame_source_files.cpp

// A camera device as parse_camera_device() reads it: an index (path empty) or a path (index -1).
struct CameraDevice {
  int index = -1;
  std::string path;
};
Result<CameraDevice> parse_device(std::string_view text);  // frame_source.cpp

// The image as 8-bit BGR (CV_8UC3), sharing data when it already is: grey and BGRA are
// converted, 16-bit scaled by 1/256, float taken as 0..1. Empty for an empty or unusual input
// (more than 4 channels, or 2).
cv::Mat to_bgr8(const cv::Mat& image);  // frame_source.cpp

// The image in `bytes` decoded as colour (grey and alpha converted), or an empty Mat when OpenCV
// cannot decode it. Never throws.
cv::Mat decode_image(const std::uint8_t* bytes, std::size_t size);  // frame_source_files.cpp

}  // namespace avateer::tracker::frame_source_detail
