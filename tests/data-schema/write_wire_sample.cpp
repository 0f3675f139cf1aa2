// Writes a generated recording that holds every wire message and carried assets, for the Python
// consumer test when ../shared/data is missing (tests/data-schema/python_consumer_test.py), with
// the project's own writers (encode_*, net::asset_replies, RecordingWriter):
//   write_wire_sample OUT.avrec
// Room "lab": alice announces a face and texture stream and three assets (a 600 kB "template"
// in three 256 KiB chunks, a small manifest, an empty asset), a renderer's overheard request
// for a chunk and a `_who` query; then alice's FaceFrames in every landmark coding (a grid,
// a line, scattered points; partly visible; one without a face), TextureFrames, and bob's
// SkeletonFrames with and without joint orientations. Deterministic: the same bytes every run.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/assets.h"
#include "avateer/net/channel.h"

using namespace avateer;

namespace {

std::vector<std::uint8_t> pseudo_random_bytes(std::size_t n, std::uint32_t seed) {
  std::vector<std::uint8_t> out(n);
  for (auto& b : out) {
    seed = seed * 1664525u + 1013904223u;
    b = static_cast<std::uint8_t>(seed >> 24);
  }
  return out;
}

schema::FaceFrame face(std::uint64_t sequence, int shape) {
  schema::FaceFrame f;
  f.user = "alice";
  f.sequence = sequence;
  f.capture_time_ns = 1'000'000'000 + static_cast<std::int64_t>(sequence) * 33'333'333;
  if (sequence % 2 == 1)
    f.media_time_ns = static_cast<std::int64_t>(sequence) * 33'333'333;  // a file source's (wire.md "Time"); absent in the others
  f.image_width = 640;
  f.image_height = 480;
  f.template_id = "sample-template";
  const int n = shape == 3 ? 0 : 300;
  f.landmarks.resize(n, 2);
  double walk_x = 300, walk_y = 200;
  std::uint32_t seed = 11 + static_cast<std::uint32_t>(sequence);
  for (int i = 0; i < n; ++i) {
    if (shape == 0) {  // a random walk of small steps: small first differences (delta-Rice)
      seed = seed * 1664525u + 1013904223u;
      walk_x += static_cast<double>(seed >> 24) / 64.0 - 2.0;
      walk_y += static_cast<double>((seed >> 16) & 0xFF) / 64.0 - 2.0;
      f.landmarks.row(i) << walk_x, walk_y;
    } else if (shape == 1) {  // a straight line, evenly spaced: second differences near zero
      f.landmarks.row(i) << 100.5 + 1.375 * i, 400 - 0.8125 * i;
    } else {  // scattered points: no order to predict (fixed width)
      const double t = i * 2.399963;
      const double r = 150 * std::sqrt((i + 0.5) / n);
      f.landmarks.row(i) << 320 + r * std::cos(t), 240 + r * std::sin(t);
    }
  }
  if (n == 0) {
    f.fit_quality = 0.0f;
    return f;
  }
  if (shape == 2) {
    f.visible.assign(static_cast<std::size_t>(n), true);
    for (int i = 0; i < n; i += 7) f.visible[static_cast<std::size_t>(i)] = false;
  }
  f.head_pose = schema::HeadPose{Eigen::Quaternionf(Eigen::AngleAxisf(0.1f * static_cast<float>(shape + 1), Eigen::Vector3f::UnitY())),
                                 {0.01f, -0.02f, -0.55f}};
  f.weights = {{"AU12_L", 0.25f}, {"AU26", 0.5f + 0.1f * static_cast<float>(shape)}, {"caricature", -1.5f}};
  f.fit_quality = 0.75f + 0.05f * static_cast<float>(shape);
  return f;
}

schema::SkeletonFrame body(std::uint64_t sequence) {
  schema::SkeletonFrame f;
  f.user = "bob";
  f.sequence = sequence;
  f.capture_time_ns = 2'000'000'000 + static_cast<std::int64_t>(sequence) * 33'333'333;
  if (sequence % 2 == 0) f.media_time_ns = static_cast<std::int64_t>(sequence) * 33'333'333;
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    f.joints[i].position = {0.1f * static_cast<float>(i) - 0.8f, 1.0f + 0.05f * static_cast<float>(i), 2.5f + 0.01f * static_cast<float>(sequence)};
    f.joints[i].confidence = i % 3 == 0 ? 0.5f : 1.0f;
    if (i % 2 == 0) f.joints[i].orientation = Eigen::AngleAxisf(0.1f * static_cast<float>(i), Eigen::Vector3f::UnitY()).toRotationMatrix();
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_wire_sample OUT.avrec\n");
    return 2;
  }
  schema::Recording rec;
  rec.header.patterns = {"avateer.lab.>"};
  rec.header.start_wall_clock_ns = 1'700'000'000'000'000'000;
  std::int64_t t = 0;
  auto add = [&](const std::string& subject, Result<std::vector<std::uint8_t>> bytes) {
    if (!bytes) {
      std::fprintf(stderr, "write_wire_sample: %s\n", bytes.error().message().c_str());
      std::exit(1);
    }
    rec.messages.push_back({subject, t, std::move(bytes).value()});
    t += 1'000'000;
  };

