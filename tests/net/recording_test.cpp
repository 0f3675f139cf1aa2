// Recorder and replay() against a real nats-server: record two users' frames with known gaps,
// replay them into another room with their timing, faster, in a loop; refuse malformed input.
#include "avateer/net/recording.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/model_container.h"
#include "avateer/data_schema/recording.h"
#include "net_fixture.h"
#include "test_frames.h"
#include "testing.h"

namespace avateer::net::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using ::avateer::testing::ScratchDir;

// Timing tolerance: CI is a loaded 2-core machine.
constexpr std::int64_t kToleranceMs = 30;

std::int64_t ms(std::chrono::nanoseconds d) { return std::chrono::duration_cast<std::chrono::milliseconds>(d).count(); }
std::int64_t ms(std::int64_t ns) { return ns / 1'000'000; }

struct Received {
  std::string subject;
  std::vector<std::uint8_t> payload;
  Clock::time_point at;
};

// A raw subscription that keeps every message with its arrival time.
Result<Subscription> collect(Client& client, const std::string& pattern, Inbox<Received>& inbox) {
  return client.subscribe(pattern, [&inbox](const MessageView& m) {
    inbox.push({std::string(m.subject), std::vector<std::uint8_t>(m.data.begin(), m.data.end()), Clock::now()});
  });
}

struct Sent {
  std::string subject;
  std::vector<std::uint8_t> payload;
  int group;  // published at kGapsMs[group]
};

constexpr int kGapsMs[] = {0, 50, 120};

// Two users' body and face frames: at each gap, alice's body and bob's face, then bob's body
// and alice's face at the last one.
std::vector<Sent> frames_to_send() {
  std::vector<Sent> out;
  for (int g = 0; g < 3; ++g) {
    const auto seq = static_cast<std::uint64_t>(g + 1);
    out.push_back({"avateer.lab.alice.body", schema::encode_skeleton_frame(test_skeleton("alice", seq)).value(), g});
    out.push_back({"avateer.lab.bob.face", schema::encode_face_frame(test_face("bob", seq)).value(), g});
  }
  out.push_back({"avateer.lab.bob.body", schema::encode_skeleton_frame(test_skeleton("bob", 1)).value(), 2});
  out.push_back({"avateer.lab.alice.face", schema::encode_face_frame(test_face("alice", 1)).value(), 2});
  return out;
}

// A recording made in memory: one message at each offset (ms), on alice's body channel.
schema::Recording timed_recording(std::initializer_list<int> offsets_ms) {
  schema::Recording r;
  r.header.patterns = {"avateer.lab.*.*"};
  std::uint64_t seq = 1;
  for (int t : offsets_ms) {
    r.messages.push_back(
        {"avateer.lab.alice.body", std::int64_t{t} * 1'000'000, schema::encode_skeleton_frame(test_skeleton("alice", seq++)).value()});
  }
  return r;
}

class RecordingTest : public TwoClients {};

