// The HUD (hud.h): stream counters, the text, its image and its screen quad; the contact sheet.
#include "avateer/avatar_runtime/hud.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "avateer/render/camera.h"

namespace avateer::avatar {
namespace {

constexpr const char* kSheetSource = "contact_sheet";
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

std::string stream_text(const char* name, const StreamStatsView& s) {
  char buf[128];
  if (s.latency_ms) {
    std::snprintf(buf, sizeof buf, "%s %.1f Hz %.1f ms %.1f%%", name, s.rate_hz, *s.latency_ms, s.loss_percent);
  } else {
    std::snprintf(buf, sizeof buf, "%s %.1f Hz - %.1f%%", name, s.rate_hz, s.loss_percent);
  }
  return buf;
}

}  // namespace

void StreamCounter::on_frame(std::uint64_t sequence, double receive_seconds, std::optional<double> latency_ms) {
  if (last_sequence_ && sequence > *last_sequence_ + 1) lost_ += sequence - *last_sequence_ - 1;
  last_sequence_ = sequence;
  ++frames_;
  arrivals_.push_back(receive_seconds);
  while (!arrivals_.empty() && arrivals_.front() < receive_seconds - options_.rate_window) arrivals_.pop_front();
  if (latency_ms && std::isfinite(*latency_ms)) {
    latencies_.push_back(*latency_ms);
    while (latencies_.size() > std::max<std::size_t>(options_.latency_window, 1)) latencies_.pop_front();
  }
}

StreamStatsView StreamCounter::view(double now_seconds) const {
  StreamStatsView v;
  v.frames = frames_;
  std::size_t recent = 0;
  double first = now_seconds;
  for (double t : arrivals_) {
    if (t >= now_seconds - options_.rate_window && t <= now_seconds) {
      ++recent;
      first = std::min(first, t);
    }
  }
  // Over the window, or over the time since the first arrival when the stream is younger.
  const double span = std::min(options_.rate_window, std::max(now_seconds - first, 0.0));
  if (recent >= 2 && span > 0) {
    v.rate_hz = static_cast<double>(recent - 1) / span;
  }
  if (!latencies_.empty()) {
    double sum = 0;
    for (double l : latencies_) sum += l;
    v.latency_ms = sum / static_cast<double>(latencies_.size());
  }
  if (frames_ + lost_ > 0) v.loss_percent = 100.0 * static_cast<double>(lost_) / static_cast<double>(frames_ + lost_);
  return v;
}

std::vector<std::string> hud_lines(const std::vector<HudEntry>& entries) {
  std::vector<std::string> lines;
  lines.reserve(entries.size());
  for (const HudEntry& e : entries) {
    std::string line = e.user;
    if (!e.avatar.empty()) line += " (" + e.avatar + ")";
    bool any = false;
    if (e.stats.body.frames > 0) {
      line += "  " + stream_text("body", e.stats.body);
      any = true;
    }
    if (e.stats.face.frames > 0) {
      line += "  " + stream_text("face", e.stats.face);
      any = true;
    }
    if (!any) line += "  waiting";
    lines.push_back(std::move(line));
  }
  return lines;
}

namespace {

struct HudLayout {
  cv::Size size{1, 1};
  int line_height = 0, step = 0;
};

HudLayout hud_layout(const std::vector<std::string>& lines, int max_width, const HudStyle& style) {
  HudLayout l;
  if (lines.empty() || max_width < 1) return l;
  int width = 0, baseline = 0;
  for (const std::string& line : lines) {
    int b = 0;
    const cv::Size s = cv::getTextSize(line, kFont, style.font_scale, style.thickness, &b);
    width = std::max(width, s.width);
    l.line_height = std::max(l.line_height, s.height);
    baseline = std::max(baseline, b);
  }
  l.step = l.line_height + baseline + style.line_gap;
  const int w = std::min(max_width, width + 2 * style.padding);
  const int h = 2 * style.padding + static_cast<int>(lines.size()) * l.step - style.line_gap;
  l.size = cv::Size(std::max(w, 1), std::max(h, 1));
  return l;
}

}  // namespace

cv::Size hud_image_size(const std::vector<std::string>& lines, int max_width, const HudStyle& style) {
  return hud_layout(lines, max_width, style).size;
}

cv::Mat render_hud_image(const std::vector<std::string>& lines, int max_width, const HudStyle& style) {
  if (lines.empty() || max_width < 1) return cv::Mat(1, 1, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  const HudLayout l = hud_layout(lines, max_width, style);
  cv::Mat image(l.size, CV_8UC4, style.band_bgra);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int y = style.padding + static_cast<int>(i) * l.step + l.line_height;
    cv::putText(image, lines[i], {style.padding, y}, kFont, style.font_scale, style.text_bgra, style.thickness, cv::LINE_AA);
  }
  return image;
}

struct Hud::State {
  HudStyle style;
  render::Device* device = nullptr;
  render::MeshHandle quad;
  render::TextureHandle texture;
  std::vector<std::string> lines;  // what the texture shows
  cv::Size image_size;
};

Hud::Hud(HudStyle style) : state_(std::make_unique<State>()) { state_->style = style; }
Hud::~Hud() = default;
Hud::Hud(Hud&&) noexcept = default;
Hud& Hud::operator=(Hud&&) noexcept = default;

void Hud::release(render::Device& device) {
  if (!state_ || state_->device != &device) return;
  if (device.alive(state_->quad)) (void)device.destroy(state_->quad);
  if (device.alive(state_->texture)) (void)device.destroy(state_->texture);
  state_->quad = {};
  state_->texture = {};
  state_->lines.clear();
  state_->device = nullptr;
}

Status Hud::draw(render::Device& device, const std::vector<std::string>& lines) {
  State& s = *state_;
  if (lines.empty()) return Ok{};
  if (s.device != &device) {
    s.device = &device;
    s.quad = {};
    s.texture = {};
    s.lines.clear();
  }
  const render::Size fb = device.framebuffer_size();
  if (fb.width < 1 || fb.height < 1) return Ok{};  // a minimised window
  if (!device.alive(s.quad)) {
    auto m = device.create_mesh(render::unit_quad());
    if (!m) return m.error();
    s.quad = *m;
  }
  if (!device.alive(s.texture) || lines != s.lines) {
    const cv::Mat image = render_hud_image(lines, fb.width, s.style);
    if (device.alive(s.texture)) {
      if (Status u = device.update_texture(s.texture, image); !u) return u.error();
    } else {
      auto t = device.create_texture(image, {.filter = render::TextureFilter::kNearest});
      if (!t) return t.error();
      s.texture = *t;
    }
    s.lines = lines;
    s.image_size = image.size();
  }
  // Pixels (x right, y down) -> NDC, and the unit quad onto the image's rectangle at the top left.
  const Eigen::Matrix4f pixels = render::orthographic(0.0f, static_cast<float>(fb.width), static_cast<float>(fb.height), 0.0f, -1.0f, 1.0f);
  render::DrawParams p;
  p.mvp = pixels * render::quad_to_rect(0, 0, static_cast<float>(s.image_size.width), static_cast<float>(s.image_size.height));
  p.texture = s.texture;
  p.blend = true;
  p.depth_test = false;
  p.depth_write = false;
  const render::Viewport saved = device.viewport();
  device.set_viewport({});
  Status drawn = device.draw(s.quad, device.builtin_program(render::BuiltinProgram::kTextured), p);
  device.set_viewport(saved);
  return drawn;
}

Result<cv::Mat> contact_sheet(const std::vector<cv::Mat>& frames, int columns, int thumb_width, const std::vector<std::string>& labels) {
  if (frames.empty()) return Error(ErrorKind::kInvalid, kSheetSource, "frames", "expected at least one frame, found none");
  if (columns < 1) return Error(ErrorKind::kInvalid, kSheetSource, "columns", "expected >= 1, found " + std::to_string(columns));
  if (thumb_width < 8) return Error(ErrorKind::kInvalid, kSheetSource, "thumb_width", "expected >= 8, found " + std::to_string(thumb_width));
  if (!labels.empty() && labels.size() != frames.size()) {
    return Error(ErrorKind::kInvalid, kSheetSource, "labels",
                 "expected " + std::to_string(frames.size()) + " (one per frame), found " + std::to_string(labels.size()));
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].empty() || (frames[i].type() != CV_8UC3 && frames[i].type() != CV_8UC4)) {
      return Error(ErrorKind::kInvalid, kSheetSource, "frames[" + std::to_string(i) + "]", "expected a non-empty 8-bit BGR or BGRA image");
    }
  }
  const double aspect = static_cast<double>(frames[0].rows) / frames[0].cols;
  const int thumb_height = std::max(1, static_cast<int>(std::lround(thumb_width * aspect)));
  const int cols = std::min<int>(columns, static_cast<int>(frames.size()));
  const int rows = (static_cast<int>(frames.size()) + cols - 1) / cols;
  constexpr int kGap = 4;
  cv::Mat sheet(rows * (thumb_height + kGap) + kGap, cols * (thumb_width + kGap) + kGap, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::Mat bgr, thumb;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].channels() == 4) {
      cv::cvtColor(frames[i], bgr, cv::COLOR_BGRA2BGR);
    } else {
      bgr = frames[i];
    }
    cv::resize(bgr, thumb, {thumb_width, thumb_height}, 0, 0, cv::INTER_AREA);
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    const cv::Rect at(kGap + c * (thumb_width + kGap), kGap + r * (thumb_height + kGap), thumb_width, thumb_height);
    thumb.copyTo(sheet(at));
    if (!labels.empty()) {
      // Bottom left, clear of a HUD drawn at the frame's top left.
      cv::putText(sheet, labels[i], {at.x + 4, at.y + thumb_height - 6}, kFont, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
  }
  return sheet;
}

}  // namespace avateer::avatar
