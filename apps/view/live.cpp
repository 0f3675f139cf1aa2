// avateer-view live: every user of a room (or the chosen users) on one scene. Subscriptions put
// the newest body, face and texture frame of each user into latest-wins mailboxes (net's
// LatestWins) on libnats's threads; the render loop, at its own pace, takes them, creates an
// avatar per user as it appears (an announce or a first message), fetches the assets the announce
// lists that it lacks, removes users gone (presence's on_leave, or no message and no announce for
// --timeout seconds), and draws.
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/net/assets.h"
#include "avateer/net/client.h"
#include "avateer/net/presence.h"
#include "avateer/net/shared_server.h"
#include "avateer/net/stream_stats.h"
#include "common/template_arg.h"
#include "view/view.h"

namespace fs = std::filesystem;

namespace avateer::apps::view {
namespace {

constexpr auto kFetchTimeout = std::chrono::seconds(10);

// What the delivery threads hand to the render loop.
struct Inbox {
  net::LatestWins<schema::SkeletonFrame> bodies;
  net::LatestWins<schema::FaceFrame> faces;
  net::LatestWins<schema::TextureFrame> textures;
  std::mutex mu;
  std::vector<std::string> left;                // presence's on_leave, not yet handled
  std::map<std::string, std::int64_t> offsets;  // wall_clock_offset_ns per user (announces)
};

constexpr double kMaxPlausibleLatencyMs = 60'000;

double now_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

avatar::StreamStatsView view_of(const net::ChannelStatistics& c) {
  avatar::StreamStatsView v;
  v.frames = c.frames;
  v.rate_hz = c.rate_hz;
  // A mean outside [0, kMaxPlausibleLatencyMs] means the capture times are not on a clock this
  // machine can relate to its own (e.g. a video file's own times, or no announced offset): the HUD
  // shows the latency as unknown rather than a meaningless number.
  if (c.latency.samples > 0 && c.latency.mean_ms >= 0 && c.latency.mean_ms <= kMaxPlausibleLatencyMs) v.latency_ms = c.latency.mean_ms;
  if (c.frames + c.lost > 0) v.loss_percent = 100.0 * static_cast<double>(c.lost) / static_cast<double>(c.frames + c.lost);
  return v;
}

// A fetched asset in folder `dir` of the cache, under its id (reused when a file of the announced
// size is there).
Result<fs::path> cached_asset(net::Client& client, const ViewOptions& o, const fs::path& dir, const std::string& user,
                              const schema::AssetInfo& info) {
  // The id becomes a file name: a hostile announce must not name another folder.
  if (info.id.empty() || info.id == "." || info.id == ".." || info.id.find('/') != std::string::npos) {
    return Error(ErrorKind::kInvalid, "announce of " + user, "assets.id", "\"" + info.id + "\" cannot be a file name");
  }
  const fs::path path = dir / info.id;
  std::error_code ec;
  if (fs::is_regular_file(path, ec) && fs::file_size(path, ec) == info.size) return path;
  auto bytes = net::fetch_asset(client, o.room, user, info, kFetchTimeout);
  if (!bytes) return bytes.error();
  fs::create_directories(dir, ec);
  if (Status s = schema::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size())); !s) {
    return s.error();
  }
  return path;
}

class LiveView {
 public:
  LiveView(const ViewOptions& o, net::Client& client, Inbox& inbox) : o_(o), client_(client), inbox_(inbox), scene_(scene_options(o)) {
    cache_ = o.asset_cache.empty() ? fs::temp_directory_path() / "avateer-view-assets" : o.asset_cache;
  }

  static avatar::SceneOptions scene_options(const ViewOptions& o) {
    avatar::SceneOptions so;
    so.gpu_skinning = !o.cpu_skinning;
    return so;
  }

  Status init() {
    if (!o_.template_arg.empty()) {
      auto t = load_template_arg(o_.template_arg);
      if (!t) return t.error();
      forced_template_ = std::make_shared<const face::FaceTemplate>(std::move(t).value());
    }
    return Ok{};
  }

