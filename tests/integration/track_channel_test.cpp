// The face capturer on a real channel (label: net; needs the shared video): FaceTracker +
// FacePublisher on a private nats-server, a subscriber that keeps up receives one FaceFrame per
// processed frame with no gaps, decodes the landmarks within the quantisation error, rebuilds the
// face with Algorithm 2, fetches the template the announce offers, and gets the textures; the
// recording holds the same messages, and its textures replay as frames.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/reconstruct_face.h"
#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/recording.h"
#include "avateer/net/assets.h"
#include "avateer/net/client.h"
#include "avateer/tracker/face_publisher.h"
#include "avateer/tracker/face_tracker.h"
#include "avateer/tracker/frame_source.h"
#include "net_test_support.h"
#include "testing.h"

namespace avateer::tracker {
namespace {

using namespace std::chrono_literals;
constexpr int kFrames = 48;  // two seconds of video

TEST(TrackChannel, EveryFrameArrivesDecodesAndRebuilds) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  avateer::testing::ScratchDir dir;
  const face::FaceTemplate tmpl = face::generate_default_template();
  auto server = net::LocalServer::start(net::testing::server_options());
  ASSERT_TRUE(server) << server.error().message();
  auto pub_client = net::Client::connect(server->url());
  auto sub_client = net::Client::connect(server->url());
  ASSERT_TRUE(pub_client && sub_client);

  std::mutex m;
  std::vector<schema::FaceFrame> faces;
  std::vector<schema::TextureFrame> textures;
  std::optional<schema::ChannelAnnounce> announce;
  const net::ChannelFilter filter{"lab", {"alice"}};
  auto fs = sub_client->subscribe_face(filter, [&](const net::Channel&, schema::FaceFrame f) {
    std::lock_guard lock(m);
    faces.push_back(std::move(f));
  });
  auto ts = sub_client->subscribe_texture(filter, [&](const net::Channel&, schema::TextureFrame f) {
    std::lock_guard lock(m);
    textures.push_back(std::move(f));
  });
  auto as = sub_client->subscribe_announce(filter, [&](const net::Channel&, schema::ChannelAnnounce a) {
    std::lock_guard lock(m);
    announce = std::move(a);
  });
  ASSERT_TRUE(fs && ts && as);
  ASSERT_TRUE(sub_client->flush(2s));

  PublisherOptions po;
  po.user = "alice";
  po.room = "lab";
  po.texture_hz = 5;
  po.record = dir / "alice.avrec";
  auto pub = FacePublisher::start(&*pub_client, tmpl, po);
  ASSERT_TRUE(pub) << pub.error().message();
  auto tr = FaceTracker::create(std::move(dlib_landmark_source()).value(), tmpl);
  ASSERT_TRUE(tr);
  SourceSpec spec;
  spec.kind = SourceSpec::Kind::kVideo;
  spec.path = video;
  auto frames = FrameSource::open(spec);
  ASSERT_TRUE(frames);
  std::vector<TrackedFace> sent;
  for (int i = 0; i < kFrames; ++i) {
    auto f = frames->next();
    ASSERT_TRUE(f && *f);
    if (i >= 20 && i < 24) (**f).image.setTo(cv::Scalar(128, 128, 128));  // four frames without a face
    auto face = tr->step(**f);
    ASSERT_TRUE(face) << face.error().message();
    ASSERT_TRUE(pub->publish(*face, (**f).image));
    sent.push_back(std::move(face).value());
  }
  auto done = pub->finish();
  ASSERT_TRUE(done) << done.error().message();
  EXPECT_EQ(done->face_frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(done->publish_failed, 0u);
  ASSERT_TRUE(net::testing::wait_until(
      [&] {
        std::lock_guard lock(m);
        return faces.size() >= static_cast<std::size_t>(kFrames) && announce.has_value();
      },
      10s));

  std::lock_guard lock(m);
  ASSERT_EQ(faces.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    const schema::FaceFrame& f = faces[static_cast<std::size_t>(i)];
    const TrackedFace& s = sent[static_cast<std::size_t>(i)];
    EXPECT_EQ(f.sequence, static_cast<std::uint64_t>(i));  // one per frame, in order, no gaps
    EXPECT_EQ(f.capture_time_ns, s.capture_time_ns);
    EXPECT_EQ(f.template_id, tmpl.manifest.id);
    EXPECT_EQ(s.found, i < 20 || i >= 24) << i;
    if (!s.found) {  // sent all the same: no landmarks, no pose, quality 0
      EXPECT_EQ(f.landmarks.rows(), 0);
      EXPECT_FALSE(f.head_pose);
      EXPECT_EQ(f.fit_quality, std::optional<float>(0.0f));
      continue;
    }
    ASSERT_EQ(f.landmarks.rows(), tmpl.vertex_count());
    // Quantisation: at most 0.05 px RMS per axis (FaceEncodeOptions), and never a whole step off.
    const Eigen::MatrixX2d err = f.landmarks - s.landmarks;
    EXPECT_LE(std::sqrt(err.col(0).squaredNorm() / err.rows()), 0.05 + 1e-9);
    EXPECT_LE(std::sqrt(err.col(1).squaredNorm() / err.rows()), 0.05 + 1e-9);
    EXPECT_LT(err.cwiseAbs().maxCoeff(), 0.2);
    ASSERT_TRUE(f.head_pose);
    EXPECT_EQ(f.weights.size(), s.weights.size());
    // Algorithm 2 on what arrived: the same face as on what was sent, up to the quantisation.
    auto got = face::reconstruct_face(f.landmarks, f.image_width, f.image_height, tmpl);
    auto want = face::reconstruct_face(s.landmarks, s.width, s.height, tmpl);
    ASSERT_TRUE(got && want) << (got ? want.error().message() : got.error().message());
    EXPECT_TRUE(got->vertices.allFinite());
    EXPECT_EQ(got->vertices.rows(), tmpl.vertex_count());
    const double extent = (tmpl.neutral.colwise().maxCoeff() - tmpl.neutral.colwise().minCoeff()).norm();
    EXPECT_LT((got->vertices - want->vertices).rowwise().norm().maxCoeff(), 2e-3 * extent);
  }

  // Textures: about 5 per second of capture time, each a decodable JPEG tied to a face frame.
  EXPECT_GE(textures.size(), 9u);
  EXPECT_LE(textures.size(), 11u);
  for (const auto& t : textures) {
    const cv::Mat img = cv::imdecode(t.jpeg, cv::IMREAD_COLOR);
    EXPECT_EQ(img.cols, 360);
    EXPECT_EQ(img.rows, 288);
    EXPECT_LT(t.face_sequence, static_cast<std::uint64_t>(kFrames));
  }

  // The announce offers the template; a renderer fetches it and loads it.
  ASSERT_TRUE(announce);
  EXPECT_EQ(announce->template_id, tmpl.manifest.id);
  ASSERT_EQ(announce->assets.size(), 2u);
  for (const schema::AssetInfo& a : announce->assets) {
    auto bytes = net::fetch_asset(*sub_client, "lab", "alice", a, 10s);
    ASSERT_TRUE(bytes) << bytes.error().message();
    const std::string name = a.kind == "template" ? "alice.glb" : "alice.manifest.json";
    std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes->data()), static_cast<std::streamsize>(bytes->size()));
  }
  auto fetched = face::load_template(dir / "alice.glb");
  ASSERT_TRUE(fetched) << fetched.error().message();
  EXPECT_EQ(fetched->vertex_count(), tmpl.vertex_count());
  EXPECT_EQ(fetched->manifest.id, tmpl.manifest.id);