TEST_F(RecordingTest, RecordsTwoUsersAndReplaysThemIntoAnotherRoomWithTheirTiming) {
  ScratchDir dir;
  const fs::path file = dir / "session.avrec";
  auto rec = Recorder::start(*subscriber_, {room_pattern("lab").value()}, file);
  ASSERT_TRUE(rec) << rec.error().message();
  EXPECT_EQ(rec->header().patterns, std::vector<std::string>{"avateer.lab.*.*"});

  const std::vector<Sent> sent = frames_to_send();
  const Clock::time_point t0 = Clock::now();
  for (const Sent& s : sent) {
    std::this_thread::sleep_until(t0 + std::chrono::milliseconds(kGapsMs[s.group]));
    ASSERT_TRUE(publisher_->publish(s.subject, s.payload));
  }
  ASSERT_TRUE(publisher_->publish("avateer.elsewhere.alice.body", sent[0].payload));  // not recorded
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return rec->stats().messages == sent.size(); })) << rec->stats().messages;
  EXPECT_FALSE(fs::exists(file)) << "only the .partial file exists while recording";
  auto done = rec->stop();
  ASSERT_TRUE(done) << done.error().message();
  EXPECT_EQ(done->messages, sent.size());
  EXPECT_EQ(done->refused, 0u);
  EXPECT_FALSE(done->failed);

  auto recording = schema::read_recording(file);
  ASSERT_TRUE(recording) << recording.error().message();
  ASSERT_EQ(recording->messages.size(), sent.size());
  const auto& got = recording->messages;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(got[i].subject, sent[i].subject) << i;
    EXPECT_EQ(got[i].payload, sent[i].payload) << i;
    const std::int64_t expected_ms = kGapsMs[sent[i].group] - kGapsMs[sent[0].group];
    EXPECT_NEAR(ms(got[i].time_offset_ns - got[0].time_offset_ns), expected_ms, kToleranceMs) << i;
  }
  const auto wall = std::chrono::system_clock::now().time_since_epoch();
  EXPECT_NEAR(static_cast<double>(recording->header.start_wall_clock_ns), static_cast<double>(std::chrono::nanoseconds(wall).count()), 60e9);

  // Replay into "studio": the same payloads in the same order, the subjects moved, the timing kept.
  Inbox<Received> studio, lab;
  auto s1 = collect(*subscriber_, "avateer.studio.>", studio);
  auto s2 = collect(*subscriber_, "avateer.lab.>", lab);
  Inbox<std::string> bodies;
  auto typed = subscriber_->subscribe_body({"studio"}, [&](const Channel& ch, schema::SkeletonFrame f) { bodies.push(ch.user + ":" + f.user); });
  ASSERT_TRUE(s1 && s2 && typed);
  sync_subscriber();
  auto stats = replay(*publisher_, *recording, {.room = "studio"});
  ASSERT_TRUE(stats) << stats.error().message();
  EXPECT_EQ(stats->messages, sent.size());
  EXPECT_EQ(stats->passes, 1u);
  EXPECT_FALSE(stats->stopped);
  ASSERT_TRUE(wait_until([&] { return studio.size() == sent.size(); })) << studio.size();
  const auto arrived = studio.snapshot();
  for (std::size_t i = 0; i < sent.size(); ++i) {
    std::string moved = sent[i].subject;
    moved.replace(0, std::strlen("avateer.lab"), "avateer.studio");
    EXPECT_EQ(arrived[i].subject, moved) << i;
    EXPECT_EQ(arrived[i].payload, sent[i].payload) << i;
    EXPECT_NEAR(ms(arrived[i].at - arrived[0].at), ms(got[i].time_offset_ns - got[0].time_offset_ns), kToleranceMs) << i;
  }
  EXPECT_EQ(lab.size(), 0u) << "nothing replayed into the recorded room";
  ASSERT_TRUE(wait_until([&] { return bodies.size() == 4; }));
  EXPECT_EQ(typed->stats().malformed, 0u) << "the replayed frames pass the typed checks";
}

TEST_F(RecordingTest, ReplayAtDoubleSpeedHalvesTheDuration) {
  const schema::Recording r = timed_recording({0, 100, 240});
  Inbox<Received> inbox;
  auto sub = collect(*subscriber_, "avateer.lab.>", inbox);
  ASSERT_TRUE(sub);
  sync_subscriber();

  auto normal = replay(*publisher_, r);
  ASSERT_TRUE(normal) << normal.error().message();
  ASSERT_TRUE(wait_until([&] { return inbox.size() == 3; }));
  auto fast = replay(*publisher_, r, {.speed = 2.0});
  ASSERT_TRUE(fast) << fast.error().message();
  ASSERT_TRUE(wait_until([&] { return inbox.size() == 6; }));
  const auto got = inbox.snapshot();

  EXPECT_NEAR(ms(normal->elapsed), 240, kToleranceMs);
  EXPECT_NEAR(ms(fast->elapsed), 120, kToleranceMs);
  EXPECT_NEAR(ms(got[2].at - got[0].at), 240, kToleranceMs);
  EXPECT_NEAR(ms(got[5].at - got[3].at), 120, kToleranceMs);
  EXPECT_NEAR(ms(got[4].at - got[3].at), 50, kToleranceMs);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(got[i].payload, got[i + 3].payload);
}

TEST_F(RecordingTest, SkipLeadingSilenceStartsAtTheFirstMessage) {
  const schema::Recording r = timed_recording({200, 230});
  auto stats = replay(*publisher_, r, {.skip_leading_silence = true});
  ASSERT_TRUE(stats);
  EXPECT_NEAR(ms(stats->elapsed), 30, kToleranceMs);
}

TEST_F(RecordingTest, LoopsUntilStopped) {
  const schema::Recording r = timed_recording({0, 10});
  Inbox<Received> inbox;
  auto sub = collect(*subscriber_, "avateer.lab.>", inbox);
  ASSERT_TRUE(sub);
  sync_subscriber();
  std::optional<Result<ReplayStats>> result;
  std::jthread player([&](std::stop_token stop) { result.emplace(replay(*publisher_, r, {.loop = true, .stop = stop})); });
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 7; }));
  player.request_stop();
  player.join();
  ASSERT_TRUE(result.has_value());
  ASSERT_TRUE(*result) << result->error().message();
  const ReplayStats& stats = result->value();
  EXPECT_TRUE(stats.stopped);
  EXPECT_GE(stats.passes, 3u);
  EXPECT_GE(stats.messages, 7u);
  // Each pass lasts the last offset (10 ms): 7 messages need at least 3 passes, 30 ms.
  EXPECT_GE(ms(stats.elapsed), 25);

  auto no_stop = replay(*publisher_, r, {.loop = true});
  ASSERT_FALSE(no_stop);
  EXPECT_EQ(no_stop.error().field(), "loop");
}

