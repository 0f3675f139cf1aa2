// avateer/tracker/frame_source.h — one way to get frames, whatever they come from.
//
// A FrameSource hands out the frames the tracker fits, one at a time, from one of four sources:
//
//   kind      what                                      capture_time_ns of a frame
//   kCamera   a V4L2 camera, by index ("0") or device   std::chrono::steady_clock when the grab
//             path ("/dev/video0")                      returned it (monotonic, ns since its epoch)
//   kVideo    a video file (VideoSource, FFmpeg)        the stream's timestamp (position in video)
//   kImages   a folder of images, sorted by file name   index * frame period (1 / spec.fps; 40 ms)
//   kReplay   the TextureFrame messages of a recording  the message's time_offset_ns
//             (.avrec, data_schema/recording.h)
//
//   Result<SourceSpec> spec = parse_camera_device("/dev/video0");   // or fill a SourceSpec:
//   // SourceSpec spec{.kind = SourceSpec::Kind::kImages, .path = "shots/", .fps = 30};
//   Result<FrameSource> src = FrameSource::open(*spec);
//   if (!src) { report(src.error()); return; }   // "camera /dev/video0: no such device ..."
//   while (true) {
//     Result<std::optional<Frame>> f = src->next();
//     if (!f) { report(f.error()); break; }      // a clear error naming the file / device, never a crash
//     if (!*f) break;                           // the end (files, folders, recordings; never a camera)
//     track((*f)->image, (*f)->capture_time_ns);
//   }
//
// Conventions
//   - Every frame is 8-bit BGR (CV_8UC3), whatever the input: grey, BGRA and 16-bit images are
//     converted. The image is owned by the Frame (never shared with the source).
//   - Frame::index counts the frames this source gave out, from 0, with no gaps.
//   - Frames may differ in size (images in a folder, textures of a recording): each Frame carries
//     its own size (image.cols x image.rows, pixels). SourceInfo::width/height say the size when
//     the source promises one (camera, video), else 0.
//   - capture_time_ns rises strictly from one frame to the next: a time at or before the last
//     frame's (a container's repeated timestamp, two textures recorded in the same nanosecond)
//     is given as the last one + 1 ns. Every source but a camera gives the same times on every
//     run, starting near 0.
//   - A folder holds images with the extensions .jpg .jpeg .png .bmp .ppm .pgm .tif .tiff .webp,
//     in any case (is_frame_image_path()); other files and sub-folders are skipped. Names are
//     sorted bytewise ("frame_10" before "frame_9"): number frames with leading zeros.
//   - A replay takes the messages whose subject is avateer.<room>.<user>.texture (and, when
//     spec.user is set, only that user's), in recorded order; every other message (faces, bodies,
//     announcements) is skipped. The JPEG of each is decoded with OpenCV. A recording with
//     textures of several users needs spec.user (kInvalid, field "user", listing them).
//
// Failures (all returned, never thrown or printed; Error::source names the device or file, or
// is "frame source spec" for a bad spec)
//   open()  kInvalid  a spec field out of range, or set for a kind it does not apply to
//                     (validate()); a recording that holds no texture messages (for that user).
//           kIo       camera: no such device, not a V4L2 capture device, permission denied, the
//                     OpenCV V4L2 backend cannot open it, or the first grab fails (the first frame
//                     is grabbed at open, so an open camera is known to deliver). Video: missing
//                     or undecodable file. Images: no such folder, or no image in it.
//           replay: whatever read_recording() refuses (kIo, kParse, kChecksum, kVersion, ...).
//   next()  camera: a grab that fails later (unplugged) is kIo naming the device and frame.
//           video: VideoSource::next()'s errors (truncated stream, naming the file and frame).
//           images: an image that cannot be read (kIo) or decoded (kParse) names the file.
//           replay: a damaged message or JPEG (kParse) names the file and `messages[i]`, the
//           message's index in the recording.
//   After an error, or the end, the source is finished: next() returns nullopt from then on.
//
// Thread safety: a FrameSource is used by one thread at a time (next() changes it); it may move
// to another thread between calls. Distinct sources are independent. Movable, not copyable; a
// moved-from source may only be destroyed or assigned to.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "avateer/data_schema/result.h"
#include "avateer/tracker/video_source.h"

