// Typed publish and subscribe of the wire messages through a real nats-server.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <thread>

#include "net_fixture.h"
#include "test_frames.h"

namespace avateer::net {
namespace {

using namespace testing;
using schema::FaceFrame;
using schema::SkeletonFrame;

using Received = std::pair<Channel, SkeletonFrame>;

TEST_F(TwoClients, HundredSkeletonFramesArriveInOrderAndExact) {
  Inbox<Received> inbox;
  auto sub = subscriber_->subscribe_body({"test", {"alice"}}, [&](const Channel& ch, SkeletonFrame f) { inbox.push({ch, std::move(f)}); });
  ASSERT_TRUE(sub) << sub.error().message();
  sync_subscriber();
  for (std::uint64_t i = 0; i < 100; ++i) ASSERT_TRUE(publisher_->publish_body("test", test_skeleton("alice", i)));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 100; })) << inbox.size() << " of 100 frames arrived";
  const auto got = inbox.snapshot();
  ASSERT_EQ(got.size(), 100u);
  for (std::uint64_t i = 0; i < 100; ++i) {
    EXPECT_EQ(got[i].first, (Channel{"test", "alice", Stream::kBody}));
    EXPECT_EQ(got[i].second, test_skeleton("alice", i)) << "frame " << i;
  }
  EXPECT_EQ(sub->stats(), (SubscriptionStats{.received = 100, .delivered = 100}));
}

TEST_F(TwoClients, RoomWideSubscriptionHearsEveryUserOfTheRoomOnly) {
  Inbox<Received> bodies;
  Inbox<std::string> raw;
  auto typed = subscriber_->subscribe_body({"test"}, [&](const Channel& ch, SkeletonFrame f) { bodies.push({ch, std::move(f)}); });
  auto all = subscriber_->subscribe(room_pattern("test").value(), [&](const MessageView& m) { raw.push(std::string(m.subject)); });
  ASSERT_TRUE(typed) << typed.error().message();
  ASSERT_TRUE(all) << all.error().message();
  sync_subscriber();
  for (std::uint64_t i = 0; i < 10; ++i) {
    ASSERT_TRUE(publisher_->publish_body("test", test_skeleton("alice", i)));
    ASSERT_TRUE(publisher_->publish_body("test", test_skeleton("bob", 100 + i)));
  }
  ASSERT_TRUE(publisher_->publish_face("test", test_face("alice", 1)));         // another stream
  ASSERT_TRUE(publisher_->publish_body("elsewhere", test_skeleton("eve", 0)));  // another room
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return bodies.size() >= 20 && raw.size() >= 21; }));
  sync_subscriber();  // anything else in flight would have arrived by now
  std::vector<std::uint64_t> alice, bob;
  for (const auto& [ch, f] : bodies.snapshot()) {
    EXPECT_EQ(ch.room, "test");
    EXPECT_EQ(ch.user, f.user);
    EXPECT_EQ(f, test_skeleton(f.user, f.sequence));
    (ch.user == "alice" ? alice : bob).push_back(f.sequence);
  }
  EXPECT_EQ(alice, (std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(bob, (std::vector<std::uint64_t>{100, 101, 102, 103, 104, 105, 106, 107, 108, 109}));
  const auto subjects = raw.snapshot();
  EXPECT_EQ(subjects.size(), 21u);
  EXPECT_EQ(std::count(subjects.begin(), subjects.end(), "avateer.test.alice.face"), 1);
  EXPECT_EQ(std::count(subjects.begin(), subjects.end(), "avateer.test.bob.body"), 10);
  EXPECT_EQ(typed->stats(), (SubscriptionStats{.received = 20, .delivered = 20}));
}

// A filter naming two users is two NATS subscriptions, so two libnats delivery threads; the
// callbacks must still never overlap.
TEST_F(TwoClients, ChosenUsersOnlyAndCallbacksNeverOverlap) {
  std::atomic<int> inside{0};
  std::atomic<int> overlaps{0};
  Inbox<Received> inbox;
  auto sub = subscriber_->subscribe_body({"test", {"alice", "carol"}}, [&](const Channel& ch, SkeletonFrame f) {
    if (inside.fetch_add(1) != 0) overlaps.fetch_add(1);
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(300);
    while (std::chrono::steady_clock::now() < until) {
    }
    inbox.push({ch, std::move(f)});
    inside.fetch_sub(1);
  });
  ASSERT_TRUE(sub) << sub.error().message();
  sync_subscriber();
  for (std::uint64_t i = 0; i < 30; ++i) {
    for (const char* user : {"alice", "bob", "carol"}) ASSERT_TRUE(publisher_->publish_body("test", test_skeleton(user, i)));
  }
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 60; })) << inbox.size();
  sync_subscriber();
  EXPECT_EQ(overlaps.load(), 0);
  std::map<std::string, std::vector<std::uint64_t>> by_user;
  for (const auto& [ch, f] : inbox.snapshot()) by_user[ch.user].push_back(f.sequence);
  EXPECT_EQ(by_user.size(), 2u);
  EXPECT_FALSE(by_user.count("bob"));
  for (const auto& [user, seqs] : by_user) {
    ASSERT_EQ(seqs.size(), 30u) << user;
    for (std::uint64_t i = 0; i < 30; ++i) EXPECT_EQ(seqs[i], i) << user;
  }
}

