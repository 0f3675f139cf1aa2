// avateer-view's output: the Device (window or EGL offscreen), numbered PNG frames, an MJPG video
// and a contact sheet; and the default avatar's whereabouts.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "avateer/data_schema/files.h"
#include "view/view.h"

namespace fs = std::filesystem;

namespace avateer::apps::view {

namespace {

fs::path shared_data_root() {
  if (const char* env = std::getenv("AVATEER_SHARED_DATA"); env && *env) return env;
#ifdef AVATEER_DEFAULT_SHARED_DATA
  return AVATEER_DEFAULT_SHARED_DATA;
#else
  return "../shared/data";
#endif
}

fs::path source_root() {
  if (const char* env = std::getenv("AVATEER_SOURCE_DIR"); env && *env) return env;
#ifdef AVATEER_DEFAULT_SOURCE_DIR
  return AVATEER_DEFAULT_SOURCE_DIR;
#else
  return ".";
#endif
}

std::string frame_name(long long index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%05lld.png", index);
  return buf;
}

}  // namespace

std::optional<fs::path> default_avatar_file() {
  std::error_code ec;
  const fs::path p = shared_data_root() / "avatars" / "CesiumMan.glb";
  if (fs::is_regular_file(p, ec)) return p;
  return std::nullopt;
}

fs::path bone_map_folder() { return source_root() / "bone-maps"; }

std::optional<fs::path> bone_map_for(const fs::path& avatar, const fs::path& given) {
  if (!given.empty()) return given;
  std::error_code ec;
  const fs::path p = bone_map_folder() / (avatar.stem().string() + ".json");
  if (fs::is_regular_file(p, ec)) return p;
  return std::nullopt;
}

Result<std::shared_ptr<const avatar::Avatar>> load_view_avatar(avatar::AvatarLibrary& library, const ViewOptions& o, const fs::path& file) {
  fs::path path = file.empty() ? o.avatar : file;
  if (path == "capsule") return library.capsule_man();
  if (path.empty()) {
    if (auto d = default_avatar_file()) path = *d;
  }
  if (path.empty()) return library.capsule_man();
  avatar::AvatarOptions ao;
  ao.bone_map = bone_map_for(path, file.empty() ? o.bone_map : fs::path());
  return library.load(path, ao);
}

avatar::SceneCamera framed_camera(Eigen::AlignedBox3f box, float aspect, int hud_height, int frame_height, const avatar::SceneOptions& options) {
  if (!box.isEmpty() && hud_height > 0 && frame_height > hud_height) {
    const float f = static_cast<float>(hud_height) / static_cast<float>(frame_height);
    box.max().y() += box.sizes().y() * f / (1 - f);
  }
  return avatar::frame_box(box, aspect, options.fovy_degrees, options.framing_margin);
}

Result<FrameOutput> FrameOutput::open(const ViewOptions& o) {
  FrameOutput out;
  out.o_ = &o;
  render::DeviceOptions d;
  d.backend = o.window ? render::Backend::kGlfwWindow : render::Backend::kEglSurfaceless;
  d.width = o.width;
  d.height = o.height;
  d.window_title = "avateer-view";
  d.vsync = false;
  auto device = render::Device::create(d);
  if (!device) return device.error();
  out.device_ = std::make_unique<render::Device>(std::move(device).value());
  if (!o.offscreen_dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.offscreen_dir, ec);
    if (ec || !fs::is_directory(o.offscreen_dir)) {
      return Error(ErrorKind::kIo, o.offscreen_dir.string(), "--offscreen", "cannot create the folder: " + ec.message());
    }
  }
  if (!o.video.empty()) {
    cv::VideoWriter w;
    bool opened = false;
    try {
      opened = w.open(o.video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), o.fps, cv::Size(o.width, o.height));
    } catch (const cv::Exception&) {
      opened = false;
    }
    if (!opened) return Error(ErrorKind::kIo, o.video.string(), "--video", "OpenCV cannot open an MJPG video writer there");
    out.video_.emplace(std::move(w));
  }
  return out;
}

bool FrameOutput::window_closed() const { return o_->window && device_->should_close(); }