namespace avateer::tracker {

// The frame rate that times a folder's images when SourceSpec::fps is 0 (25 fps: 40 ms apart).
inline constexpr double kDefaultImageFolderFps = 25.0;
// The largest camera index parse_camera_device() accepts (/dev/video255; V4L2 numbers its
// nodes from 0, and the kernel's default limit is 256 nodes).
inline constexpr int kMaxCameraIndex = 255;
// The largest image file a folder source reads (a bigger one ends the run with kTooLarge).
inline constexpr std::size_t kMaxImageFileBytes = std::size_t{256} << 20;
// Limits on a camera request: width and height at most this many pixels, fps at most kMaxFps.
inline constexpr int kMaxRequestedSide = 16384;
inline constexpr double kMaxFps = 1000.0;

// What to open. Zero / empty fields mean "not given". Fields that do not apply to the kind must
// stay empty (open() refuses them, so a misplaced option is never silently ignored).
struct SourceSpec {
  enum class Kind { kCamera, kVideo, kImages, kReplay };
  Kind kind = Kind::kCamera;
  // kCamera: "<index>" (0..kMaxCameraIndex, opened as /dev/video<index>) or an absolute device
  // path ("/dev/video2", "/dev/v4l/by-id/..."). parse_camera_device() makes a spec from it.
  std::string device;
  // kVideo: the video file; kImages: the folder; kReplay: the recording (.avrec).
  std::filesystem::path path;
  // kReplay: take only this user's textures (the subject's <user> token); empty: every user.
  std::string user;
  // kCamera: the requested frame size in pixels (0: the camera's default). The camera picks its
  // nearest mode; SourceInfo says what it gave.
  int width = 0, height = 0;
  // kCamera: the requested frame rate (0: the camera's default). kImages: the rate that times
  // the images, frame i at i / fps seconds (0: kDefaultImageFolderFps).
  double fps = 0;
  bool operator==(const SourceSpec&) const = default;
};

// "camera", "video", "images", "replay".
const char* to_string(SourceSpec::Kind kind);

// What an open source is, for messages and for the caller's pacing.
struct SourceInfo {
  SourceSpec::Kind kind = SourceSpec::Kind::kCamera;
  // For messages: "camera 0 (/dev/video0)", "camera /dev/video2", "video <path>",
  // "images <folder>", "replay <file>" (with " user <u>" when filtered).
  std::string name;
  // True for cameras: frames come at the device's pace, next() blocks until one arrives, and
  // times are the clock's. False for the rest: frames come as fast as they are asked for, and a
  // player paces them by capture_time_ns.
  bool live = false;
  double fps = 0;                // nominal: the camera's or container's, the folder's, or a
                                 // recording's mean texture rate; 0 when unknown
  std::int64_t frame_count = 0;  // frames to expect; 0 when unknown (a camera); for a video the
                                 // container's estimate
  int width = 0, height = 0;     // every frame's size in pixels, when the source has one; else 0
  bool operator==(const SourceInfo&) const = default;
};

// Whether the path names an image a folder source reads: its extension, in any case, is one of
// .jpg .jpeg .png .bmp .ppm .pgm .tif .tiff .webp.
bool is_frame_image_path(const std::filesystem::path& path);

// A camera spec from the text a user types: "0".."255" is an index, an absolute path ("/dev/...")
// a device path. Fails (kInvalid, source "camera device") on anything else ("", "-1", "video0",
// "1x"), saying what it expected. Whether the device exists is open()'s question, not this one's.
Result<SourceSpec> parse_camera_device(std::string_view text);

// Checks a spec as open() does, without touching any device or file. Fails (kInvalid, source
// "frame source spec", field e.g. "width") naming the field and what it expected.
Status validate(const SourceSpec& spec);

class FrameSource {
 public:
  // Opens the source the spec names (see the table at the top; failures listed there). A camera
  // is opened and its first frame grabbed before this returns, which may take a second or so.
  static Result<FrameSource> open(const SourceSpec& spec);

  FrameSource(FrameSource&&) noexcept;
  FrameSource& operator=(FrameSource&&) noexcept;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;
  ~FrameSource();  // releases the camera or file

  const SourceInfo& info() const { return info_; }

  // The next frame (8-bit BGR, index one more than the last); nullopt at the end. A camera blocks
  // until the device delivers (OpenCV's V4L2 backend gives up after about 10 s: an Error). Errors
  // end the source; see the header comment.
  Result<std::optional<Frame>> next();

  // Frames given out so far (the next frame's index).
  std::int64_t frames_read() const { return frames_read_; }

 private:
  struct Impl;
  FrameSource(std::unique_ptr<Impl> impl, SourceInfo info);
  std::unique_ptr<Impl> impl_;
  SourceInfo info_;
  std::int64_t frames_read_ = 0;
};

}  // namespace avateer::tracker
