// The room renderer (room_view.h): the room's channels into one AvatarScene.
#include "avateer/room/room_view.h"

#include <map>
#include <mutex>
#include <set>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/net/assets.h"
#include "avateer/net/client.h"
#include "avateer/net/presence.h"
#include "avateer/net/stream_stats.h"

namespace fs = std::filesystem;

namespace avateer::room {
namespace {

constexpr auto kFetchTimeout = std::chrono::seconds(10);
constexpr double kMaxPlausibleLatencyMs = 60'000;
constexpr double kStatsPeriodSeconds = 0.5;

// What the delivery threads hand to step().
struct Inbox {
  net::LatestWins<schema::SkeletonFrame> bodies;
  net::LatestWins<schema::FaceFrame> faces;
  net::LatestWins<schema::TextureFrame> textures;
  std::mutex mu;
  std::vector<std::string> left;                // presence's on_leave, not yet handled
  std::map<std::string, std::int64_t> offsets;  // wall_clock_offset_ns per user (announces)
};

avatar::StreamStatsView view_of(const net::ChannelStatistics& c) {
  avatar::StreamStatsView v;
  v.frames = c.frames;
  v.rate_hz = c.rate_hz;
  // A mean outside [0, kMaxPlausibleLatencyMs]: the capture times are not on a clock this machine
  // can relate to its own (no announced offset, another epoch): the HUD shows "unknown".
  if (c.latency.samples > 0 && c.latency.mean_ms >= 0 && c.latency.mean_ms <= kMaxPlausibleLatencyMs) v.latency_ms = c.latency.mean_ms;
  if (c.frames + c.lost > 0) v.loss_percent = 100.0 * static_cast<double>(c.lost) / static_cast<double>(c.frames + c.lost);
  return v;
}

std::string asset_key(const schema::ChannelAnnounce& a) {
  std::string k = a.avatar_id + "|" + a.template_id + "|";
  for (const auto& i : a.assets) k += i.id + ":" + i.sha256 + ",";
  return k;
}

const schema::AssetInfo* find_kind(const schema::ChannelAnnounce& a, const std::string& kind) {
  for (const auto& i : a.assets) {
    if (i.kind == kind) return &i;
  }
  return nullptr;
}

}  // namespace

struct RoomView::Impl {
  RoomViewOptions o;
  net::Client* client = nullptr;
  Inbox inbox;
  std::shared_ptr<net::StreamStats> stats = std::make_shared<net::StreamStats>();
  std::optional<net::Subscription> bodies, faces, textures;
  std::optional<net::PresenceTracker> presence;
  avatar::AvatarLibrary library;
  avatar::AvatarScene scene;
  std::shared_ptr<const face::FaceTemplate> default_template;
  struct Known {
    double last_seen = 0;
    std::string announce_key;
  };
  std::map<std::string, Known> users;
  std::set<std::string> warned;
  double last_stats = -1e9;

  explicit Impl(const RoomViewOptions& options) : o(options), scene(options.scene) {
    if (o.asset_cache.empty()) o.asset_cache = fs::temp_directory_path() / "avateer-view-assets";
  }

  void say(const std::string& line) const {
    if (o.on_message) o.on_message(line);
  }
  void warn_once(const std::string& key, const std::string& line) {
    if (warned.insert(key).second) say(line);
  }

