// avateer/avatar_runtime/hud.h — what the renderer tells its viewer about each user's streams, drawn
// as text over the picture; and the contact sheet (a grid of frames) of an offscreen run.
//
// Per user and stream (body, face) the HUD shows:
//   rate     frames per second received, over the last StreamCounterOptions::rate_window seconds;
//   latency  receive time minus capture time (ms), when known: the capture time is the frame's
//            capture_time_ns on the capturer's monotonic clock plus the announce's
//            wall_clock_offset_ns (DESIGN.md "Time"); without an announce it is unknown ("-");
//   loss     frames missing from the sequence (a gap s > p + 1 after p counts s - p - 1), as a
//            percentage of the frames expected (received + lost).
// The numbers come from a StreamCounter (below: what AvatarScene keeps by itself, from the frames it
// is given), or from net's per-channel statistics (net/stream_stats.h) when the program has them:
// AvatarScene::set_stats() replaces the scene's own.
//
// Drawing: the lines are rendered with cv::putText into a BGRA image (render_hud_image), uploaded
// as a texture and drawn as one screen-aligned quad (render's kTextured program, blended) at the
// top-left corner of the framebuffer, one image pixel per framebuffer pixel. No GUI toolkit.
//
//   Hud hud;
//   std::vector<std::string> lines = hud_lines(scene.hud_entries());
//   Status s = hud.draw(device, lines);      // after the scene, before read_pixels / swap
//
// Thread safety: StreamCounter, Hud: one thread's. Free functions are pure. Nothing is printed.
// Failures: Hud::draw returns the render module's errors (a texture or mesh it cannot make).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/render/device.h"

namespace avateer::avatar {

// One stream's numbers, as the HUD prints them.
struct StreamStatsView {
  std::uint64_t frames = 0;          // frames received
  double rate_hz = 0;                // over the rate window
  std::optional<double> latency_ms;  // mean over the latency window; nullopt: unknown
  double loss_percent = 0;           // lost / (frames + lost) * 100
  bool operator==(const StreamStatsView&) const = default;
};

// A user's line of the HUD.
struct UserStats {
  StreamStatsView body;
  StreamStatsView face;
  bool operator==(const UserStats&) const = default;
};

struct StreamCounterOptions {
  double rate_window = 2.0;         // seconds
  std::size_t latency_window = 64;  // frames
};

// Rate, latency and loss of one stream from the frames as they arrive. Value type.
class StreamCounter {
 public:
  explicit StreamCounter(StreamCounterOptions options = {}) : options_(options) {}
  // One frame: its sequence number, when it arrived (seconds, any monotonic clock, non-decreasing)
  // and its latency in ms when known. A sequence at or below the previous one restarts the gap
  // tracking from it (a restarted publisher) without counting a loss.
  void on_frame(std::uint64_t sequence, double receive_seconds, std::optional<double> latency_ms = std::nullopt);
  // The numbers at time `now_seconds` (the rate counts arrivals within the window before it).
  StreamStatsView view(double now_seconds) const;
  std::uint64_t frames() const { return frames_; }
  std::uint64_t lost() const { return lost_; }

 private:
  StreamCounterOptions options_;
  std::uint64_t frames_ = 0, lost_ = 0;
  std::optional<std::uint64_t> last_sequence_;
  std::deque<double> arrivals_;
  std::deque<double> latencies_;
};

// One HUD entry: a user's name and numbers.
struct HudEntry {
  std::string user;
  std::string avatar;  // the avatar's file name (or "capsule man")
  UserStats stats;
};

// The HUD's text: one line per user with a body and/or face stream, e.g.
//   "alice  body 30.0 Hz 12.4 ms 0.0%  face 29.8 Hz - 1.2%"     ("-": latency unknown)
// A stream that received nothing is left out; a user with no streams shows "waiting".
std::vector<std::string> hud_lines(const std::vector<HudEntry>& entries);

struct HudStyle {
  double font_scale = 0.5;  // cv::FONT_HERSHEY_SIMPLEX scale
  int thickness = 1;
  int padding = 6;   // pixels around the text block
  int line_gap = 6;  // pixels between lines
  cv::Scalar text_bgra{240, 240, 240, 255};
  cv::Scalar band_bgra{20, 20, 20, 160};  // the translucent band behind the text
};

// The lines drawn as a BGRA image (CV_8UC4) just large enough for them (at least 1 x 1, all
// transparent when there are no lines), its width at most `max_width` pixels (longer lines are
// clipped).
cv::Mat render_hud_image(const std::vector<std::string>& lines, int max_width, const HudStyle& style = {});
// The size render_hud_image() gives, without drawing (e.g. to leave room for the HUD when framing).
cv::Size hud_image_size(const std::vector<std::string>& lines, int max_width, const HudStyle& style = {});

// Draws the HUD image at the top-left of a Device's framebuffer. Owns one texture and one quad
// mesh on the Device it first draws with; release() frees them (the Device also frees them when it
// is destroyed).
class Hud {
 public:
  explicit Hud(HudStyle style = {});
  ~Hud();
  Hud(Hud&&) noexcept;
  Hud& operator=(Hud&&) noexcept;
  Hud(const Hud&) = delete;
  Hud& operator=(const Hud&) = delete;

  // Renders `lines`, uploads them and draws the quad (blended, no depth test) over the whole
  // framebuffer's viewport. Nothing is drawn for no lines.
  Status draw(render::Device& device, const std::vector<std::string>& lines);
  void release(render::Device& device);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// A contact sheet: `frames` (BGR or BGRA, any sizes) shrunk to thumbnails of `thumb_width` pixels
// (aspect kept, the first frame's) in a grid of `columns`, left to right then top to bottom, each
// captioned at its bottom left with `labels` when given (labels.size() == frames.size()). BGR result.
// Fails (kInvalid, source "contact_sheet") on no frames, columns < 1, thumb_width < 8, an empty
// frame or one of another type, or a labels count that differs.
Result<cv::Mat> contact_sheet(const std::vector<cv::Mat>& frames, int columns, int thumb_width, const std::vector<std::string>& labels = {});

}  // namespace avateer::avatar
