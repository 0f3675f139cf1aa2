// Channel subjects: building, parsing, patterns, filters, and hostile input. No network.
#include <gtest/gtest.h>

#include <random>

#include "avateer/net/channel.h"

namespace avateer::net {
namespace {

TEST(Channel, BuildsSubjectsForEveryStream) {
  EXPECT_EQ(channel_subject("lab", "alice", Stream::kBody).value(), "avateer.lab.alice.body");
  EXPECT_EQ(channel_subject("lab", "alice", Stream::kFace).value(), "avateer.lab.alice.face");
  EXPECT_EQ(channel_subject("lab", "alice", Stream::kTexture).value(), "avateer.lab.alice.texture");
  EXPECT_EQ(channel_subject("lab", "alice", Stream::kAnnounce).value(), "avateer.lab.alice.announce");
  EXPECT_EQ(channel_subject(Channel{"Room_1", "user-2", Stream::kFace}).value(), "avateer.Room_1.user-2.face");
}

TEST(Channel, StreamNamesRoundTrip) {
  for (Stream s : kAllStreams) EXPECT_EQ(parse_stream(to_string(s)), s);
  EXPECT_FALSE(parse_stream("Body"));
  EXPECT_FALSE(parse_stream(""));
  EXPECT_FALSE(parse_stream("bodyx"));
  EXPECT_FALSE(parse_stream("*"));
}

TEST(Channel, RejectsBadNames) {
  const std::string too_long(65, 'a');
  const std::string longest(64, 'z');
  EXPECT_TRUE(channel_subject(longest, longest, Stream::kAnnounce));
  const std::vector<std::string> bad = {"", too_long, "a.b", "*", ">", "a b", "tab\t", "caf\xc3\xa9", std::string("nul\0x", 5), "a/b", "a\nb"};
  for (const std::string& name : bad) {
    auto r = channel_subject(name, "alice", Stream::kBody);
    ASSERT_FALSE(r) << "room \"" << name << "\" was accepted";
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(r.error().field(), "room");
    auto u = channel_subject("lab", name, Stream::kBody);
    ASSERT_FALSE(u) << "user \"" << name << "\" was accepted";
    EXPECT_EQ(u.error().field(), "user");
  }
}

TEST(Channel, ParsesWhatItBuilds) {
  const std::vector<std::string> names = {"a", "lab", "Lab-1", "under_score", "0", std::string(64, 'Q'), "-", "_"};
  for (const std::string& room : names) {
    for (const std::string& user : names) {
      for (Stream s : kAllStreams) {
        const Channel c{room, user, s};
        const Result<Channel> back = parse_channel_subject(channel_subject(c).value());
        ASSERT_TRUE(back) << back.error().message();
        EXPECT_EQ(back.value(), c);
      }
    }
  }
}

TEST(Channel, RejectsHostileSubjects) {
  struct Case {
    std::string subject;
    std::string field;  // expected Error::field()
  };
  const std::vector<Case> cases = {
      {"", ""},
      {"avateer", ""},
      {"avateer.lab.alice", ""},
      {"avateer.lab.alice.body.extra", ""},
      {"avateer.lab.alice.body.", ""},
      {".avateer.lab.alice.body", ""},
      {"avateer..alice.body", "room"},
      {"avateer.lab..body", "user"},
      {"avateer.lab.alice.", "stream"},
      {"Avateer.lab.alice.body", "prefix"},
      {"avateerx.lab.alice.body", "prefix"},
      {"nats.lab.alice.body", "prefix"},
      {"avateer.*.alice.body", "room"},
      {"avateer.lab.*.body", "user"},
      {"avateer.lab.alice.*", "stream"},
      {"avateer.lab.alice.>", "stream"},
      {"avateer.>", ""},
      {"avateer.lab.alice.Body", "stream"},
      {"avateer.lab.al ice.body", "user"},
      {"avateer.lab.alice.body\n", "stream"},
      {"avateer.lab.alice.body\r\nPUB x 1", "stream"},
      {std::string("avateer.lab.ali\0ce.body", 23), "user"},
      {"avateer.l\xff"
       "b.alice.body",
       "room"},
      {"avateer." + std::string(65, 'r') + ".alice.body", "room"},
      {"avateer.lab." + std::string(65, 'u') + ".body", "user"},
  };
  for (const Case& c : cases) {
    const Result<Channel> r = parse_channel_subject(c.subject);
    ASSERT_FALSE(r) << "accepted \"" << printable_subject(c.subject) << "\"";
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(r.error().field(), c.field) << printable_subject(c.subject) << ": " << r.error().message();
    // The error quotes the subject safely: printable ASCII only, and short.
    for (char ch : r.error().source()) EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << r.error().message();
    EXPECT_LE(r.error().source().size(), 83u);
  }
}

TEST(Channel, RejectsHugeSubjectWithoutReadingIt) {
  const std::string huge = "avateer.lab.alice.body" + std::string(1 << 20, 'x');
  const Result<Channel> r = parse_channel_subject(huge);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find(std::to_string(huge.size()) + " bytes"), std::string::npos) << r.error().message();
  EXPECT_EQ(r.error().source().size(), 83u);  // 80 bytes and "..."
}

// Whatever random bytes parse_channel_subject accepts, it accepts only as a subject it would
// build itself, byte for byte.
TEST(Channel, RandomInputIsRejectedOrRoundTrips) {
  std::mt19937 rng(11);
  const std::string alphabet =
      "avteroblcifdxnu.*>_- \t\n\x01\xff"
      "AZ09";
  int accepted = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string s;
    if (trial % 2 == 0) s = "avateer.";  // half of them start plausibly
    const int n = static_cast<int>(rng() % 24);
    for (int i = 0; i < n; ++i) s.push_back(alphabet[rng() % alphabet.size()]);
    if (trial % 3 == 0) s += "." + std::string(to_string(kAllStreams[rng() % 4]));
    const Result<Channel> r = parse_channel_subject(s);
    if (!r) continue;
    ++accepted;
    EXPECT_EQ(channel_subject(r.value()).value(), s);
  }
  EXPECT_GT(accepted, 0);  // the generator does reach valid subjects
}

