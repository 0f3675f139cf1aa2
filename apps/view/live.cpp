// avateer-view live: every user of a room (or the chosen users) on one scene, through the room
// renderer (room/room_view.h: users joining and leaving, assets fetched and cached, templates
// chosen from announces, timeouts); this file parses nothing and draws: the frame pacing, the HUD
// and the output.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "avateer/net/client.h"
#include "avateer/net/shared_server.h"
#include "avateer/room/room_view.h"
#include "common/template_arg.h"
#include "view/view.h"

namespace fs = std::filesystem;

namespace avateer::apps::view {
namespace {

double now_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// The room renderer's options from the command line's.
Result<room::RoomViewOptions> room_options(const ViewOptions& o) {
  room::RoomViewOptions r;
  r.room = o.room;
  r.users = o.users;
  r.user_timeout_s = o.user_timeout;
  r.asset_cache = o.asset_cache;
  if (!o.template_arg.empty()) {
    auto t = load_template_arg(o.template_arg);
    if (!t) return t.error();
    r.template_override = std::make_shared<const face::FaceTemplate>(std::move(t).value());
  }
  r.default_avatar = o.avatar;
  if (r.default_avatar.empty()) r.default_avatar = default_avatar_file().value_or("capsule");
  if (r.default_avatar != "capsule") r.default_bone_map = bone_map_for(r.default_avatar, o.bone_map);
  r.bone_map_folder = bone_map_folder();
  r.scene.gpu_skinning = !o.cpu_skinning;
  if (!o.quiet) r.on_message = [](const std::string& line) { std::cerr << "avateer-view: " << line << "\n"; };
  return r;
}

}  // namespace

int run_live(const ViewOptions& o) {
  // The connection: --nats, or the shared local server of this machine.
  std::optional<net::SharedServer> shared;
  std::string url = o.nats_url;
  if (url.empty()) {
    auto joined = net::SharedServer::join();
    if (!joined) return fail(joined.error());
    url = joined->url();
    shared.emplace(std::move(joined).value());
  }
  auto client = net::Client::connect(url, {.name = "avateer-view"});
  if (!client) return fail(client.error());
  auto options = room_options(o);
  if (!options) return fail(options.error());
  auto view = room::RoomView::start(*client, *options);
  if (!view) return fail(view.error());
  auto output = FrameOutput::open(o);
  if (!output) return fail(output.error());
  if (o.frames > 0) output->set_planned_frames(o.frames);
  render::Device& device = output->device();
  avatar::Hud hud;
  if (!o.quiet) {
    std::cerr << "avateer-view: room " << o.room << (o.users.empty() ? std::string(" (everyone)") : " (chosen users)") << " via "
              << client->connected_url() << " on " << device.description() << "\n";
  }

  const double start = now_seconds();
  const double period = 1.0 / std::max(o.fps, 1.0);
  double next = start;
  long long frame = 0;
  while (!stop_requested().load() && !output->window_closed()) {
    if (o.frames > 0 && frame >= o.frames) break;
    const double now = now_seconds();
    if (o.seconds > 0 && now - start >= o.seconds) break;
    if (now < next) {
      std::this_thread::sleep_for(std::chrono::duration<double>(std::min(next - now, 0.05)));
      if (o.window) device.poll_events();
      continue;
    }
    next = std::max(next + period, now - period);
    view->step(now - start);
    avatar::AvatarScene& scene = view->scene();
    std::vector<std::string> lines;
    if (o.hud) {
      lines = avatar::hud_lines(scene.hud_entries(now - start));
      if (lines.empty()) lines.push_back("room " + o.room + ": waiting for users");
    }
    const int hud_height = lines.empty() ? 0 : avatar::hud_image_size(lines, o.width).height;
    const avatar::SceneCamera camera = framed_camera(scene.bounds(), output->aspect(), hud_height, device.framebuffer_size().height, scene.options());
    if (Status s = scene.draw(device, camera); !s) return fail(s.error());
    if (Status s = hud.draw(device, lines); !s) return fail(s.error());
    if (Status s = output->finish_frame(frame); !s) return fail(s.error());
    ++frame;
  }
  const double seconds = now_seconds() - start;
  auto written = output->close();
  if (!written) return fail(written.error());
  std::printf("frames %lld  written %lld  fps %.1f  users %zu\n", frame, *written, seconds > 0 ? frame / seconds : 0.0, view->scene().user_count());
  return 0;
}

}  // namespace avateer::apps::view
