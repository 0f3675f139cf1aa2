// ChannelAnnounce <-> channel_announce.fbs, and message identification.
#include "avateer/data_schema/files.h"
#include "channel_announce_generated.h"
#include "face_frame_generated.h"
#include "skeleton_frame_generated.h"
#include "texture_frame_generated.h"
#include "wire_common.h"

namespace avateer::schema {
namespace {

using namespace detail;

constexpr std::size_t kMaxAssets = 256;
constexpr std::size_t kMaxStreams = 8;

Status check_announce(const ChannelAnnounce& a, const std::string& source) {
  if (Status s = check_user(a.user); !s) return s.error().with_source(source);
  if (Status s = check_user(a.room, "room"); !s) return s.error().with_source(source);
  if (a.streams.size() > kMaxStreams) return Error(ErrorKind::kTooLarge, source, "streams", "more than 8 streams");
  for (std::size_t i = 0; i < a.streams.size(); ++i) {
    if (static_cast<int>(a.streams[i]) > 2)
      return wire_invalid(source, "streams[" + std::to_string(i) + "]", "unknown stream " + std::to_string(static_cast<int>(a.streams[i])));
    for (std::size_t k = 0; k < i; ++k) {
      if (a.streams[k] == a.streams[i]) return wire_invalid(source, "streams[" + std::to_string(i) + "]", "listed twice");
    }
  }
  if (!a.template_id.empty() && !is_valid_id(a.template_id)) return wire_invalid(source, "template_id", "not a valid id");
  if (!a.avatar_id.empty() && !is_valid_id(a.avatar_id)) return wire_invalid(source, "avatar_id", "not a valid id");
  if (a.assets.size() > kMaxAssets) return Error(ErrorKind::kTooLarge, source, "assets", "more than 256 assets");
  for (std::size_t i = 0; i < a.assets.size(); ++i) {
    const AssetInfo& as = a.assets[i];
    const std::string f = "assets[" + std::to_string(i) + "]";
    if (!is_valid_id(as.id)) return wire_invalid(source, f + ".id", "not a valid id");
    if (!is_valid_id(as.kind)) return wire_invalid(source, f + ".kind", "not a valid kind");
    if (!is_sha256_hex(as.sha256)) return wire_invalid(source, f + ".sha256", "expected 64 lowercase hex digits");
    if (as.size > (std::uint64_t{1} << 40)) return wire_invalid(source, f + ".size", "beyond 1 TiB");
  }
  if (a.announce_period_ms == 0 || a.announce_period_ms > 3600000) return wire_invalid(source, "announce_period_ms", "expected 1..3600000");
  return Ok{};
}

std::string str(const flatbuffers::String* s) { return s ? s->str() : std::string(); }

}  // namespace

const char* to_string(StreamKind s) {
  switch (s) {
    case StreamKind::kBody: return "body";
    case StreamKind::kFace: return "face";
    case StreamKind::kTexture: return "texture";
  }
  return "unknown";
}

Result<std::vector<std::uint8_t>> encode_channel_announce(const ChannelAnnounce& a) {
  if (Status s = check_announce(a, ""); !s) return s.error();
  flatbuffers::FlatBufferBuilder fbb(512);
  const auto user = fbb.CreateString(a.user);
  const auto room = fbb.CreateString(a.room);
  std::vector<std::uint8_t> streams;
  for (StreamKind s : a.streams) streams.push_back(static_cast<std::uint8_t>(s));
  const auto sv = fbb.CreateVector(streams);
  const auto tid = a.template_id.empty() ? flatbuffers::Offset<flatbuffers::String>() : fbb.CreateString(a.template_id);
  const auto aid = a.avatar_id.empty() ? flatbuffers::Offset<flatbuffers::String>() : fbb.CreateString(a.avatar_id);
  std::vector<flatbuffers::Offset<wire::Asset>> assets;
  for (const AssetInfo& as : a.assets) {
    assets.push_back(wire::CreateAsset(fbb, fbb.CreateString(as.id), fbb.CreateString(as.kind), fbb.CreateString(as.sha256), as.size));
  }
  const auto av = fbb.CreateVector(assets);
  wire::ChannelAnnounceBuilder b(fbb);
  b.add_schema_version(kWireVersion);
  b.add_user(user);
  b.add_room(room);
  b.add_streams(flatbuffers::Offset<flatbuffers::Vector<wire::Stream>>(sv.o));
  if (!a.template_id.empty()) b.add_template_id(tid);
  if (!a.avatar_id.empty()) b.add_avatar_id(aid);
  b.add_assets(av);
  b.add_wall_clock_offset_ns(a.wall_clock_offset_ns);
  b.add_announce_period_ms(a.announce_period_ms);
  b.add_sequence(a.sequence);
  fbb.Finish(b.Finish(), wire::ChannelAnnounceIdentifier());
  return release(fbb);
}

Result<ChannelAnnounce> decode_channel_announce(std::span<const std::uint8_t> input, const std::string& source) {
  std::vector<std::uint64_t> storage;
  const std::span<const std::uint8_t> bytes = aligned(input, storage);
  auto root = verify_message<wire::ChannelAnnounce>(bytes, source, wire::ChannelAnnounceIdentifier(), "ChannelAnnounce");
  if (!root) return root.error();
  const wire::ChannelAnnounce* m = *root;
  if (Status s = check_version(m->schema_version(), source); !s) return s.error();
  if (Status s = check_user(m->user(), source); !s) return s.error();
  if (Status s = check_user(m->room(), source, "room"); !s) return s.error();
  ChannelAnnounce a;
  a.user = m->user()->str();
  a.room = m->room()->str();
  if (const auto* sv = m->streams()) {
    if (sv->size() > kMaxStreams) return Error(ErrorKind::kTooLarge, source, "streams", "more than 8 streams");
    for (flatbuffers::uoffset_t i = 0; i < sv->size(); ++i) a.streams.push_back(static_cast<StreamKind>(static_cast<std::uint8_t>(sv->Get(i))));
  }
  a.template_id = str(m->template_id());
  a.avatar_id = str(m->avatar_id());
  if (const auto* av = m->assets()) {
    if (av->size() > kMaxAssets) return Error(ErrorKind::kTooLarge, source, "assets", "more than 256 assets");
    for (flatbuffers::uoffset_t i = 0; i < av->size(); ++i) {
      const wire::Asset* as = av->Get(i);
      a.assets.push_back({str(as->id()), str(as->kind()), str(as->sha256()), as->size()});
    }
  }
  a.wall_clock_offset_ns = m->wall_clock_offset_ns();
  a.announce_period_ms = m->announce_period_ms();
  a.sequence = m->sequence();
  if (Status s = check_announce(a, source); !s) return s.error();
  return a;
}

MessageKind identify_message(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 8) return MessageKind::kUnknown;
  if (flatbuffers::BufferHasIdentifier(bytes.data(), wire::SkeletonFrameIdentifier())) return MessageKind::kSkeletonFrame;
  if (flatbuffers::BufferHasIdentifier(bytes.data(), wire::FaceFrameIdentifier())) return MessageKind::kFaceFrame;
  if (flatbuffers::BufferHasIdentifier(bytes.data(), wire::TextureFrameIdentifier())) return MessageKind::kTextureFrame;
  if (flatbuffers::BufferHasIdentifier(bytes.data(), wire::ChannelAnnounceIdentifier())) return MessageKind::kChannelAnnounce;
  return MessageKind::kUnknown;
}

}  // namespace avateer::schema
