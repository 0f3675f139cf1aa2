// BodyPublisher (body_publisher.h): SkeletonFrames, the announce and its avatar assets, and the
// recording.
#include "avateer/room/body_publisher.h"

#include <algorithm>
#include <chrono>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/recording.h"
#include "avateer/net/assets.h"
#include "avateer/net/channel.h"
#include "avateer/net/client.h"
#include "avateer/net/presence.h"
#include "avateer/net/recording.h"
#include "avateer/net/stream_stats.h"

namespace fs = std::filesystem;

namespace avateer::room {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "body publisher", field, what); }

Result<std::vector<std::uint8_t>> file_bytes(const fs::path& path) {
  auto bytes = schema::read_file(path, net::kMaxAssetBytes);
  if (!bytes) return bytes.error();
  return std::vector<std::uint8_t>(bytes->begin(), bytes->end());
}

}  // namespace

struct BodyPublisher::Impl {
  net::Client* client = nullptr;
  BodyPublisherOptions options;
  std::string subject;
  schema::ChannelAnnounce announce;
  std::optional<net::AssetServer> assets;
  std::optional<net::Announcer> announcer;
  std::optional<schema::RecordingWriter> recording;
  std::int64_t start_ns = 0;
  std::uint64_t sequence = 0;
  BodyPublisherStats stats;
};

BodyPublisher::BodyPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BodyPublisher::BodyPublisher(BodyPublisher&&) noexcept = default;
BodyPublisher& BodyPublisher::operator=(BodyPublisher&&) noexcept = default;
BodyPublisher::~BodyPublisher() = default;

Result<BodyPublisher> BodyPublisher::start(net::Client* client, const BodyPublisherOptions& options) {
  if (options.bone_map && !options.avatar) return invalid("bone_map", "a bone map is offered with its avatar: set avatar too");
  auto impl = std::make_unique<Impl>();
  impl->client = client;
  impl->options = options;
  auto subject = net::channel_subject(options.room, options.user, net::Stream::kBody);
  if (!subject) return subject.error();
  impl->subject = *subject;
  impl->start_ns = net::monotonic_ns();
  schema::ChannelAnnounce& a = impl->announce;
  a.user = options.user;
  a.room = options.room;
  a.streams = {schema::StreamKind::kBody};
  a.wall_clock_offset_ns = net::wall_clock_offset_ns();
  // The avatar and its bone map: read (a wrong path fails at once), listed in the announce,
  // carried in the recording and served with a client.
  std::vector<net::OwnAsset> assets;
  if (options.announce && options.avatar) {
    auto add = [&](const fs::path& file, std::string id, std::string kind) -> Status {
      auto bytes = file_bytes(file);
      if (!bytes) return bytes.error();
      schema::AssetInfo info{std::move(id), std::move(kind), schema::sha256_hex(std::span<const std::uint8_t>(*bytes)), bytes->size()};
      a.assets.push_back(info);
      assets.push_back({std::move(info), std::move(bytes).value()});
      return Ok{};
    };
    if (Status s = add(*options.avatar, options.avatar->filename().string(), "avatar"); !s) return s.error();
    a.avatar_id = options.avatar->filename().string();
    if (options.bone_map) {
      if (Status s = add(*options.bone_map, options.avatar->stem().string() + ".bone-map.json", "bone-map"); !s) return s.error();
    }
  }
  if (options.record) {
    auto r = net::start_own_recording(*options.record, a, impl->start_ns, assets);
    if (!r) return r.error();
    impl->recording.emplace(std::move(r->writer));
    impl->stats.recorded += r->records;
  }
  if (client && options.announce) {
    auto server = net::AssetServer::start(*client, options.room, options.user);
    if (!server) return server.error();
    for (net::OwnAsset& asset : assets) {
      if (auto added = server->add(asset.info.id, asset.info.kind, std::move(asset.bytes)); !added) return added.error().with_source(asset.info.id);
    }
    impl->assets.emplace(std::move(server).value());
    auto announcer = net::Announcer::start(*client, a);
    if (!announcer) return announcer.error();
    impl->announcer.emplace(std::move(announcer).value());
  }
  return BodyPublisher(std::move(impl));
}

Status BodyPublisher::publish(schema::SkeletonFrame frame, std::int64_t media_ns) {
  Impl& s = *impl_;
  frame.user = s.options.user;
  frame.sequence = s.sequence;
  frame.capture_time_ns = s.start_ns + media_ns;  // this machine's monotonic clock
  frame.media_time_ns = s.options.live ? std::nullopt : std::optional<std::int64_t>(media_ns);
  auto bytes = schema::encode_skeleton_frame(frame);
  if (!bytes) return bytes.error().with_source(s.subject + ", frame " + std::to_string(s.sequence));
  ++s.sequence;  // used only once the frame is encoded: no gap
  if (s.recording) {
    const std::int64_t offset = s.client ? std::max<std::int64_t>(0, net::monotonic_ns() - s.start_ns) : media_ns;
    if (Status ok = s.recording->append(s.subject, offset, *bytes); !ok) return ok;
    ++s.stats.recorded;
  }
  s.stats.bytes += bytes->size();
  if (s.client && !s.client->publish(s.subject, *bytes)) ++s.stats.publish_failed;
  ++s.stats.frames;
  return Ok{};
}

Result<BodyPublisherStats> BodyPublisher::finish() {
  Impl& s = *impl_;
  if (s.client) (void)s.client->flush(std::chrono::milliseconds(2000));
  if (s.recording) {
    Status done = s.recording->finish();
    s.recording.reset();
    if (!done) return done.error();
  }
  return s.stats;
}

const BodyPublisherStats& BodyPublisher::stats() const { return impl_->stats; }
std::int64_t BodyPublisher::start_ns() const { return impl_->start_ns; }
const schema::ChannelAnnounce& BodyPublisher::announce() const { return impl_->announce; }
const std::string& BodyPublisher::subject() const { return impl_->subject; }

}  // namespace avateer::room