TEST_F(RecordingTest, StopTokenInterruptsALongWait) {
  const schema::Recording r = timed_recording({0, 60'000});
  std::stop_source stop;
  std::optional<Result<ReplayStats>> result;
  const Clock::time_point t0 = Clock::now();
  std::jthread player([&] { result.emplace(replay(*publisher_, r, {.stop = stop.get_token()})); });
  std::this_thread::sleep_for(50ms);
  stop.request_stop();
  player.join();
  // Half the 60 s wait: the stop ended it (a behaviour; how fast is not asserted here).
  EXPECT_LT(ms(Clock::now() - t0), 30000) << "the wait for the 60 s message ends at the stop";
  ASSERT_TRUE(*result);
  EXPECT_TRUE(result->value().stopped);
  EXPECT_EQ(result->value().messages, 1u);
  EXPECT_EQ(result->value().passes, 0u);
}

TEST_F(RecordingTest, AnnouncesAreMovedToTheNewRoom) {
  schema::ChannelAnnounce a;
  a.user = "alice";
  a.room = "lab";
  a.streams = {schema::StreamKind::kBody};
  schema::Recording r;
  r.header.patterns = {"avateer.lab.>"};
  r.messages = {{"avateer.lab.alice.announce", 0, schema::encode_channel_announce(a).value()}};
  Inbox<std::string> rooms;
  auto sub =
      subscriber_->subscribe_announce({"studio"}, [&](const Channel& ch, schema::ChannelAnnounce got) { rooms.push(ch.room + "/" + got.room); });
  ASSERT_TRUE(sub);
  sync_subscriber();
  ASSERT_TRUE(replay(*publisher_, r, {.room = "studio"}));
  ASSERT_TRUE(wait_until([&] { return rooms.size() == 1; }));
  EXPECT_EQ(rooms.snapshot()[0], "studio/studio");
  EXPECT_EQ(sub->stats().malformed, 0u);
}

TEST_F(RecordingTest, ReplayRefusesWhatItCannotPublish) {
  schema::Recording r = timed_recording({0});
  auto bad_room = replay(*publisher_, r, {.room = "no room"});
  ASSERT_FALSE(bad_room);
  EXPECT_EQ(bad_room.error().kind(), ErrorKind::kInvalid);
  EXPECT_NE(bad_room.error().message().find("no room"), std::string::npos) << bad_room.error().message();

  schema::Recording other;
  other.header.patterns = {">"};
  other.messages = {{"avateer.lab.alice.body", 0, {}}, {"metrics.cpu", 5, {}}};
  auto unmovable = replay(*publisher_, other, {.room = "studio"});
  ASSERT_FALSE(unmovable);
  EXPECT_EQ(unmovable.error().field(), "messages[1].subject");
  EXPECT_NE(unmovable.error().what().find("metrics.cpu"), std::string::npos);
  EXPECT_TRUE(replay(*publisher_, other)) << "without a room, any subject replays as recorded";

  EXPECT_EQ(subject_in_room("avateer.lab.alice.body", "demo").value(), "avateer.demo.alice.body");
  EXPECT_EQ(subject_in_room("avateer.lab.presence", "demo").value(), "avateer.demo.presence");
  EXPECT_FALSE(subject_in_room("avateer.lab", "demo"));
  EXPECT_FALSE(subject_in_room("avateer.l.b.x", "de.mo"));
  EXPECT_FALSE(subject_in_room("other.lab.alice.body", "demo"));

  for (double speed : {0.0, -1.0, 1e9, std::nan("")}) {
    auto s = replay(*publisher_, r, {.speed = speed});
    ASSERT_FALSE(s) << speed;
    EXPECT_EQ(s.error().field(), "speed");
  }
  // A recording built in memory is validated before anything is sent.
  r.messages.push_back({"avateer.lab..body", 5, {}});
  auto invalid = replay(*publisher_, r);
  ASSERT_FALSE(invalid);
  EXPECT_EQ(invalid.error().field(), "messages[1].subject");
}

// A file whose subject is malformed (with correct checksums, so only the subject rule can catch
// it) is refused on read.
TEST_F(RecordingTest, MalformedSubjectIsRefusedOnRead) {
  schema::Recording r = timed_recording({0});
  auto bytes = schema::encode_recording(r).value();
  const std::string subject = r.messages[0].subject;
  const auto at = std::search(bytes.begin(), bytes.end(), subject.begin(), subject.end());
  ASSERT_NE(at, bytes.end());
  const auto start = static_cast<std::size_t>(at - bytes.begin());
  bytes[start + std::strlen("avateer.lab.")] = ' ';  // "avateer.lab. lice.body"
  const std::size_t body = subject.size() + r.messages[0].payload.size();
  const std::uint32_t crc = schema::crc32(std::span(bytes).subspan(start, body));
  std::memcpy(bytes.data() + start + body, &crc, 4);
  ScratchDir dir;
  ASSERT_TRUE(schema::write_file_atomic(dir / "bad.avrec", std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size())));
  auto read = schema::read_recording(dir / "bad.avrec");
  ASSERT_FALSE(read);
  EXPECT_EQ(read.error().kind(), ErrorKind::kInvalid) << read.error().message();
  EXPECT_EQ(read.error().field(), "records[0].subject");
  EXPECT_NE(read.error().message().find("bad.avrec"), std::string::npos);
  EXPECT_FALSE(schema::read_recording(dir / "bad.avrec", {.allow_truncated_tail = true})) << "damage is not truncation";
}

TEST_F(RecordingTest, RecorderLifecycle) {
  ScratchDir dir;
  {
    auto rec = Recorder::start(*subscriber_, {"avateer.lab.*.*"}, dir / "dropped.avrec");
    ASSERT_TRUE(rec);
    ASSERT_TRUE(publisher_->publish("avateer.lab.alice.body", std::vector<std::uint8_t>{1, 2, 3}));
    sync_publisher();
    ASSERT_TRUE(wait_until([&] { return rec->stats().messages == 1; }));
    EXPECT_EQ(rec->stats().bytes, 3u);
  }  // destroyed without stop(): abandoned
  EXPECT_TRUE(fs::is_empty(dir.path())) << "neither the recording nor its .partial file is left";

  auto rec = Recorder::start(*subscriber_, {"avateer.lab.>", "debug.*"}, dir / "r.avrec");
  ASSERT_TRUE(rec);
  ASSERT_TRUE(publisher_->publish("debug.x", std::vector<std::uint8_t>{}));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return rec->stats().messages == 1; }));
  Recorder moved = std::move(rec).value();
  auto stopped = moved.stop();
  ASSERT_TRUE(stopped) << stopped.error().message();
  EXPECT_EQ(stopped->messages, 1u);
  auto again = moved.stop();
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().kind(), ErrorKind::kInvalid);
  auto back = schema::read_recording(dir / "r.avrec");
  ASSERT_TRUE(back) << back.error().message();
  ASSERT_EQ(back->messages.size(), 1u);
  EXPECT_EQ(back->messages[0].subject, "debug.x");

  EXPECT_FALSE(Recorder::start(*subscriber_, {}, dir / "x.avrec"));
  auto bad = Recorder::start(*subscriber_, {"avateer..x"}, dir / "x.avrec");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "patterns[0]");
  EXPECT_FALSE(Recorder::start(*subscriber_, {">"}, dir / "no" / "such" / "x.avrec"));
  EXPECT_FALSE(fs::exists(dir / "x.avrec"));
}

// A message above schema::kMaxMessageBytes (the server here allows 16 MiB) is counted and
// reported, not recorded, and the recording goes on.
TEST_F(RecordingTest, RecorderRefusesOversizedMessages) {
  ScratchDir dir;
  Inbox<Error> refusals;
  auto rec = Recorder::start(*subscriber_, {"avateer.lab.*.*"}, dir / "r.avrec", {.on_refused = [&](const Error& e) { refusals.push(e); }});
  ASSERT_TRUE(rec);
  ASSERT_TRUE(publisher_->publish("avateer.lab.alice.texture", std::vector<std::uint8_t>(schema::kMaxMessageBytes + 1, 7)));
  ASSERT_TRUE(publisher_->publish("avateer.lab.alice.body", std::vector<std::uint8_t>{9}));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return rec->stats().messages == 1 && rec->stats().refused == 1; }));
  ASSERT_EQ(refusals.size(), 1u);
  EXPECT_EQ(refusals.snapshot()[0].kind(), ErrorKind::kTooLarge);
  auto done = rec->stop();
  ASSERT_TRUE(done);
  EXPECT_EQ(schema::read_recording(dir / "r.avrec").value().messages.size(), 1u);
}

}  // namespace
}  // namespace avateer::net::testing