TEST_F(TwoClients, MalformedMessagesAreCountedAndNotDelivered) {
  const std::string subject = "avateer.test.alice.face";
  Inbox<FaceFrame> inbox;
  Inbox<Error> errors;
  SubscribeOptions options;
  options.on_malformed = [&](const Error& e) { errors.push(e); };
  auto sub = subscriber_->subscribe_face(
      {"test"}, [&](const Channel&, FaceFrame f) { inbox.push(std::move(f)); }, options);
  ASSERT_TRUE(sub) << sub.error().message();
  sync_subscriber();

  std::mt19937 rng(5);
  std::vector<std::uint8_t> noise(200);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  const std::vector<std::uint8_t> face = schema::encode_face_frame(test_face("alice", 1)).value();
  const std::vector<std::uint8_t> truncated(face.begin(), face.begin() + static_cast<std::ptrdiff_t>(face.size() / 2));
  const std::vector<std::uint8_t> oversized(schema::kMaxMessageBytes + 1, 0x5a);
  const std::vector<std::uint8_t> skeleton = schema::encode_skeleton_frame(test_skeleton("alice", 1)).value();
  const std::vector<std::uint8_t> bobs_face = schema::encode_face_frame(test_face("bob", 1)).value();
  ASSERT_TRUE(publisher_->publish(subject, noise));
  ASSERT_TRUE(publisher_->publish(subject, truncated));
  ASSERT_TRUE(publisher_->publish(subject, oversized));
  ASSERT_TRUE(publisher_->publish(subject, skeleton));   // another message type
  ASSERT_TRUE(publisher_->publish(subject, bobs_face));  // bob's frame on alice's channel
  ASSERT_TRUE(publisher_->publish_face("test", test_face("alice", 2)));
  ASSERT_TRUE(publisher_->publish_face("test", test_face("alice", 3)));
  sync_publisher();

  ASSERT_TRUE(wait_until([&] { return sub->stats().received >= 7; })) << sub->stats().received;
  const SubscriptionStats st = sub->stats();
  EXPECT_EQ(st.received, 7u);
  EXPECT_EQ(st.malformed, 5u);
  EXPECT_EQ(st.delivered, 2u);
  EXPECT_EQ(st.lost, 0u);
  const auto got = inbox.snapshot();
  ASSERT_EQ(got.size(), 2u);
  // What arrives is what the decoder makes of the encoded frame (landmarks are quantised).
  for (std::uint64_t k = 0; k < 2; ++k) {
    const auto expected = schema::decode_face_frame(schema::encode_face_frame(test_face("alice", 2 + k)).value(), "expected").value();
    EXPECT_EQ(got[k], expected);
  }
  const auto errs = errors.snapshot();
  ASSERT_EQ(errs.size(), 5u);
  const std::vector<ErrorKind> kinds = {ErrorKind::kParse, ErrorKind::kParse, ErrorKind::kTooLarge, ErrorKind::kParse, ErrorKind::kInvalid};
  for (std::size_t i = 0; i < errs.size(); ++i) {
    EXPECT_EQ(errs[i].kind(), kinds[i]) << i << ": " << errs[i].message();
    EXPECT_EQ(errs[i].source(), subject) << errs[i].message();
  }
  EXPECT_EQ(errs[4].field(), "user");
  EXPECT_NE(errs[4].what().find("\"bob\""), std::string::npos) << errs[4].message();
}