float FrameOutput::aspect() const {
  const render::Size s = device_->framebuffer_size();
  return s.height > 0 ? static_cast<float>(s.width) / static_cast<float>(s.height) : 1.0f;
}

Status FrameOutput::finish_frame(long long index) {
  const bool need_pixels = !o_->offscreen_dir.empty() || video_ || !o_->contact_sheet.empty();
  if (need_pixels) {
    auto pixels = device_->read_pixels(render::PixelFormat::kBgr);
    if (!pixels) return pixels.error();
    if (!o_->offscreen_dir.empty()) {
      const fs::path path = o_->offscreen_dir / frame_name(index);
      std::vector<std::uint8_t> png;
      bool encoded = false;
      try {
        encoded = cv::imencode(".png", *pixels, png);
      } catch (const cv::Exception&) {
        encoded = false;
      }
      if (!encoded) return Error(ErrorKind::kIo, path.string(), "", "cannot encode the frame as PNG");
      if (Status s = schema::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size())); !s) return s.error();
      ++written_;
    }
    if (video_) {
      cv::Mat frame = *pixels;
      if (frame.cols != o_->width || frame.rows != o_->height) cv::resize(frame, frame, cv::Size(o_->width, o_->height));
      video_->write(frame);
    }
    if (!o_->contact_sheet.empty()) {
      // Keep every frame's thumbnail-sized copy would cost memory on long runs: keep the frames
      // whose index falls on the sheet's grid for the planned count, else a rolling sample.
      const long long planned = planned_ > 0 ? planned_ : (o_->frames > 0 ? o_->frames : 0);
      const int n = std::max(o_->sheet_frames, 1);
      bool keep = true;
      if (planned > 0) {
        keep = false;
        for (int k = 0; k < n && !keep; ++k) keep = index == (planned - 1) * k / std::max(n - 1, 1);
      }
      if (keep) {
        cv::Mat small;
        cv::resize(*pixels, small, cv::Size(320, std::max(1, 320 * pixels->rows / std::max(pixels->cols, 1))), 0, 0, cv::INTER_AREA);
        sheet_.emplace_back(index, small);
        if (planned == 0 && static_cast<int>(sheet_.size()) > 4 * n) {
          // Thin out: keep every other one, so the sheet spans the whole run.
          std::vector<std::pair<long long, cv::Mat>> thinned;
          for (std::size_t i = 0; i < sheet_.size(); i += 2) thinned.push_back(sheet_[i]);
          sheet_ = std::move(thinned);
        }
      }
    }
  }
  if (o_->window) {
    if (Status s = device_->swap_buffers(); !s) return s.error();
    device_->poll_events();
  }
  return Ok{};
}

Result<long long> FrameOutput::close() {
  if (video_) {
    video_->release();
    video_.reset();
  }
  if (!o_->contact_sheet.empty() && !sheet_.empty()) {
    const int n = std::max(o_->sheet_frames, 1);
    std::vector<cv::Mat> frames;
    std::vector<std::string> labels;
    for (int k = 0; k < n; ++k) {
      const std::size_t i = sheet_.size() == 1 ? 0 : static_cast<std::size_t>((sheet_.size() - 1) * k / std::max(n - 1, 1));
      if (!labels.empty() && labels.back() == "#" + std::to_string(sheet_[i].first)) continue;
      frames.push_back(sheet_[i].second);
      labels.push_back("#" + std::to_string(sheet_[i].first));
    }
    const int columns = frames.size() <= 4 ? static_cast<int>(frames.size()) : 4;
    auto sheet = avatar::contact_sheet(frames, columns, 320, labels);
    if (!sheet) return sheet.error();
    std::vector<std::uint8_t> png;
    bool encoded = false;
    try {
      encoded = cv::imencode(".png", *sheet, png);
    } catch (const cv::Exception&) {
      encoded = false;
    }
    if (!encoded) return Error(ErrorKind::kIo, o_->contact_sheet.string(), "--contact-sheet", "cannot encode the sheet as PNG");
    if (Status s = schema::write_file_atomic(o_->contact_sheet, std::string_view(reinterpret_cast<const char*>(png.data()), png.size())); !s)
      return s.error();
  }
  return written_;
}

}  // namespace avateer::apps::view