  const std::vector<std::pair<schema::AssetInfo, std::vector<std::uint8_t>>> assets = {
      {{"sample-template.glb", "template", "", 0}, pseudo_random_bytes(600'000, 7)},
      {{"sample-template.manifest.json", "template-manifest", "", 0}, {'{', '"', 'i', 'd', '"', ':', '1', '}'}},
      {{"empty", "extra", "", 0}, {}},
  };
  schema::ChannelAnnounce a;
  a.user = "alice";
  a.room = "lab";
  a.streams = {schema::StreamKind::kFace, schema::StreamKind::kTexture};
  a.template_id = "sample-template";
  a.wall_clock_offset_ns = 1'699'999'990'000'000'000;
  for (const auto& [info, bytes] : assets) a.assets.push_back({info.id, info.kind, schema::sha256_hex(bytes), bytes.size()});
  add("avateer.lab.alice.announce", schema::encode_channel_announce(a));
  add("avateer.lab._who", std::vector<std::uint8_t>{});
  for (const auto& [info, bytes] : assets) {
    const std::string subject = net::asset_subject("lab", "alice", info.id).value();
    if (info.kind == "template") {  // a renderer's request, overheard by the room's recorder
      const auto request = net::encode_asset_request({1});
      add(subject, std::vector<std::uint8_t>(request.begin(), request.end()));
    }
    Result<std::vector<std::vector<std::uint8_t>>> replies = net::asset_replies(bytes);
    for (std::vector<std::uint8_t>& reply : replies.value()) add(subject, std::move(reply));
  }
  const std::vector<std::uint8_t> jpeg = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10, 'J', 'F', 'I', 'F', 0x00, 0xFF, 0xD9};
  for (std::uint64_t i = 0; i < 8; ++i) {
    add("avateer.lab.alice.face", schema::encode_face_frame(face(i, static_cast<int>(i % 4)), {.max_rms_px = i == 5 ? 0.01 : 0.05}));
    if (i % 3 == 0) add("avateer.lab.alice.texture", schema::encode_texture_frame({"alice", i, jpeg}));
    add("avateer.lab.bob.body", schema::encode_skeleton_frame(body(i)));
  }
  a.sequence = 1;
  a.assets.clear();  // a later announce may drop its assets; the recorded ones were announced before
  add("avateer.lab.alice.announce", schema::encode_channel_announce(a));
  if (Status s = schema::write_recording(argv[1], rec); !s) {
    std::fprintf(stderr, "write_wire_sample: %s\n", s.error().message().c_str());
    return 1;
  }
  std::printf("wrote %zu messages to %s\n", rec.messages.size(), argv[1]);
  return 0;
}