  // A fetched asset in folder `dir` of the cache, under its id.
  Result<fs::path> cached_asset(const fs::path& dir, const std::string& user, const schema::AssetInfo& info) {
    if (info.id.empty() || info.id == "." || info.id == ".." || info.id.find('/') != std::string::npos) {
      return Error(ErrorKind::kInvalid, "announce of " + user, "assets.id", "\"" + info.id + "\" cannot be a file name");
    }
    const fs::path path = dir / info.id;
    std::error_code ec;
    if (fs::is_regular_file(path, ec) && fs::file_size(path, ec) == info.size) return path;
    auto bytes = net::fetch_asset(*client, o.room, user, info, kFetchTimeout);
    if (!bytes) return bytes.error();
    fs::create_directories(dir, ec);
    if (Status s = schema::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size())); !s)
      return s.error();
    return path;
  }

  std::optional<fs::path> folder_bone_map(const fs::path& avatar) const {
    if (o.bone_map_folder.empty()) return std::nullopt;
    std::error_code ec;
    const fs::path p = o.bone_map_folder / (avatar.stem().string() + ".json");
    return fs::is_regular_file(p, ec) ? std::optional<fs::path>(p) : std::nullopt;
  }

  // The announced avatar (and its bone map), fetched; nullopt when the announce offers none or it
  // cannot be fetched (said).
  std::optional<std::pair<fs::path, std::optional<fs::path>>> announced_avatar(const std::string& user, const schema::ChannelAnnounce& a) {
    const schema::AssetInfo* info = find_kind(a, "avatar");
    if (!info) return std::nullopt;
    const fs::path dir = o.asset_cache / (user + "-" + info->sha256.substr(0, 16));
    auto file = cached_asset(dir, user, *info);
    if (!file) {
      say("user " + user + ": cannot fetch avatar " + info->id + ": " + file.error().message());
      return std::nullopt;
    }
    std::optional<fs::path> map = folder_bone_map(*file);
    if (const schema::AssetInfo* m = find_kind(a, "bone-map")) {
      auto fetched = cached_asset(dir, user, *m);
      if (fetched) {
        map = *fetched;
      } else {
        say("user " + user + ": cannot fetch bone map " + m->id + ": " + fetched.error().message());
      }
    }
    return std::make_pair(*file, map);
  }

  std::shared_ptr<const avatar::Avatar> avatar_for(const std::string& user, const std::optional<schema::ChannelAnnounce>& a) {
    if (a) {
      if (auto file = announced_avatar(user, *a)) {
        auto loaded = library.load(file->first, {.bone_map = file->second});
        if (loaded) return *loaded;
        say("user " + user + ": " + loaded.error().message() + "; using the default avatar");
      }
    }
    if (!o.default_avatar.empty() && o.default_avatar != "capsule") {
      auto loaded = library.load(o.default_avatar, {.bone_map = o.default_bone_map});
      if (loaded) return *loaded;
      say("user " + user + ": " + loaded.error().message() + "; using the capsule man");
    }
    return library.capsule_man();
  }

  std::shared_ptr<const face::FaceTemplate> template_for(const std::string& user, const std::optional<schema::ChannelAnnounce>& a);
  void ensure_user(const std::string& user, const std::optional<schema::ChannelAnnounce>& announce, double now);
  void remove(const std::string& user, const char* why) {
    if (scene.remove_user(user)) say("removed " + user + " (" + why + ")");
    users.erase(user);
  }
  std::optional<schema::ChannelAnnounce> announce_of(const std::string& user) const {
    auto pu = presence->find(user);
    return pu ? std::optional<schema::ChannelAnnounce>(pu->announce) : std::nullopt;
  }
  void take_frames(double now);
  void put_stats(double now);
};

