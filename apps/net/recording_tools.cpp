// avateer-net dump and merge (recording_tools.h).
#include "recording_tools.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <optional>
#include <tuple>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/assets.h"
#include "avateer/net/channel.h"

namespace avateer::apps {
namespace {

using Json = nlohmann::ordered_json;

Json vec(const auto& v) {
  Json a = Json::array();
  for (int i = 0; i < static_cast<int>(v.size()); ++i) a.push_back(static_cast<double>(v[i]));
  return a;
}

Json optional_id(const std::string& s) { return s.empty() ? Json(nullptr) : Json(s); }

Json skeleton_json(const schema::SkeletonFrame& f) {
  Json joints = Json::array();
  for (const schema::JointSample& j : f.joints) {
    Json orientation = nullptr;
    if (j.orientation) orientation = vec(Eigen::Map<const Eigen::Matrix<float, 9, 1>>(j.orientation->data()));  // column-major, as on the wire
    joints.push_back({{"position", vec(j.position)}, {"orientation", orientation}, {"confidence", static_cast<double>(j.confidence)}});
  }
  return {{"user", f.user},
          {"sequence", f.sequence},
          {"capture_time_ns", f.capture_time_ns},
          {"media_time_ns", f.media_time_ns ? Json(*f.media_time_ns) : Json(nullptr)},
          {"joints", joints}};
}

Json face_json(const schema::FaceFrame& f) {
  Json landmarks = Json::array();
  for (Eigen::Index i = 0; i < f.landmarks.rows(); ++i) landmarks.push_back({f.landmarks(i, 0), f.landmarks(i, 1)});
  Json visible = nullptr;
  if (!f.visible.empty()) {
    visible = Json::array();
    for (bool v : f.visible) visible.push_back(v);
  }
  Json head_pose = nullptr;
  if (f.head_pose) {
    const Eigen::Quaternionf& q = f.head_pose->rotation;
    head_pose = {{"rotation", {static_cast<double>(q.w()), static_cast<double>(q.x()), static_cast<double>(q.y()), static_cast<double>(q.z())}},
                 {"translation", vec(f.head_pose->translation)}};
  }
  Json weights = Json::array();
  for (const schema::NamedWeight& w : f.weights) weights.push_back({w.name, static_cast<double>(w.value)});
  return {{"user", f.user},
          {"sequence", f.sequence},
          {"capture_time_ns", f.capture_time_ns},
          {"media_time_ns", f.media_time_ns ? Json(*f.media_time_ns) : Json(nullptr)},
          {"image_width", f.image_width},
          {"image_height", f.image_height},
          {"template_id", f.template_id},
          {"landmarks", landmarks},
          {"visible", visible},
          {"head_pose", head_pose},
          {"weights", weights},
          {"fit_quality", f.fit_quality ? Json(static_cast<double>(*f.fit_quality)) : Json(nullptr)}};
}

Json texture_json(const schema::TextureFrame& f) {
  return {{"user", f.user}, {"face_sequence", f.face_sequence}, {"jpeg_bytes", f.jpeg.size()}, {"jpeg_sha256", schema::sha256_hex(f.jpeg)}};
}

Json announce_json(const schema::ChannelAnnounce& a) {
  Json streams = Json::array(), assets = Json::array();
  for (schema::StreamKind s : a.streams) streams.push_back(schema::to_string(s));
  for (const schema::AssetInfo& x : a.assets) assets.push_back({{"id", x.id}, {"kind", x.kind}, {"sha256", x.sha256}, {"size", x.size}});
  return {{"user", a.user},
          {"room", a.room},
          {"streams", streams},
          {"template_id", optional_id(a.template_id)},
          {"avatar_id", optional_id(a.avatar_id)},
          {"assets", assets},
          {"wall_clock_offset_ns", a.wall_clock_offset_ns},
          {"announce_period_ms", a.announce_period_ms},
          {"sequence", a.sequence}};
}

// Adds the decoded fields (or "error") of a FlatBuffers message to `out`.
template <class T>
void decoded(Json& out, const Result<T>& r, Json (*to_json)(const T&)) {
  if (!r) {
    out["error"] = r.error().message();
    return;
  }
  const Json fields = to_json(*r);
  for (const auto& [k, v] : fields.items()) out[k] = v;
}

bool is_reply(std::span<const std::uint8_t> p) { return p.size() >= 4 && p[0] == 'A' && p[1] == 'V' && p[2] == 'R' && p[3] == '1'; }

using AssetKey = std::tuple<std::string, std::string, std::string>;  // room, user, id

// Follows announces and asset replies through the recording; the joined assets at the end.
struct AssetCollector {
  std::map<AssetKey, schema::AssetInfo> announced;
  std::map<AssetKey, net::AssetJoiner> joining;
  Json done = Json::array();