TEST_F(TwoClients, SequenceGapsAreCountedPerPublisher) {
  Inbox<Received> inbox;
  auto sub = subscriber_->subscribe_body({"test"}, [&](const Channel& ch, SkeletonFrame f) { inbox.push({ch, std::move(f)}); });
  ASSERT_TRUE(sub) << sub.error().message();
  sync_subscriber();
  // alice: 0 1 2 [3 4 lost] 5 6, then 3 4 again (a restarted publisher); bob: 10 [11 lost] 12.
  for (std::uint64_t s : {0, 1, 2, 5, 6, 3, 4}) ASSERT_TRUE(publisher_->publish_body("test", test_skeleton("alice", s)));
  for (std::uint64_t s : {10, 12}) ASSERT_TRUE(publisher_->publish_body("test", test_skeleton("bob", s)));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 9; }));
  const SubscriptionStats st = sub->stats();
  EXPECT_EQ(st.delivered, 9u);
  EXPECT_EQ(st.lost, 3u);
  EXPECT_EQ(st.sequence_resets, 1u);
}

TEST_F(TwoClients, TextureAndAnnounceRoundTrip) {
  Inbox<schema::TextureFrame> textures;
  Inbox<std::pair<Channel, schema::ChannelAnnounce>> announces;
  auto t = subscriber_->subscribe_texture({"test", {"alice"}}, [&](const Channel&, schema::TextureFrame f) { textures.push(std::move(f)); });
  auto a = subscriber_->subscribe_announce({"test"}, [&](const Channel& ch, schema::ChannelAnnounce x) { announces.push({ch, std::move(x)}); });
  ASSERT_TRUE(t) << t.error().message();
  ASSERT_TRUE(a) << a.error().message();
  sync_subscriber();
  schema::TextureFrame tex;
  tex.user = "alice";
  tex.face_sequence = 42;
  tex.jpeg = {0xff, 0xd8, 0xff, 0xe0, 1, 2, 3, 0xff, 0xd9};
  schema::ChannelAnnounce ann;
  ann.user = "alice";
  ann.room = "test";
  ann.streams = {schema::StreamKind::kBody, schema::StreamKind::kFace};
  ann.wall_clock_offset_ns = 1'700'000'000'000'000'000;
  ann.sequence = 3;
  ASSERT_TRUE(publisher_->publish_texture("test", tex)) << publisher_->publish_texture("test", tex).error().message();
  ASSERT_TRUE(publisher_->publish_announce(ann));
  // An announce whose room disagrees with its subject is refused.
  schema::ChannelAnnounce stray = ann;
  stray.room = "other";
  ASSERT_TRUE(publisher_->publish("avateer.test.alice.announce", schema::encode_channel_announce(stray).value()));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return textures.size() >= 1 && a->stats().received >= 2; }));
  EXPECT_EQ(textures.snapshot().at(0), tex);
  const auto got = announces.snapshot();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].first, (Channel{"test", "alice", Stream::kAnnounce}));
  EXPECT_EQ(got[0].second, ann);
  EXPECT_EQ(a->stats().malformed, 1u);
}

TEST_F(TwoClients, TypedPublishValidatesBeforeSending) {
  auto bad_room = publisher_->publish_body("no room", test_skeleton("alice", 0));
  ASSERT_FALSE(bad_room);
  EXPECT_EQ(bad_room.error().field(), "room");
  auto bad_user = publisher_->publish_body("test", test_skeleton("a.b", 0));
  ASSERT_FALSE(bad_user);
  EXPECT_EQ(bad_user.error().field(), "user");
  SkeletonFrame nan_frame = test_skeleton("alice", 0);
  nan_frame.joints[2].position.y() = std::nanf("");
  auto bad_value = publisher_->publish_body("test", nan_frame);
  ASSERT_FALSE(bad_value);
  EXPECT_EQ(bad_value.error().source(), "avateer.test.alice.body");
  EXPECT_NE(bad_value.error().field().find("joints[2]"), std::string::npos) << bad_value.error().message();
  EXPECT_FALSE(subscriber_->subscribe_body({"bad room"}, [](const Channel&, SkeletonFrame) {}));
  EXPECT_FALSE(subscriber_->subscribe_body({"test"}, nullptr));
}

}  // namespace
}  // namespace avateer::net
