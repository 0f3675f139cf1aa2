// Presence through a real nats-server: periodic announces, join and leave, who(), bad input.
#include "avateer/net/presence.h"

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>

#include "net_fixture.h"

namespace avateer::net {
namespace {

using namespace std::chrono_literals;
using testing::Inbox;
using testing::wait_until;

schema::ChannelAnnounce announce_of(std::string room, std::string user, std::uint32_t period_ms = 200) {
  schema::ChannelAnnounce a;
  a.room = std::move(room);
  a.user = std::move(user);
  a.streams = {schema::StreamKind::kBody, schema::StreamKind::kFace};
  a.template_id = "face_v1";
  a.announce_period_ms = period_ms;
  return a;
}

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

class Presence : public testing::TwoClients {};

TEST(PresenceSubjects, WhoSubjectValidatesTheRoom) {
  EXPECT_EQ(who_subject("lab").value(), "avateer.lab._who");
  auto bad = who_subject("a.b");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(bad.error().field(), "room");
}

TEST_F(Presence, InvalidInputNamesTheField) {
  auto room = Announcer::start(*publisher_, announce_of("bad room", "alice"));
  ASSERT_FALSE(room);
  EXPECT_EQ(room.error().field(), "room");
  auto user = Announcer::start(*publisher_, announce_of("lab", "al.ice"));
  ASSERT_FALSE(user);
  EXPECT_EQ(user.error().field(), "user");
  auto period = Announcer::start(*publisher_, announce_of("lab", "alice", 0));
  ASSERT_FALSE(period);
  EXPECT_EQ(period.error().field(), "announce_period_ms");
  auto filter = PresenceTracker::start(*subscriber_, {"lab", {"ok", "no*"}});
  ASSERT_FALSE(filter);
  EXPECT_EQ(filter.error().kind(), ErrorKind::kInvalid);
  auto gone = PresenceTracker::start(*subscriber_, {"lab"}, {.gone_after = 0ms});
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().field(), "gone_after");
  auto w = who(*subscriber_, "", 100ms);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().field(), "room");
}

// The default period (1 s): a tracker started after the publisher finds it within ~1.2 s.
TEST_F(Presence, LateJoinerFindsPublisherWithinAPeriod) {
  auto me = Announcer::start(*publisher_, announce_of("lab", "alice", 1000));
  ASSERT_TRUE(me) << me.error().message();
  std::this_thread::sleep_for(100ms);  // the first announce has gone by
  Inbox<schema::ChannelAnnounce> joined;
  auto tracker = PresenceTracker::start(*subscriber_, {"lab"}, {.on_join = [&](const schema::ChannelAnnounce& a) { joined.push(a); }});
  ASSERT_TRUE(tracker) << tracker.error().message();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_until([&] { return !tracker->users().empty(); }, 1200ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1200ms);
  const std::vector<PresenceUser> users = tracker->users();
  ASSERT_EQ(users.size(), 1u);
  EXPECT_EQ(users[0].announce.user, "alice");
  EXPECT_EQ(users[0].announce.template_id, "face_v1");
  EXPECT_GE(users[0].announce.sequence, 1u);  // sequence 0 went out before the tracker existed
  ASSERT_TRUE(wait_until([&] { return joined.size() == 1; }));
  EXPECT_TRUE(tracker->find("alice"));
  EXPECT_FALSE(tracker->find("bob"));
}

TEST_F(Presence, SequenceCountsAndUpdateIsPublishedAtOnce) {
  Inbox<schema::ChannelAnnounce> seen;
  auto tracker = PresenceTracker::start(*subscriber_, {"lab", {"alice"}}, {});
  ASSERT_TRUE(tracker);
  auto sub = subscriber_->subscribe_announce({"lab"}, [&](const Channel&, schema::ChannelAnnounce a) { seen.push(std::move(a)); });
  ASSERT_TRUE(sub);
  sync_subscriber();
  schema::ChannelAnnounce a = announce_of("lab", "alice", 60000);  // no periodic repeat during the test
  a.sequence = 10;
  auto me = Announcer::start(*publisher_, a);
  ASSERT_TRUE(me) << me.error().message();
  ASSERT_TRUE(wait_until([&] { return seen.size() == 1; }));
  EXPECT_EQ(seen.snapshot()[0].sequence, 10u);

  a.avatar_id = "robot";
  ASSERT_TRUE(me->update(a));
  ASSERT_TRUE(wait_until([&] { return seen.size() == 2; }, 2000ms));
  EXPECT_EQ(seen.snapshot()[1].sequence, 11u);
  EXPECT_EQ(seen.snapshot()[1].avatar_id, "robot");
  EXPECT_EQ(me->current().sequence, 11u);
  ASSERT_TRUE(wait_until([&] { return tracker->find("alice") && tracker->find("alice")->announce.avatar_id == "robot"; }));

  schema::ChannelAnnounce other = a;
  other.user = "bob";
  auto refused = me->update(other);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().field(), "user");
  EXPECT_EQ(me->stats().published, 2u);
}