  // One user's avatar and face template, from its announce when it has one.
  void ensure_user(const std::string& user, const std::optional<schema::ChannelAnnounce>& announce, double now) {
    auto& known = users_[user];
    known.last_seen = now;
    const bool have = scene_.has_user(user);
    const std::string key = announce ? announce->avatar_id + "|" + announce->template_id + "|" + asset_key(*announce) : "";
    if (have && (!announce || key == known.announce_key)) return;
    known.announce_key = key;

    // The avatar: the announce's asset (kind "avatar") when it lists one, else --avatar / the default.
    fs::path avatar_file;
    if (announce) {
      for (const auto& a : announce->assets) {
        if (a.kind != "avatar" && a.id != announce->avatar_id) continue;
        if (a.kind.rfind("template", 0) == 0) continue;
        auto p = cached_asset(client_, o_, cache_ / (user + "-" + a.sha256.substr(0, 16)), user, a);
        if (p) {
          avatar_file = *p;
        } else {
          say("user " + user + ": cannot fetch avatar " + a.id + ": " + p.error().message());
        }
        break;
      }
    }
    auto asset = load_view_avatar(library_, o_, avatar_file);
    if (!asset && !avatar_file.empty()) {
      say("user " + user + ": " + asset.error().message() + "; using the default avatar");
      asset = load_view_avatar(library_, o_);
    }
    if (!asset) {
      say("user " + user + ": " + asset.error().message() + "; using the capsule man");
      asset = library_.capsule_man();
    }
    if (have) scene_.remove_user(user);
    if (Status s = scene_.add_user(user, *asset); !s) {
      say("user " + user + ": " + s.error().message());
      return;
    }
    if (Status s = scene_.set_face_template(user, face_template_for(user, announce)); !s) {
      say("user " + user + ": " + s.error().message());
    }
    say(std::string(have ? "updated " : "joined ") + user + " (" + (*asset)->source + ")");
    for (const std::string& j : (*asset)->unmapped) say("  " + (*asset)->source + " has no node for joint " + j);
  }

  std::shared_ptr<const face::FaceTemplate> face_template_for(const std::string& user, const std::optional<schema::ChannelAnnounce>& a) {
    if (forced_template_) return forced_template_;
    if (a && !a->template_id.empty() && a->template_id != face::kDefaultTemplateId) {
      // The capturer's template: "<id>.glb" (kind "template") and "<id>.manifest.json" ("template-manifest").
      // Both files in one folder: the manifest names its mesh relative to its own folder.
      std::string digest;
      for (const auto& info : a->assets) {
        if (info.kind == "template" || info.kind == "template-manifest") digest += info.sha256.substr(0, 8);
      }
      const fs::path dir = cache_ / (user + "-" + a->template_id + "-" + digest);
      std::optional<fs::path> manifest;
      bool ok = true;
      for (const auto& info : a->assets) {
        if (info.kind != "template" && info.kind != "template-manifest") continue;
        auto p = cached_asset(client_, o_, dir, user, info);
        if (!p) {
          say("user " + user + ": cannot fetch " + info.id + ": " + p.error().message());
          ok = false;
          break;
        }
        if (info.kind == "template-manifest") manifest = *p;
      }
      if (ok && manifest) {
        auto t = face::load_template(*manifest);
        if (t) {
          say("user " + user + ": face template " + a->template_id + " from its announce (" + std::to_string(t->vertex_count()) + " vertices)");
          return std::make_shared<const face::FaceTemplate>(std::move(t).value());
        }
        say("user " + user + ": " + t.error().message() + "; using the default template");
      }
    }
    if (!default_template_) default_template_ = std::make_shared<const face::FaceTemplate>(face::generate_default_template());
    return default_template_;
  }