  // The recording holds what was sent; its textures replay as frames.
  auto rec = schema::read_recording(dir / "alice.avrec");
  ASSERT_TRUE(rec) << rec.error().message();
  std::size_t face_messages = 0, texture_messages = 0;
  for (const auto& msg : rec->messages) {
    if (msg.subject == "avateer.lab.alice.face") ++face_messages;
    if (msg.subject == "avateer.lab.alice.texture") ++texture_messages;
  }
  EXPECT_EQ(face_messages, static_cast<std::size_t>(kFrames));
  EXPECT_EQ(texture_messages, textures.size());
  // It carries the template too: the announce first, then each asset's chunks (recording.md,
  // "Assets in a recording"), which join to the bytes the announce describes.
  EXPECT_EQ(rec->messages.front().subject, "avateer.lab.alice.announce");
  for (const schema::AssetInfo& a : announce->assets) {
    const std::string subject = net::asset_subject("lab", "alice", a.id).value();
    net::AssetJoiner joiner(subject);
    for (const auto& msg : rec->messages) {
      if (msg.subject != subject) continue;
      auto reply = net::parse_asset_reply(msg.payload, subject);
      ASSERT_TRUE(reply) << reply.error().message();
      ASSERT_TRUE(joiner.add(*reply));
    }
    auto carried = std::move(joiner).finish(a);
    ASSERT_TRUE(carried) << carried.error().message();
  }
  SourceSpec replay;
  replay.kind = SourceSpec::Kind::kReplay;
  replay.path = dir / "alice.avrec";
  auto replayed = FrameSource::open(replay);
  ASSERT_TRUE(replayed) << replayed.error().message();
  std::size_t n = 0;
  while (true) {
    auto f = replayed->next();
    ASSERT_TRUE(f) << f.error().message();
    if (!*f) break;
    ++n;
  }
  EXPECT_EQ(n, textures.size());
}

TEST(TrackChannel, AFrameWithoutAFaceIsSentAsOne) {
  const face::FaceTemplate tmpl = face::generate_default_template();
  TrackedFace lost;
  lost.index = 7;
  lost.capture_time_ns = 123;
  lost.width = 320;
  lost.height = 240;
  const schema::FaceFrame f = to_face_frame(lost, "alice", tmpl.manifest.id, 7);
  auto bytes = schema::encode_face_frame(f);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = schema::decode_face_frame(*bytes, "test");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->landmarks.rows(), 0);
  EXPECT_FALSE(back->head_pose);
  ASSERT_TRUE(back->fit_quality);
  EXPECT_EQ(*back->fit_quality, 0.0f);
  EXPECT_EQ(back->sequence, 7u);
}

}  // namespace
}  // namespace avateer::tracker
