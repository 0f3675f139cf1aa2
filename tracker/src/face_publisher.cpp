// FacePublisher (face_publisher.h): FaceFrames, TextureFrames, the announce and its template assets,
// and the recording.
#include "avateer/tracker/face_publisher.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/recording.h"
#include "avateer/net/assets.h"
#include "avateer/net/channel.h"
#include "avateer/net/client.h"
#include "avateer/net/presence.h"
#include "avateer/net/recording.h"
#include "avateer/net/stream_stats.h"

namespace fs = std::filesystem;

namespace avateer::tracker {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "face publisher", field, what); }

// The template as the bytes of its GLB and manifest (save_template into a private folder).
Result<std::pair<std::vector<std::uint8_t>, std::vector<std::uint8_t>>> template_bytes(const face::FaceTemplate& t) {
  std::error_code ec;
  const fs::path dir = fs::temp_directory_path(ec) / ("avateer-track-" + std::to_string(::getpid()) + "-" +
                                                      std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  if (!fs::create_directories(dir, ec)) return Error(ErrorKind::kIo, dir.string(), "", "cannot create a folder for the template asset");
  const fs::path glb = dir / "template.glb";
  Status saved = face::save_template(t, glb);
  auto mesh = saved ? schema::read_file(glb, std::size_t{256} << 20) : Result<std::string>(saved.error());
  auto manifest = saved ? schema::read_file(dir / "template.manifest.json", std::size_t{16} << 20) : Result<std::string>(saved.error());
  fs::remove_all(dir, ec);
  if (!mesh) return mesh.error();
  if (!manifest) return manifest.error();
  return std::make_pair(std::vector<std::uint8_t>(mesh->begin(), mesh->end()), std::vector<std::uint8_t>(manifest->begin(), manifest->end()));
}

}  // namespace

schema::FaceFrame to_face_frame(const TrackedFace& f, const std::string& user, const std::string& template_id, std::uint64_t sequence) {
  schema::FaceFrame out;
  out.user = user;
  out.sequence = sequence;
  out.capture_time_ns = f.capture_time_ns;
  out.image_width = f.width;
  out.image_height = f.height;
  out.template_id = template_id;
  if (f.found) {
    out.landmarks = f.landmarks;
    out.head_pose = f.head_pose;
    out.weights = f.weights;
    out.fit_quality = static_cast<float>(std::clamp(f.quality, 0.0, 1.0));
  } else {
    out.landmarks.resize(0, 2);
    out.fit_quality = 0.0f;
  }
  return out;
}

Result<std::vector<std::uint8_t>> encode_jpeg(const cv::Mat& bgr, int quality, int max_side) {
  if (bgr.empty()) return invalid("image", "empty");
  cv::Mat small = bgr;
  const int side = std::max(bgr.cols, bgr.rows);
  if (max_side > 0 && side > max_side) {
    const double s = static_cast<double>(max_side) / side;
    cv::resize(bgr, small, cv::Size(std::max(1, static_cast<int>(bgr.cols * s + 0.5)), std::max(1, static_cast<int>(bgr.rows * s + 0.5))), 0, 0,
               cv::INTER_AREA);
  }
  std::vector<std::uint8_t> jpeg;
  try {
    if (!cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality})) return invalid("image", "JPEG encoding failed");
  } catch (const cv::Exception& e) {
    return invalid("image", std::string("JPEG encoding failed: ") + e.what());
  }
  return jpeg;
}

struct FacePublisher::Impl {
  net::Client* client = nullptr;
  PublisherOptions options;
  std::string template_id;
  std::string face_subject, texture_subject;
  std::optional<net::AssetServer> assets;
  std::optional<net::Announcer> announcer;
  std::optional<schema::RecordingWriter> recording;
  std::int64_t start_ns = 0;
  std::uint64_t sequence = 0;
  std::optional<std::int64_t> next_texture_ns;  // capture time the next texture is due
  PublisherStats stats;

  // Records, then publishes. A recording's error is returned (the run cannot keep its promise);
  // a publish the connection refuses is counted, not returned (a live stream goes on).
  Status send(const std::string& subject, const std::vector<std::uint8_t>& bytes) {
    if (recording) {
      if (Status s = recording->append(subject, std::max<std::int64_t>(0, net::monotonic_ns() - start_ns), bytes); !s) return s;
      ++stats.recorded;
    }
    stats.bytes += bytes.size();
    if (client && !client->publish(subject, bytes)) ++stats.publish_failed;
    return Ok{};
  }
};

FacePublisher::FacePublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FacePublisher::FacePublisher(FacePublisher&&) noexcept = default;
FacePublisher& FacePublisher::operator=(FacePublisher&&) noexcept = default;
FacePublisher::~FacePublisher() = default;

