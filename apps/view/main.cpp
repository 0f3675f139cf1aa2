// avateer-view: the renderer. Every subscribed user's skinned avatar, posed by Algorithm 1 from
// their body channel and wearing their live face (Algorithm 2), in a window or offscreen.
//   live     avateer-view --room R [--users a,b] [--nats URL] [--window | --offscreen DIR [--frames N]]
//                         [--size WxH] [--avatar FILE] [--bone-map FILE] [--template FILE]
//                         [--video FILE.avi] [--contact-sheet FILE] [--seconds S] [--timeout S]
//   offline  avateer-view (--bvh FILE | --kinect FILE --kinect-format F) [--avatar GLB_OR_VRM]
//                         [--bone-map FILE] --offscreen DIR [--frames N] [--size WxH]
//                         [--contact-sheet FILE] [--face-recording FILE] [--video FILE.avi]
// Without --avatar: CesiumMan from the shared data folder when it is there, else the capsule man
// made in code (docs/avatar/view.md). Without --nats: the shared local nats-server of this
// machine. Prints "frames N  written W  fps F" at the end.
#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>

#include "view/view.h"

using namespace avateer;
using namespace avateer::apps::view;
using avateer::apps::fail;
using avateer::apps::install_stop_signals;

namespace {

Result<std::pair<int, int>> parse_size(const std::string& text) {
  const auto x = text.find('x');
  int w = 0, h = 0;
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t used = 0;
    w = std::stoi(text.substr(0, x), &used);
    if (used != x) throw std::invalid_argument("width");
    h = std::stoi(text.substr(x + 1), &used);
    if (used != text.size() - x - 1) throw std::invalid_argument("height");
  } catch (const std::exception&) {
    return Error(ErrorKind::kInvalid, "avateer-view", "--size", "expected WIDTHxHEIGHT (e.g. 960x540), found \"" + text + "\"");
  }
  if (w < 16 || h < 16 || w > 8192 || h > 8192) {
    return Error(ErrorKind::kInvalid, "avateer-view", "--size", "each side must be 16..8192 pixels, found " + text);
  }
  return std::pair{w, h};
}

std::vector<std::string> split_users(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-view: the renderer: every user's avatar posed by Algorithm 1 with their live face (Algorithm 2)"};
  ViewOptions o;
  std::string size = "960x540", users, offscreen, bvh, kinect, avatar_file, bone_map, video, sheet, face_recording, cache;
  double turn = 0;
  bool no_hud = false;
  app.add_option("--room", o.room, "Live: the room to show");
  app.add_option("--users", users, "Live: only these users (comma-separated); default: everyone in the room");
  app.add_option("--nats", o.nats_url, "Live: a NATS server URL; default: the shared local server of this machine");
  app.add_flag("--window", o.window, "Draw in a window (GLFW; needs a display)");
  app.add_option("--offscreen", offscreen, "Draw offscreen (EGL) and write numbered PNG frames into this folder (created if needed)");
  app.add_option("--frames", o.frames, "Frames to draw (offline: default all of the clip; live: default until stopped)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--size", size, "The picture's size, WIDTHxHEIGHT")->capture_default_str();
  app.add_option("--fps", o.fps, "Live: frames drawn per second; also the video's rate")->check(CLI::Range(1.0, 240.0))->capture_default_str();
  app.add_option("--avatar", avatar_file,
                 "An avatar file (.glb, .gltf, .vrm) for every user without one of their own, or \"capsule\" (the capsule man made in code)");
  app.add_option("--bone-map", bone_map, "The avatar's bone-map JSON (default: the repository's bone-maps/<avatar name>.json)");
  app.add_option("--template", o.template_arg, "The face template for every user (manifest or mesh, or \"default\"); default: each announce's");
  app.add_option("--video", video, "Also write an MJPG video (.avi)");
  app.add_option("--contact-sheet", sheet, "Also write a contact sheet PNG (a grid of frames)");
  app.add_option("--sheet-frames", o.sheet_frames, "Frames on the contact sheet")->check(CLI::Range(1, 64))->capture_default_str();
  app.add_flag("--no-hud", no_hud, "No per-user rate / latency / loss text");
  app.add_flag("--cpu-skinning", o.cpu_skinning, "Skin on the CPU (skinning.h) instead of the GPU");
  app.add_option("--seconds", o.seconds, "Live: stop after this many seconds (0: never)")->check(CLI::NonNegativeNumber);
  app.add_option("--timeout", o.user_timeout, "Live: remove a user after this many seconds with no message and no announce")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--asset-cache", cache, "Live: where fetched avatars and templates are kept (default: <temp>/avateer-view-assets)");
  app.add_option("--bvh", bvh, "Offline: a BVH clip");
  app.add_option("--kinect", kinect, "Offline: a Kinect v1 skeleton recording (with --kinect-format)");
  app.add_option("--kinect-format", o.kinect_format, "msrc12, utkinect or msr3d");
  app.add_option("--units", o.units, "Offline BVH: the file's units (m, cm, mm, inch, cmu); default: guessed from the figure's height");
  auto* turn_opt = app.add_option(
      "--turn", turn, "Offline: turn the clip about +Y by this many degrees (default: 180 for BVH, whose shared clips face +Z; 0 for Kinect)");
  app.add_flag("--mirror", o.mirror, "Offline: swap left and right");
  app.add_option("--face-recording", face_recording, "Offline: an avateer recording whose FaceFrames / TextureFrames drive the face");
  app.add_option("--user", o.user, "Offline: the user's name on the HUD")->capture_default_str();
  app.add_flag("--quiet", o.quiet, "Only the summary line");
  CLI11_PARSE(app, argc, argv);

  auto sz = parse_size(size);
  if (!sz) return fail(sz.error());
  o.width = sz->first;
  o.height = sz->second;
  o.users = split_users(users);
  o.offscreen_dir = offscreen;
  o.avatar = avatar_file;
  o.bone_map = bone_map;
  o.video = video;
  o.contact_sheet = sheet;
  o.face_recording = face_recording;
  o.asset_cache = cache;
  o.hud = !no_hud;
  o.bvh = bvh;
  o.kinect = kinect;
  if (turn_opt->count() > 0) o.turn_degrees = turn;

  const bool offline = !bvh.empty() || !kinect.empty();
  auto bad = [](const std::string& field, const std::string& what) { return fail(Error(ErrorKind::kInvalid, "avateer-view", field, what)); };
  if (!bvh.empty() && !kinect.empty()) return bad("--bvh/--kinect", "give one clip, not both");
  if (!kinect.empty() && o.kinect_format.empty()) return bad("--kinect-format", "needed with --kinect (msrc12, utkinect or msr3d)");
  if (o.window && !offscreen.empty()) return bad("--window/--offscreen", "give one output, not both");
  if (offline) {
    if (!o.room.empty()) return bad("--room", "a live option; offline mode (--bvh / --kinect) uses no network");
    if (!o.window && offscreen.empty() && video.empty() && sheet.empty())
      return bad("--offscreen", "offline mode needs an output folder (or --window, --video, --contact-sheet)");
  } else {
    if (o.room.empty()) return bad("--room", "needed for live mode (or --bvh / --kinect for offline)");
    if (!face_recording.empty()) return bad("--face-recording", "an offline option (with --bvh / --kinect)");
    if (!o.window && offscreen.empty() && video.empty() && sheet.empty()) return bad("--window/--offscreen", "give an output: a window or a folder");
  }

  install_stop_signals();
  return offline ? run_offline(o) : run_live(o);
}
