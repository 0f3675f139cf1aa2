// The camera reader: a V4L2 device through OpenCV's V4L2 backend (cv::CAP_V4L2).
//
// Before OpenCV sees the device, open_camera() checks it itself — it exists, is a character
// device, opens, and answers VIDIOC_QUERYCAP as a video capture device — so that each way of
// failing gets its own clear message (and OpenCV, which logs its own warnings, is only given
// devices that are cameras). Then OpenCV opens it, the requested mode is set, and the first
// frame is grabbed, so a camera that opens but delivers nothing fails at open, not later.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/videoio.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <string>
#include <system_error>

#include "frame_source_readers.h"

namespace avateer::tracker::frame_source_detail {
namespace {

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Closes a file descriptor when it goes out of scope.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

// Whether `path` is a V4L2 video capture device; the error says what it is instead.
Status check_capture_device(const std::string& name, const std::string& path) {
  const auto io = [&](const std::string& what) { return Error(ErrorKind::kIo, name, "", what); };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR) {
      return io("no such device (is the camera plugged in? `ls /dev/video*` lists the V4L2 devices)");
    }
    return io("cannot look at the device: " + errno_text(err));
  }
  if (!S_ISCHR(st.st_mode)) return io("not a camera: expected a V4L2 character device such as /dev/video0");
  const Fd fd(::open(path.c_str(), O_RDWR | O_NONBLOCK | O_NOCTTY | O_CLOEXEC));
  if (fd.get() < 0) {
    const int err = errno;
    if (err == EACCES || err == EPERM) return io("permission denied (is this user in the 'video' group?)");
    if (err == EBUSY) return io("the device is busy (another program is using the camera)");
    if (err == ENODEV || err == ENXIO) return io("no device behind this node (the camera was unplugged?)");
    return io("cannot open the device: " + errno_text(err));
  }
  v4l2_capability cap{};
  int rc = 0;
  do {
    rc = ::ioctl(fd.get(), VIDIOC_QUERYCAP, &cap);
  } while (rc != 0 && errno == EINTR);
  if (rc != 0) return io("not a V4L2 video device (VIDIOC_QUERYCAP: " + errno_text(errno) + ")");
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & (V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_VIDEO_CAPTURE_MPLANE))) {
    return io(
        "a V4L2 device that does not capture video (a camera's metadata or output node? "
        "try a neighbouring /dev/videoN)");
  }
  return Ok{};
}

// Built before the device is opened, so that the cv::VideoCapture (which is not movable, only
// shallowly copyable) lives in place from the start.
class CameraReader final : public FrameReader {
 public:
  explicit CameraReader(std::string name) : name_(std::move(name)) {}
  cv::VideoCapture& capture() { return capture_; }
  void set_first(RawFrame first) { first_ = std::move(first); }

  Result<std::optional<RawFrame>> read(std::int64_t index) override {
    if (first_) {
      std::optional<RawFrame> f = std::move(first_);
      first_.reset();
      return f;
    }
    RawFrame f;
    Status s = grab(name_, capture_, f, "frame " + std::to_string(index));
    if (!s) return s.error();
    return std::optional<RawFrame>(std::move(f));
  }

  // One grab, timed when it returns, then the decode into a fresh Mat.
  static Status grab(const std::string& name, cv::VideoCapture& capture, RawFrame& out, const std::string& field) {
    try {
      if (!capture.grab()) {
        return Error(ErrorKind::kIo, name, field, "the grab failed (the camera was unplugged, stopped, or gave no frame in time)");
      }
      out.capture_time_ns = steady_now_ns();
      if (!capture.retrieve(out.image) || out.image.empty()) {
        return Error(ErrorKind::kIo, name, field, "the camera gave a frame that could not be decoded");
      }
    } catch (const cv::Exception& e) {
      return Error(ErrorKind::kIo, name, field, std::string("OpenCV failed: ") + e.what());
    }
    return Ok{};
  }

 private:
  std::string name_;
  cv::VideoCapture capture_;
  std::optional<RawFrame> first_;  // grabbed at open, handed out as frame 0
};

}  // namespace

Result<OpenedReader> open_camera(const SourceSpec& spec) {
  Result<CameraDevice> device = parse_device(spec.device);
  if (!device) return device.error();
  const bool by_index = device->index >= 0;
  const std::string path = by_index ? "/dev/video" + std::to_string(device->index) : device->path;
  const std::string name = by_index ? "camera " + std::to_string(device->index) + " (" + path + ")" : "camera " + path;
  if (Status s = check_capture_device(name, path); !s) return s.error();

  auto reader = std::make_unique<CameraReader>(name);
  cv::VideoCapture& capture = reader->capture();
  try {
    const bool opened = by_index ? capture.open(device->index, cv::CAP_V4L2) : capture.open(path, cv::CAP_V4L2);
    if (!opened || !capture.isOpened()) {
      return Error(ErrorKind::kIo, name, "", "OpenCV's V4L2 backend cannot open it (in use, or a format it does not read)");
    }
    // The mode is requested before the first grab; the camera takes its nearest mode.
    if (spec.width > 0) capture.set(cv::CAP_PROP_FRAME_WIDTH, spec.width);
    if (spec.height > 0) capture.set(cv::CAP_PROP_FRAME_HEIGHT, spec.height);
    if (spec.fps > 0) capture.set(cv::CAP_PROP_FPS, spec.fps);
  } catch (const cv::Exception& e) {
    return Error(ErrorKind::kIo, name, "", std::string("cannot open the camera: OpenCV failed: ") + e.what());
  }

  RawFrame first;
  if (Status s = CameraReader::grab(name, capture, first, "first frame"); !s) {
    return Error(ErrorKind::kIo, name, "", "opened, but the first grab failed: " + s.error().what());
  }
  SourceInfo info;
  info.kind = SourceSpec::Kind::kCamera;
  info.name = name;
  info.live = true;
  info.width = first.image.cols;
  info.height = first.image.rows;
  double fps = 0;
  try {
    fps = capture.get(cv::CAP_PROP_FPS);
  } catch (const cv::Exception&) {
    fps = 0;  // unknown
  }
  info.fps = std::isfinite(fps) && fps > 0 ? fps : spec.fps;
  info.frame_count = 0;
  reader->set_first(std::move(first));
  return OpenedReader{std::move(reader), std::move(info)};
}

}  // namespace avateer::tracker::frame_source_detail