TEST_F(Presence, DestroyedAnnouncerIsGoneAfterGoneAfter) {
  Inbox<std::string> joined, left;
  auto tracker = PresenceTracker::start(*subscriber_, {"lab"},
                                        {.gone_after = 600ms,
                                         .on_join = [&](const schema::ChannelAnnounce& a) { joined.push(a.user); },
                                         .on_leave = [&](const schema::ChannelAnnounce& a) { left.push(a.user); }});
  ASSERT_TRUE(tracker);
  sync_subscriber();
  std::optional<Announcer> alice(Announcer::start(*publisher_, announce_of("lab", "alice")).value());
  auto bob = Announcer::start(*publisher_, announce_of("lab", "bob"));
  ASSERT_TRUE(bob);
  ASSERT_TRUE(wait_until([&] { return tracker->users().size() == 2; }, 1000ms));
  std::this_thread::sleep_for(700ms);  // longer than gone_after: the periodic announces keep both live
  EXPECT_EQ(tracker->users().size(), 2u);
  EXPECT_EQ(left.size(), 0u);

  alice.reset();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(tracker->find("alice"));  // last seen at most 400 ms ago
  ASSERT_TRUE(wait_until([&] { return left.size() == 1; }, 2000ms));
  const auto after = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(after, 400ms);
  EXPECT_LT(after, 600ms + 250ms + 400ms);  // gone_after + a check period + slack
  EXPECT_EQ(left.snapshot()[0], "alice");
  ASSERT_EQ(tracker->users().size(), 1u);
  EXPECT_EQ(tracker->users()[0].announce.user, "bob");
  EXPECT_EQ(joined.snapshot(), (std::vector<std::string>{"alice", "bob"}));

  // Back again: a fresh join.
  auto again = Announcer::start(*publisher_, announce_of("lab", "alice"));
  ASSERT_TRUE(again);
  ASSERT_TRUE(wait_until([&] { return joined.size() == 3; }, 1000ms));
  EXPECT_EQ(tracker->users().size(), 2u);
}

TEST_F(Presence, MalformedAnnouncesAreCountedNotTracked) {
  Inbox<Error> bad;
  auto tracker = PresenceTracker::start(*subscriber_, {"lab"}, {.subscribe = {.on_malformed = [&](const Error& e) { bad.push(e); }}});
  ASSERT_TRUE(tracker);
  sync_subscriber();
  ASSERT_TRUE(publisher_->publish("avateer.lab.mallory.announce", bytes_of("not a flatbuffer")));
  // A valid announce on another user's subject.
  auto forged = schema::encode_channel_announce(announce_of("lab", "alice"));
  ASSERT_TRUE(forged);
  ASSERT_TRUE(publisher_->publish("avateer.lab.mallory.announce", *forged));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return tracker->stats().malformed == 2; }));
  EXPECT_TRUE(tracker->users().empty());
  EXPECT_EQ(bad.size(), 2u);
}

TEST_F(Presence, WhoCollectsEveryLivePublisherOfTheRoom) {
  auto alice = Announcer::start(*publisher_, announce_of("A", "alice", 60000));
  auto bob = Announcer::start(*publisher_, announce_of("A", "bob", 60000));
  auto carol = Announcer::start(*publisher_, announce_of("B", "carol", 60000));
  ASSERT_TRUE(alice && bob && carol);
  sync_publisher();

  auto in_a = who(*subscriber_, "A", 300ms);
  ASSERT_TRUE(in_a) << in_a.error().message();
  ASSERT_EQ(in_a->announces.size(), 2u);
  EXPECT_EQ(in_a->announces[0].user, "alice");
  EXPECT_EQ(in_a->announces[1].user, "bob");
  EXPECT_EQ(in_a->malformed, 0u);
  auto in_b = who(*subscriber_, "B", 300ms);
  ASSERT_TRUE(in_b);
  ASSERT_EQ(in_b->announces.size(), 1u);
  EXPECT_EQ(in_b->announces[0].user, "carol");
  EXPECT_EQ(alice->stats().who_answered, 1u);
  EXPECT_EQ(carol->stats().who_answered, 1u);

  // A rogue responder: garbage, and a valid announce of another room. Both counted, neither kept.
  auto garbage = publisher_->serve("avateer.A._who", [](const MessageView&) { return bytes_of("garbage"); });
  auto foreign =
      publisher_->serve("avateer.A._who", [](const MessageView&) { return schema::encode_channel_announce(announce_of("B", "dave")).value(); });
  ASSERT_TRUE(garbage && foreign);
  sync_publisher();
  auto mixed = who(*subscriber_, "A", 300ms);
  ASSERT_TRUE(mixed);
  EXPECT_EQ(mixed->announces.size(), 2u);
  EXPECT_EQ(mixed->malformed, 2u);
}

TEST_F(Presence, WhoInAnEmptyRoomIsEmpty) {
  auto r = who(*subscriber_, "nobody_here", 200ms);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_TRUE(r->announces.empty());
  EXPECT_EQ(r->malformed, 0u);  // the server's no-responders notice is not a malformed reply
}

}  // namespace
}  // namespace avateer::net