TEST(Channel, RoomAndUserPatterns) {
  EXPECT_EQ(room_pattern("lab").value(), "avateer.lab.*.*");
  EXPECT_EQ(room_pattern("lab", Stream::kFace).value(), "avateer.lab.*.face");
  EXPECT_EQ(user_pattern("lab", "alice").value(), "avateer.lab.alice.*");
  EXPECT_EQ(user_pattern("lab", "alice", Stream::kBody).value(), "avateer.lab.alice.body");
  EXPECT_FALSE(room_pattern("l.b"));
  EXPECT_FALSE(room_pattern("*"));
  EXPECT_FALSE(user_pattern("lab", ">"));
  EXPECT_EQ(user_pattern("lab", "a b").error().field(), "user");
}

TEST(Channel, FilterSubjects) {
  EXPECT_EQ(filter_subjects({"lab", {}}).value(), std::vector<std::string>{"avateer.lab.*.*"});
  EXPECT_EQ(filter_subjects({"lab", {}}, Stream::kBody).value(), std::vector<std::string>{"avateer.lab.*.body"});
  EXPECT_EQ(filter_subjects({"lab", {"bob", "alice", "bob"}}, Stream::kFace).value(),
            (std::vector<std::string>{"avateer.lab.bob.face", "avateer.lab.alice.face"}));
  EXPECT_EQ(filter_subjects({"lab", {"alice"}}).value(), std::vector<std::string>{"avateer.lab.alice.*"});
  const auto bad_user = filter_subjects({"lab", {"alice", "b.b"}});
  ASSERT_FALSE(bad_user);
  EXPECT_EQ(bad_user.error().field(), "users[1]");
  EXPECT_EQ(filter_subjects({"", {}}).error().field(), "room");
  ChannelFilter many{"lab", {}};
  for (std::size_t i = 0; i <= kMaxFilterUsers; ++i) many.users.push_back("u" + std::to_string(i));
  EXPECT_EQ(filter_subjects(many).error().field(), "users");
}

TEST(Channel, FilterMatches) {
  const ChannelFilter room{"lab", {}};
  const ChannelFilter chosen{"lab", {"alice", "carol"}};
  EXPECT_TRUE(room.matches({"lab", "anyone", Stream::kFace}));
  EXPECT_FALSE(room.matches({"lab2", "anyone", Stream::kFace}));
  EXPECT_TRUE(chosen.matches({"lab", "carol", Stream::kBody}));
  EXPECT_FALSE(chosen.matches({"lab", "bob", Stream::kBody}));
  EXPECT_FALSE(chosen.matches({"other", "alice", Stream::kBody}));
}

TEST(Channel, GenericSubjectRules) {
  EXPECT_TRUE(is_valid_subject("a", SubjectUse::kPublish));
  EXPECT_TRUE(is_valid_subject("avateer.lab.alice.body", SubjectUse::kPublish));
  EXPECT_TRUE(is_valid_subject("_INBOX.abc.123", SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject("", SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject("a..b", SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject(".a", SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject("a.", SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject("a b", SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject("a\tb", SubjectUse::kSubscribe));
  EXPECT_FALSE(is_valid_subject("a\r\nb", SubjectUse::kSubscribe));
  EXPECT_FALSE(is_valid_subject("a.*", SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject("a.>", SubjectUse::kPublish));
  EXPECT_TRUE(is_valid_subject("a.*", SubjectUse::kSubscribe));
  EXPECT_TRUE(is_valid_subject("a.*.c", SubjectUse::kSubscribe));
  EXPECT_TRUE(is_valid_subject("a.>", SubjectUse::kSubscribe));
  EXPECT_TRUE(is_valid_subject(">", SubjectUse::kSubscribe));
  EXPECT_FALSE(is_valid_subject("a.>.c", SubjectUse::kSubscribe));
  EXPECT_FALSE(is_valid_subject("a.b*", SubjectUse::kSubscribe));
  EXPECT_FALSE(is_valid_subject("a.>>", SubjectUse::kSubscribe));
  EXPECT_TRUE(is_valid_subject(std::string(kMaxSubjectBytes, 'x'), SubjectUse::kPublish));
  EXPECT_FALSE(is_valid_subject(std::string(kMaxSubjectBytes + 1, 'x'), SubjectUse::kPublish));
}

TEST(Channel, PrintableSubject) {
  EXPECT_EQ(printable_subject("avateer.lab.alice.body"), "avateer.lab.alice.body");
  EXPECT_EQ(printable_subject(std::string("a\0b\n\\", 5)), "a\\x00b\\x0a\\x5c");
  EXPECT_EQ(printable_subject(std::string(100, 'x')), std::string(80, 'x') + "...");
}

}  // namespace
}  // namespace avateer::net