  void step(net::PresenceTracker* presence, net::StreamStats& stats, double now) {
    // Leavers first.
    std::vector<std::string> left;
    {
      std::lock_guard<std::mutex> lock(inbox_.mu);
      left.swap(inbox_.left);
    }
    for (const std::string& u : left) remove(u, "left");
    // Announces: new users, changed assets.
    if (presence) {
      for (const net::PresenceUser& pu : presence->users()) {
        {
          std::lock_guard<std::mutex> lock(inbox_.mu);
          inbox_.offsets[pu.announce.user] = pu.announce.wall_clock_offset_ns;
        }
        ensure_user(pu.announce.user, pu.announce, now);
      }
    }
    auto announce_of = [&](const std::string& user) -> std::optional<schema::ChannelAnnounce> {
      if (!presence) return std::nullopt;
      auto pu = presence->find(user);
      if (!pu) return std::nullopt;
      return pu->announce;
    };
    for (auto& [ch, f] : inbox_.bodies.take_all()) {
      ensure_user(ch.user, announce_of(ch.user), now);
      (void)scene_.set_skeleton(ch.user, f, now);
    }
    for (auto& [ch, f] : inbox_.faces.take_all()) {
      ensure_user(ch.user, announce_of(ch.user), now);
      if (Status s = scene_.set_face(ch.user, f, now); !s) warn_once(ch.user + "/face", s.error().message());
    }
    for (auto& [ch, f] : inbox_.textures.take_all()) {
      ensure_user(ch.user, announce_of(ch.user), now);
      if (Status s = scene_.set_texture(ch.user, f); !s) warn_once(ch.user + "/texture", s.error().message());
    }
    // Timeouts: no message for --timeout seconds and no announce.
    for (const std::string& u : scene_.user_names()) {
      const bool present = presence && presence->find(u).has_value();
      if (present) users_[u].last_seen = now;
      if (!present && now - users_[u].last_seen > o_.user_timeout) remove(u, "timed out");
    }
    // net's channel statistics (latency with the announce's clock offset) replace the scene's own.
    if (now - last_stats_ >= 0.5) {
      last_stats_ = now;
      std::map<std::string, avatar::UserStats> per_user;
      for (const net::ChannelStatistics& c : stats.snapshot()) {
        if (c.channel.stream == net::Stream::kBody) per_user[c.channel.user].body = view_of(c);
        if (c.channel.stream == net::Stream::kFace) per_user[c.channel.user].face = view_of(c);
      }
      for (const auto& [u, s] : per_user) {
        if (scene_.has_user(u)) (void)scene_.set_stats(u, s);
      }
    }
    scene_.update(now);
  }

  void remove(const std::string& user, const char* why) {
    if (scene_.remove_user(user)) say("removed " + user + " (" + why + ")");
    users_.erase(user);
  }

  avatar::AvatarScene& scene() { return scene_; }

 private:
  struct Known {
    double last_seen = 0;
    std::string announce_key;
  };

  static std::string asset_key(const schema::ChannelAnnounce& a) {
    std::string k;
    for (const auto& i : a.assets) k += i.id + ":" + i.sha256 + ",";
    return k;
  }
  void say(const std::string& line) {
    if (!o_.quiet) std::cerr << "avateer-view: " << line << "\n";
  }
  void warn_once(const std::string& key, const std::string& line) {
    if (warned_.insert(key).second) say(line);
  }

  const ViewOptions& o_;
  net::Client& client_;
  Inbox& inbox_;
  avatar::AvatarLibrary library_;
  avatar::AvatarScene scene_;
  fs::path cache_;
  std::shared_ptr<const face::FaceTemplate> forced_template_, default_template_;
  std::map<std::string, Known> users_;
  std::set<std::string> warned_;
  double last_stats_ = 0;
};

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

  Inbox inbox;
  auto stats = std::make_shared<net::StreamStats>();
  net::SubscribeOptions so;
  so.channel_stats = stats;
  so.capture_clock_offset = [&inbox](const net::Channel& ch) {
    std::lock_guard<std::mutex> lock(inbox.mu);
    auto it = inbox.offsets.find(ch.user);
    return it != inbox.offsets.end() ? it->second : net::wall_clock_offset_ns();
  };
  const net::ChannelFilter filter{o.room, o.users};
  auto bodies = client->subscribe_body(
      filter, [&](const net::Channel& ch, schema::SkeletonFrame f) { inbox.bodies.put(ch, std::move(f)); }, so);
  if (!bodies) return fail(bodies.error());
  auto faces = client->subscribe_face(
      filter, [&](const net::Channel& ch, schema::FaceFrame f) { inbox.faces.put(ch, std::move(f)); }, so);
  if (!faces) return fail(faces.error());
  auto textures = client->subscribe_texture(filter, [&](const net::Channel& ch, schema::TextureFrame f) { inbox.textures.put(ch, std::move(f)); });
  if (!textures) return fail(textures.error());
  net::PresenceOptions po;
  po.on_leave = [&inbox](const schema::ChannelAnnounce& last) {
    std::lock_guard<std::mutex> lock(inbox.mu);
    inbox.left.push_back(last.user);
  };
  auto presence = net::PresenceTracker::start(*client, filter, po);
  if (!presence) return fail(presence.error());

  LiveView view(o, *client, inbox);
  if (Status s = view.init(); !s) return fail(s.error());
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
    view.step(&*presence, *stats, now - start);
    avatar::AvatarScene& scene = view.scene();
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
  std::printf("frames %lld  written %lld  fps %.1f  users %zu\n", frame, *written, seconds > 0 ? frame / seconds : 0.0, view.scene().user_count());
  return 0;
}

}  // namespace avateer::apps::view