std::shared_ptr<const face::FaceTemplate> RoomView::Impl::template_for(const std::string& user, const std::optional<schema::ChannelAnnounce>& a) {
  if (o.template_override) return o.template_override;
  if (a && !a->template_id.empty() && a->template_id != face::kDefaultTemplateId) {
    // "<id>.glb" (kind "template") and "<id>.manifest.json" ("template-manifest") in one folder:
    // the manifest names its mesh relative to its own folder.
    std::string digest;
    for (const auto& info : a->assets) {
      if (info.kind == "template" || info.kind == "template-manifest") digest += info.sha256.substr(0, 8);
    }
    const fs::path dir = o.asset_cache / (user + "-" + a->template_id + "-" + digest);
    std::optional<fs::path> manifest;
    bool ok = true;
    for (const auto& info : a->assets) {
      if (info.kind != "template" && info.kind != "template-manifest") continue;
      auto p = cached_asset(dir, user, info);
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
  if (!default_template) default_template = std::make_shared<const face::FaceTemplate>(face::generate_default_template());
  return default_template;
}

void RoomView::Impl::ensure_user(const std::string& user, const std::optional<schema::ChannelAnnounce>& announce, double now) {
  Known& known = users[user];
  known.last_seen = now;
  const bool have = scene.has_user(user);
  const std::string key = announce ? asset_key(*announce) : "";
  if (have && (!announce || key == known.announce_key)) return;
  known.announce_key = key;
  std::shared_ptr<const avatar::Avatar> avatar = avatar_for(user, announce);
  if (have) scene.remove_user(user);
  if (Status s = scene.add_user(user, avatar); !s) {
    say("user " + user + ": " + s.error().message());
    return;
  }
  if (Status s = scene.set_face_template(user, template_for(user, announce)); !s) say("user " + user + ": " + s.error().message());
  say(std::string(have ? "updated " : "joined ") + user + " (" + avatar->source + ")");
  for (const std::string& j : avatar->unmapped) say("  " + avatar->source + " has no node for joint " + j);
}

void RoomView::Impl::take_frames(double now) {
  for (auto& [ch, f] : inbox.bodies.take_all()) {
    ensure_user(ch.user, announce_of(ch.user), now);
    (void)scene.set_skeleton(ch.user, f, now);
  }
  for (auto& [ch, f] : inbox.faces.take_all()) {
    ensure_user(ch.user, announce_of(ch.user), now);
    if (Status s = scene.set_face(ch.user, f, now); !s) warn_once(ch.user + "/face", s.error().message());
  }
  for (auto& [ch, f] : inbox.textures.take_all()) {
    ensure_user(ch.user, announce_of(ch.user), now);
    if (Status s = scene.set_texture(ch.user, f); !s) warn_once(ch.user + "/texture", s.error().message());
  }
}

void RoomView::Impl::put_stats(double now) {
  if (now - last_stats < kStatsPeriodSeconds) return;
  last_stats = now;
  std::map<std::string, avatar::UserStats> per_user;
  for (const net::ChannelStatistics& c : stats->snapshot()) {
    if (c.channel.stream == net::Stream::kBody) per_user[c.channel.user].body = view_of(c);
    if (c.channel.stream == net::Stream::kFace) per_user[c.channel.user].face = view_of(c);
  }
  for (const auto& [u, s] : per_user) {
    if (scene.has_user(u)) (void)scene.set_stats(u, s);
  }
}

RoomView::RoomView(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RoomView::RoomView(RoomView&&) noexcept = default;
RoomView& RoomView::operator=(RoomView&&) noexcept = default;
RoomView::~RoomView() = default;

Result<RoomView> RoomView::start(net::Client& client, const RoomViewOptions& options) {
  auto impl = std::make_unique<Impl>(options);
  impl->client = &client;
  Inbox& inbox = impl->inbox;
  net::SubscribeOptions so;
  so.channel_stats = impl->stats;
  so.capture_clock_offset = [&inbox](const net::Channel& ch) {
    std::lock_guard<std::mutex> lock(inbox.mu);
    auto it = inbox.offsets.find(ch.user);
    return it != inbox.offsets.end() ? it->second : net::wall_clock_offset_ns();
  };
  const net::ChannelFilter filter{options.room, options.users};
  auto bodies = client.subscribe_body(
      filter, [&inbox](const net::Channel& ch, schema::SkeletonFrame f) { inbox.bodies.put(ch, std::move(f)); }, so);
  if (!bodies) return bodies.error();
  auto faces = client.subscribe_face(
      filter, [&inbox](const net::Channel& ch, schema::FaceFrame f) { inbox.faces.put(ch, std::move(f)); }, so);
  if (!faces) return faces.error();
  auto textures =
      client.subscribe_texture(filter, [&inbox](const net::Channel& ch, schema::TextureFrame f) { inbox.textures.put(ch, std::move(f)); });
  if (!textures) return textures.error();
  net::PresenceOptions po;
  po.on_leave = [&inbox](const schema::ChannelAnnounce& last) {
    std::lock_guard<std::mutex> lock(inbox.mu);
    inbox.left.push_back(last.user);
  };
  auto presence = net::PresenceTracker::start(client, filter, po);
  if (!presence) return presence.error();
  impl->bodies.emplace(std::move(bodies).value());
  impl->faces.emplace(std::move(faces).value());
  impl->textures.emplace(std::move(textures).value());
  impl->presence.emplace(std::move(presence).value());
  return RoomView(std::move(impl));
}

void RoomView::step(double now) {
  Impl& s = *impl_;
  std::vector<std::string> left;
  {
    std::lock_guard<std::mutex> lock(s.inbox.mu);
    left.swap(s.inbox.left);
  }
  for (const std::string& u : left) s.remove(u, "left");     // 1
  for (const net::PresenceUser& pu : s.presence->users()) {  // 2
    {
      std::lock_guard<std::mutex> lock(s.inbox.mu);
      s.inbox.offsets[pu.announce.user] = pu.announce.wall_clock_offset_ns;
    }
    s.ensure_user(pu.announce.user, pu.announce, now);
  }
  s.take_frames(now);                                  // 3
  for (const std::string& u : s.scene.user_names()) {  // 4
    const bool present = s.presence->find(u).has_value();
    if (present) s.users[u].last_seen = now;
    if (!present && now - s.users[u].last_seen > s.o.user_timeout_s) s.remove(u, "timed out");
  }
  s.put_stats(now);     // 5
  s.scene.update(now);  // 6
}

avatar::AvatarScene& RoomView::scene() { return impl_->scene; }
const avatar::AvatarScene& RoomView::scene() const { return impl_->scene; }

}  // namespace avateer::room