  void announce(const schema::ChannelAnnounce& a) {
    for (const schema::AssetInfo& x : a.assets) announced[{a.room, a.user, x.id}] = x;
  }
  void reply(const net::AssetSubject& s, const std::string& subject, const net::AssetReplyView& r) {
    const AssetKey key{s.room, s.user, s.id};
    if (r.header.chunk == 0) joining.insert_or_assign(key, net::AssetJoiner(subject));
    auto it = joining.find(key);
    if (it == joining.end()) return finish_error(s, subject + ": chunk " + std::to_string(r.header.chunk) + " without chunk 0 before it");
    if (Status added = it->second.add(r); !added) {
      joining.erase(it);
      return finish_error(s, added.error().message());
    }
    if (!it->second.complete()) return;
    const std::uint32_t chunks = it->second.chunk_count();
    const auto a = announced.find(key);
    if (a == announced.end()) {
      joining.erase(it);
      return finish_error(s, subject + ": no announce before it lists this asset");
    }
    Result<std::vector<std::uint8_t>> bytes = std::move(it->second).finish(a->second);
    joining.erase(it);
    if (!bytes) return finish_error(s, bytes.error().message());
    done.push_back({{"room", s.room},
                    {"user", s.user},
                    {"id", s.id},
                    {"kind", a->second.kind},
                    {"size", bytes->size()},
                    {"sha256", schema::sha256_hex(*bytes)},
                    {"chunks", chunks}});
  }
  void finish_error(const net::AssetSubject& s, const std::string& what) {
    done.push_back({{"room", s.room}, {"user", s.user}, {"id", s.id}, {"error", what}});
  }
};

}  // namespace

Result<std::string> dump_recording_json(const std::filesystem::path& file) {
  auto rec = schema::read_recording(file);
  if (!rec) return rec.error();
  Json messages = Json::array();
  AssetCollector assets;
  for (const schema::RecordedMessage& m : rec->messages) {
    Json out = {{"subject", m.subject}, {"time_offset_ns", m.time_offset_ns}, {"payload_bytes", m.payload.size()}};
    const std::span<const std::uint8_t> p(m.payload);
    if (auto asset = net::parse_asset_subject(m.subject)) {
      if (is_reply(p)) {
        out["type"] = "asset_reply";
        if (auto r = net::parse_asset_reply(p, m.subject)) {
          const net::AssetReplyHeader& h = r->header;
          out.update({{"status", net::to_string(h.status)},
                      {"total_bytes", h.total_bytes},
                      {"chunk", h.chunk},
                      {"chunk_count", h.chunk_count},
                      {"chunk_bytes", h.chunk_bytes},
                      {"payload_bytes", h.payload_bytes}});
          assets.reply(*asset, m.subject, *r);
        } else {
          out["error"] = r.error().message();
        }
      } else {
        out["type"] = "asset_request";
        if (auto r = net::parse_asset_request(p, m.subject)) {
          out["chunk"] = r->chunk;
        } else {
          out["error"] = r.error().message();
        }
      }
    } else if (m.subject.starts_with("avateer.") && m.subject.ends_with("._who") && std::count(m.subject.begin(), m.subject.end(), '.') == 2) {
      out["type"] = "who";
    } else if (!net::parse_channel_subject(m.subject)) {
      out["type"] = "other";
    } else {
      switch (schema::identify_message(p)) {
        case schema::MessageKind::kSkeletonFrame:
          out["type"] = "SkeletonFrame";
          decoded(out, schema::decode_skeleton_frame(p, m.subject), &skeleton_json);
          break;
        case schema::MessageKind::kFaceFrame:
          out["type"] = "FaceFrame";
          decoded(out, schema::decode_face_frame(p, m.subject), &face_json);
          break;
        case schema::MessageKind::kTextureFrame:
          out["type"] = "TextureFrame";
          decoded(out, schema::decode_texture_frame(p, m.subject), &texture_json);
          break;
        case schema::MessageKind::kChannelAnnounce: {
          out["type"] = "ChannelAnnounce";
          auto a = schema::decode_channel_announce(p, m.subject);
          decoded(out, a, &announce_json);
          if (a) assets.announce(*a);
          break;
        }
        case schema::MessageKind::kUnknown: out["type"] = "other"; break;
      }
    }
    messages.push_back(std::move(out));
  }
  for (const auto& [key, joiner] : assets.joining) {
    assets.finish_error({std::get<0>(key), std::get<1>(key), std::get<2>(key)}, "the recording ends after " + std::to_string(joiner.next_chunk()) +
                                                                                    " of " + std::to_string(joiner.chunk_count()) + " chunks");
  }
  Json doc = {{"file", file.string()},
              {"start_wall_clock_ns", rec->header.start_wall_clock_ns},
              {"patterns", rec->header.patterns},
              {"messages", std::move(messages)},
              {"assets", std::move(assets.done)}};
  return doc.dump(1) + "\n";
}

Status merge_recordings(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& out) {
  std::vector<schema::Recording> recs;
  for (const auto& in : inputs) {
    auto r = schema::read_recording(in);
    if (!r) return r.error();
    recs.push_back(std::move(r).value());
  }
  if (recs.empty()) return Error(ErrorKind::kInvalid, "merge", "inputs", "no recording to merge");
  schema::Recording merged;
  merged.header.start_wall_clock_ns = recs.front().header.start_wall_clock_ns;
  for (const auto& r : recs) merged.header.start_wall_clock_ns = std::min(merged.header.start_wall_clock_ns, r.header.start_wall_clock_ns);
  for (auto& r : recs) {
    for (const std::string& p : r.header.patterns) {
      if (std::find(merged.header.patterns.begin(), merged.header.patterns.end(), p) == merged.header.patterns.end())
        merged.header.patterns.push_back(p);
    }
    const std::int64_t shift = r.header.start_wall_clock_ns - merged.header.start_wall_clock_ns;
    for (schema::RecordedMessage& m : r.messages) {
      m.time_offset_ns += shift;
      merged.messages.push_back(std::move(m));
    }
  }
  std::stable_sort(merged.messages.begin(), merged.messages.end(),
                   [](const schema::RecordedMessage& a, const schema::RecordedMessage& b) { return a.time_offset_ns < b.time_offset_ns; });
  return schema::write_recording(out, merged);
}

}  // namespace avateer::apps
