// avateer-view's parts: the options main.cpp parses, the avatar and template choice, the frame
// output (window, PNG frames, video, contact sheet), and the two modes (live.cpp, offline.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "../common/cli.h"
#include "avateer/avatar_runtime/hud.h"
#include "avateer/avatar_runtime/scene.h"
#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/render/device.h"

namespace avateer::apps::view {

struct ViewOptions {
  // Output.
  bool window = false;
  std::filesystem::path offscreen_dir;  // numbered PNG frames (frame_00000.png, ...)
  long long frames = 0;                 // frames to render; 0: all (offline) / until stopped (live)
  int width = 960, height = 540;
  std::filesystem::path video;          // MJPG .avi
  std::filesystem::path contact_sheet;  // a grid of sheet_frames frames
  int sheet_frames = 12;
  double fps = 30;  // live: frames per second drawn; video: its rate
  bool hud = true;
  bool cpu_skinning = false;
  bool quiet = false;
  // Avatars and faces.
  std::filesystem::path avatar;  // empty: the default avatar (see resolve_default_avatar)
  std::filesystem::path bone_map;
  std::string template_arg;  // empty: the announce's, else the default template
  // Live.
  std::string room, nats_url;
  std::vector<std::string> users;
  double user_timeout = 5.0;          // seconds without a message and without presence
  double seconds = 0;                 // stop after this long (0: never)
  std::filesystem::path asset_cache;  // fetched assets; empty: <temp>/avateer-view-assets
  // Offline.
  std::filesystem::path bvh, kinect;
  std::string kinect_format;
  std::filesystem::path face_recording;
  std::optional<double> turn_degrees;  // unset: 180 for BVH (the shared clips face +Z), 0 for Kinect
  std::string units;                   // BVH units ("cm", ...); empty: guessed
  bool mirror = false;
  std::string user = "clip";
};

// fail(), stop_requested() and install_stop_signals(): avateer::apps, ../common/cli.h.

// The avatar file used when none is given: CesiumMan.glb from the shared data folder
// ($AVATEER_SHARED_DATA, else the build's ../shared/data) when it is there; nullopt otherwise (then
// the capsule man). And the bone map of an avatar file: the given one, else the repository's
// bone-maps/<stem>.json when it exists.
std::optional<std::filesystem::path> default_avatar_file();
std::optional<std::filesystem::path> bone_map_for(const std::filesystem::path& avatar, const std::filesystem::path& given);
std::filesystem::path bone_map_folder();  // the repository's bone-maps/ ($AVATEER_SOURCE_DIR, else the build's source)

// Loads --avatar (or the default) through the library; the capsule man when there is no file or
// the avatar is "capsule".
Result<std::shared_ptr<const avatar::Avatar>> load_view_avatar(avatar::AvatarLibrary& library, const ViewOptions& o,
                                                               const std::filesystem::path& file = {});

// Where frames go: a window or an offscreen Device, numbered PNGs, a video, a contact sheet.
class FrameOutput {
 public:
  static Result<FrameOutput> open(const ViewOptions& o);
  render::Device& device() { return *device_; }
  // Called after the scene and HUD are drawn: writes frame `index` (PNG, video, sheet), swaps.
  Status finish_frame(long long index);
  // Writes the contact sheet and closes the video. Returns the number of PNG frames written.
  Result<long long> close();
  bool window_closed() const;
  // How many frames the run will draw, when known (the contact sheet picks evenly among them).
  void set_planned_frames(long long n) { planned_ = n; }
  float aspect() const;

 private:
  const ViewOptions* o_ = nullptr;
  std::unique_ptr<render::Device> device_;
  std::optional<cv::VideoWriter> video_;
  std::vector<std::pair<long long, cv::Mat>> sheet_;  // (index, frame) candidates
  long long written_ = 0;
  long long planned_ = 0;
};

// The scene's framing (frame_box) of `box`, with the box grown upward so that a HUD image of
// `hud_height` pixels at the top of a `frame_height` pixel picture does not cover the heads.
avatar::SceneCamera framed_camera(Eigen::AlignedBox3f box, float aspect, int hud_height, int frame_height, const avatar::SceneOptions& options);

int run_live(const ViewOptions& o);
int run_offline(const ViewOptions& o);

}  // namespace avateer::apps::view