Result<FacePublisher> FacePublisher::start(net::Client* client, const face::FaceTemplate& t, const PublisherOptions& options) {
  if (!(options.texture_hz >= 0) || !std::isfinite(options.texture_hz)) return invalid("texture_hz", "expected a finite value >= 0");
  if (options.jpeg_quality < 1 || options.jpeg_quality > 100) return invalid("jpeg_quality", "expected 1..100");
  if (options.texture_max_side < 16) return invalid("texture_max_side", "expected >= 16");
  auto impl = std::make_unique<Impl>();
  impl->client = client;
  impl->options = options;
  impl->template_id = t.manifest.id;
  auto face = net::channel_subject(options.room, options.user, net::Stream::kFace);
  if (!face) return face.error();
  auto texture = net::channel_subject(options.room, options.user, net::Stream::kTexture);
  if (!texture) return texture.error();
  impl->face_subject = *face;
  impl->texture_subject = *texture;
  impl->start_ns = net::monotonic_ns();
  schema::ChannelAnnounce a;
  a.user = options.user;
  a.room = options.room;
  a.streams = {schema::StreamKind::kFace};
  if (options.texture_hz > 0) a.streams.push_back(schema::StreamKind::kTexture);
  a.template_id = t.manifest.id;
  a.wall_clock_offset_ns = net::wall_clock_offset_ns();
  // The template as two assets: served with a client, carried in the recording.
  std::vector<net::OwnAsset> assets;
  if (options.announce && (client || options.record)) {
    auto bytes = template_bytes(t);
    if (!bytes) return bytes.error();
    const auto add = [&](std::string id, std::string kind, std::vector<std::uint8_t> b) {
      schema::AssetInfo info{std::move(id), std::move(kind), schema::sha256_hex(std::span<const std::uint8_t>(b)), b.size()};
      a.assets.push_back(info);
      assets.push_back({std::move(info), std::move(b)});
    };
    add(t.manifest.id + ".glb", "template", std::move(bytes->first));
    add(t.manifest.id + ".manifest.json", "template-manifest", std::move(bytes->second));
  }
  if (options.record) {  // the announce first (a replay announces too), then the assets' chunks
    auto r = net::start_own_recording(*options.record, a, impl->start_ns, assets);
    if (!r) return r.error();
    impl->recording.emplace(std::move(r->writer));
    impl->stats.recorded += r->records;
  }
  if (client && options.announce) {
    auto server = net::AssetServer::start(*client, options.room, options.user);
    if (!server) return server.error();
    for (net::OwnAsset& asset : assets) {
      if (auto added = server->add(asset.info.id, asset.info.kind, std::move(asset.bytes)); !added) return added.error();
    }
    impl->assets.emplace(std::move(server).value());
    auto announcer = net::Announcer::start(*client, a);
    if (!announcer) return announcer.error();
    impl->announcer.emplace(std::move(announcer).value());
  }
  return FacePublisher(std::move(impl));
}

Status FacePublisher::publish(const TrackedFace& face, const cv::Mat& image) {
  Impl& s = *impl_;
  schema::FaceFrame out = to_face_frame(face, s.options.user, s.template_id, s.sequence);
  if (s.options.media_times) {
    out.media_time_ns = face.capture_time_ns;
    out.capture_time_ns = s.start_ns + face.capture_time_ns;
  }
  auto bytes = schema::encode_face_frame(out, s.options.encode);
  if (!bytes) return bytes.error();
  const std::uint64_t sequence = s.sequence++;  // used only once the frame is encoded: no gap
  if (Status sent = s.send(s.face_subject, *bytes); !sent) return sent;
  ++s.stats.face_frames;
  if (s.options.texture_hz > 0) {
    // A schedule on capture time (due every period; re-anchored when a period or more behind, or
    // when time runs backwards), so the rate is the one asked for, not one period plus a frame.
    const auto period_ns = static_cast<std::int64_t>(1e9 / s.options.texture_hz);
    const std::int64_t t = face.capture_time_ns;
    if (!s.next_texture_ns || t >= *s.next_texture_ns || t < *s.next_texture_ns - 2 * period_ns) {
      s.next_texture_ns =
          (s.next_texture_ns && t >= *s.next_texture_ns && t - *s.next_texture_ns < period_ns) ? *s.next_texture_ns + period_ns : t + period_ns;
      auto jpeg = encode_jpeg(image, s.options.jpeg_quality, s.options.texture_max_side);
      if (!jpeg) return jpeg.error();
      auto tf = schema::encode_texture_frame({s.options.user, sequence, std::move(jpeg).value()});
      if (!tf) return tf.error();
      if (Status sent = s.send(s.texture_subject, *tf); !sent) return sent;
      ++s.stats.texture_frames;
    }
  }
  return Ok{};
}

Result<PublisherStats> FacePublisher::finish() {
  Impl& s = *impl_;
  if (s.client) (void)s.client->flush(std::chrono::milliseconds(2000));
  if (s.recording) {
    Status done = s.recording->finish();
    s.recording.reset();
    if (!done) return done.error();
  }
  return s.stats;
}

const PublisherStats& FacePublisher::stats() const { return impl_->stats; }
std::int64_t FacePublisher::start_ns() const { return impl_->start_ns; }

}  // namespace avateer::tracker
