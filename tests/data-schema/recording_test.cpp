// The recording file format (data-schema/docs/recording.md): round trips, every validation rule,
// truncation and corruption, the streaming writer, and the fuzz seed corpus.
#include "avateer/data_schema/recording.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/model_container.h"
#include "fixtures.h"
#include "testing.h"

namespace avateer::schema {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

// Two users' body and face frames, 0, 50 and 120 ms apart, plus an announce.
Recording two_users() {
  Recording r;
  r.header.patterns = {"avateer.lab.*.*"};
  r.header.start_wall_clock_ns = 1'700'000'000'000'000'000;
  SkeletonFrame body = fixtures::skeleton();
  body.user = "alice";
  FaceFrame face = fixtures::face_frame(8, 120);
  face.user = "bob";
  ChannelAnnounce announce = fixtures::announce();
  announce.room = "lab";
  announce.user = "alice";
  r.messages = {
      {"avateer.lab.alice.announce", 0, encode_channel_announce(announce).value()},
      {"avateer.lab.alice.body", 0, encode_skeleton_frame(body).value()},
      {"avateer.lab.bob.face", 50'000'000, encode_face_frame(face).value()},
      {"avateer.lab.bob.face", 120'000'000, encode_face_frame(face).value()},
  };
  return r;
}

// Small: three short messages on arbitrary subjects, for byte-by-byte loops.
Recording small() {
  Recording r;
  r.header.patterns = {"avateer.lab.>", "debug.*"};
  r.header.start_wall_clock_ns = 42;
  r.messages = {
      {"avateer.lab.alice.body", 0, bytes_of("abc")},
      {"debug.x", 7, {}},
      {"avateer.lab.bob.face", 7, bytes_of("hello")},
  };
  return r;
}

std::vector<std::uint8_t> encoded(const Recording& r) { return encode_recording(r).value(); }

// The raw layout of docs/recording.md, written independently of the encoder, so that a test can
// make files the encoder refuses to make (bad subjects, wrong counts) with valid checksums.
struct RawFile {
  ByteWriter w;
  explicit RawFile(const std::vector<std::string>& patterns, std::int64_t start = 0, std::uint32_t version = 1,
                   std::string_view format = "avateer.recording") {
    static constexpr std::uint8_t kMagic[8] = {0x89, 'A', 'V', 'R', 0x0D, 0x0A, 0x1A, 0x0A};
    for (std::uint8_t b : kMagic) w.u8(b);
    w.u16(static_cast<std::uint16_t>(format.size()));
    for (char c : format) w.u8(static_cast<std::uint8_t>(c));
    w.u32(version);
    w.i64(start);
    w.u32(static_cast<std::uint32_t>(patterns.size()));
    for (const std::string& p : patterns) {
      w.u16(static_cast<std::uint16_t>(p.size()));
      for (char c : p) w.u8(static_cast<std::uint8_t>(c));
    }
    w.u32(crc32(w.bytes()));
  }
  void record(std::uint8_t kind, std::uint64_t value, std::string_view subject, std::string_view payload) {
    ByteWriter head;
    head.u8(kind);
    head.u64(value);
    head.u16(static_cast<std::uint16_t>(subject.size()));
    head.u32(static_cast<std::uint32_t>(payload.size()));
    head.u32(crc32(head.bytes()));
    for (std::uint8_t b : head.bytes()) w.u8(b);
    if (kind == 'E') return;
    std::vector<std::uint8_t> body = bytes_of(subject);
    body.insert(body.end(), payload.begin(), payload.end());
    for (std::uint8_t b : body) w.u8(b);
    w.u32(crc32(body));
  }
  void message(std::int64_t offset, std::string_view subject, std::string_view payload = "x") {
    record('M', static_cast<std::uint64_t>(offset), subject, payload);
  }
  void end(std::uint64_t count) { record('E', count, "", ""); }
  std::vector<std::uint8_t> bytes() const { return w.bytes(); }
};

// The error a decode gives, which must exist.
Error decode_error(const std::vector<std::uint8_t>& bytes, const ReadOptions& options = {}) {
  auto r = decode_recording(bytes, "raw.avrec", options);
  EXPECT_FALSE(r.ok()) << "decoded a file that should be refused";
  return r.ok() ? Error(ErrorKind::kIo, "", "", "unexpectedly decoded") : r.error();
}

TEST(Recording, RoundTripInMemoryAndThroughAFile) {
  const Recording r = two_users();
  auto back = decode_recording(encoded(r), "mem");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, r);
  EXPECT_FALSE(back->truncation.has_value());

  testing::ScratchDir dir;
  ASSERT_TRUE(write_recording(dir / "s.avrec", r));
  auto file = read_recording(dir / "s.avrec");
  ASSERT_TRUE(file) << file.error().message();
  EXPECT_EQ(*file, r);
  // The payloads are what was recorded, so they still decode as wire messages.
  EXPECT_TRUE(decode_skeleton_frame(file->messages[1].payload, file->messages[1].subject));
  EXPECT_TRUE(decode_face_frame(file->messages[2].payload, file->messages[2].subject));
}

TEST(Recording, NoMessagesAndEmptyPayloadsRoundTrip) {
  Recording r;
  r.header.patterns = {">"};
  EXPECT_EQ(decode_recording(encoded(r), "empty").value(), r);
  r.messages = {{"a", 0, {}}, {"b.c", 0, {}}};
  EXPECT_EQ(decode_recording(encoded(r), "empty-payloads").value(), r);
}

TEST(Recording, LayoutIsAsDocumented) {
  const std::vector<std::uint8_t> b = encoded(small());
  RawFile raw(small().header.patterns, 42);
  raw.message(0, "avateer.lab.alice.body", "abc");
  raw.message(7, "debug.x", "");
  raw.message(7, "avateer.lab.bob.face", "hello");
  raw.end(3);
  EXPECT_EQ(b, raw.bytes());
}

TEST(Recording, SubjectsAndPatternsFollowNatsRules) {
  EXPECT_TRUE(is_valid_recorded_subject("avateer.lab.alice.body"));
  EXPECT_TRUE(is_valid_recorded_subject("_INBOX.abc-1"));
  EXPECT_TRUE(is_valid_recorded_subject(std::string(1024, 'a')));
  for (std::string_view bad : {"", ".", "a.", ".a", "a..b", "a b", "a\tb", "a.*", "a.>", "a*", "x\x7f"}) {
    EXPECT_FALSE(is_valid_recorded_subject(bad)) << bad.size() << " bytes";
  }
  EXPECT_FALSE(is_valid_recorded_subject(std::string(1025, 'a')));
  EXPECT_TRUE(is_valid_recording_pattern("avateer.lab.*.*"));
  EXPECT_TRUE(is_valid_recording_pattern(">"));
  EXPECT_TRUE(is_valid_recording_pattern("avateer.>"));
  for (std::string_view bad : {"", "a.>.b", "a*.b", "a.**", "a..*"}) EXPECT_FALSE(is_valid_recording_pattern(bad)) << bad;

  EXPECT_TRUE(pattern_matches("avateer.lab.*.*", "avateer.lab.alice.body"));
  EXPECT_FALSE(pattern_matches("avateer.lab.*.*", "avateer.lab.alice"));
  EXPECT_FALSE(pattern_matches("avateer.lab.*.*", "avateer.lab.alice.body.x"));
  EXPECT_FALSE(pattern_matches("avateer.lab.*.*", "avateer.lab2.alice.body"));
  EXPECT_TRUE(pattern_matches("avateer.lab.>", "avateer.lab.alice.body"));
  EXPECT_TRUE(pattern_matches("avateer.lab.>", "avateer.lab.x"));
  EXPECT_FALSE(pattern_matches("avateer.lab.>", "avateer.lab"));
  EXPECT_TRUE(pattern_matches(">", "a"));
  EXPECT_TRUE(pattern_matches("a", "a"));
  EXPECT_FALSE(pattern_matches("a", "a.b"));
  EXPECT_FALSE(pattern_matches("a.b", "a"));
  EXPECT_TRUE(pattern_matches("*.b.*", "a.b.c"));
}

// Each rule, broken once: validate() and the encoder refuse it, naming the field.
TEST(Recording, EveryValidationRuleNamesItsField) {
  struct Case {
    const char* what;
    void (*damage)(Recording&);
    ErrorKind kind;
    const char* field;
  };
  const Case cases[] = {
      {"no patterns", [](Recording& r) { r.header.patterns.clear(); }, ErrorKind::kInvalid, "patterns"},
      {"257 patterns", [](Recording& r) { r.header.patterns.assign(257, ">"); }, ErrorKind::kTooLarge, "patterns"},
      {"bad pattern", [](Recording& r) { r.header.patterns.push_back("a..b"); }, ErrorKind::kInvalid, "patterns[1]"},
      {"long pattern", [](Recording& r) { r.header.patterns[0] = std::string(1025, 'p'); }, ErrorKind::kTooLarge, "patterns[0]"},
      {"negative start", [](Recording& r) { r.header.start_wall_clock_ns = -1; }, ErrorKind::kInvalid, "start_wall_clock_ns"},
      {"empty subject", [](Recording& r) { r.messages[1].subject = ""; }, ErrorKind::kInvalid, "messages[1].subject"},
      {"wildcard subject", [](Recording& r) { r.messages[1].subject = "avateer.lab.*.body"; }, ErrorKind::kInvalid, "messages[1].subject"},
      {"space in subject", [](Recording& r) { r.messages[2].subject = "avateer.lab.bob .face"; }, ErrorKind::kInvalid, "messages[2].subject"},
      {"long subject", [](Recording& r) { r.messages[0].subject = "avateer.lab." + std::string(1020, 'u'); }, ErrorKind::kTooLarge,
       "messages[0].subject"},
      {"unmatched subject", [](Recording& r) { r.messages[3].subject = "avateer.other.bob.face"; }, ErrorKind::kInvalid, "messages[3].subject"},
      {"negative offset", [](Recording& r) { r.messages[0].time_offset_ns = -5; }, ErrorKind::kInvalid, "messages[0].time_offset_ns"},
      {"decreasing offset", [](Recording& r) { r.messages[3].time_offset_ns = 49'999'999; }, ErrorKind::kInvalid, "messages[3].time_offset_ns"},
      {"huge payload", [](Recording& r) { r.messages[2].payload.assign(kMaxMessageBytes + 1, 0); }, ErrorKind::kTooLarge, "messages[2].payload"},
  };
  ASSERT_TRUE(validate(two_users()));
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Recording r = two_users();
    c.damage(r);
    Status s = validate(r);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().kind(), c.kind) << s.error().message();
    EXPECT_EQ(s.error().field(), c.field) << s.error().message();
    EXPECT_EQ(s.error().source(), "recording");
    auto e = encode_recording(r);
    ASSERT_FALSE(e);
    EXPECT_EQ(e.error().field(), c.field);
    testing::ScratchDir dir;
    Status w = write_recording(dir / "bad.avrec", r);
    ASSERT_FALSE(w);
    EXPECT_EQ(w.error().source(), (dir / "bad.avrec").string());
    EXPECT_FALSE(fs::exists(dir / "bad.avrec"));
  }
}

// The same rules, met by the reader in files with valid checksums.
TEST(Recording, ReaderChecksEveryField) {
  {
    RawFile f({"avateer.lab.*.*"});
    f.message(0, "avateer.lab.alice.body");
    f.message(10, "avateer.lab.ali ce.body");
    f.end(2);
    Error e = decode_error(f.bytes());
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_EQ(e.field(), "records[1].subject");
    EXPECT_NE(e.message().find("raw.avrec"), std::string::npos);
    EXPECT_NE(e.message().find("ali ce"), std::string::npos) << e.message();
  }
  {
    RawFile f({"avateer.lab.*.*"});
    f.message(0, "avateer.lab.alice.body");
    f.message(10, "avateer.zoo.alice.body");
    f.end(2);
    EXPECT_EQ(decode_error(f.bytes()).field(), "records[1].subject");
  }
  {
    RawFile f({"a"});
    f.message(10, "a");
    f.message(9, "a");
    f.end(2);
    EXPECT_EQ(decode_error(f.bytes()).field(), "records[1].time_offset_ns");
  }
  {
    RawFile f({"a"});
    f.message(-1, "a");
    f.end(1);
    EXPECT_EQ(decode_error(f.bytes()).field(), "records[0].time_offset_ns");
  }
  {
    RawFile f({"a"});
    f.message(0, "a");
    f.end(2);
    Error e = decode_error(f.bytes());
    EXPECT_EQ(e.field(), "records[1].message_count");
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  }
  {
    RawFile f({"a"});
    f.record('X', 0, "a", "x");
    EXPECT_EQ(decode_error(f.bytes()).field(), "records[0].kind");
  }
  {
    RawFile f({"a"});
    f.record('M', 0, "", "x");
    EXPECT_EQ(decode_error(f.bytes()).field(), "records[0].subject");
  }
  {
    RawFile f({"a"});
    f.end(0);
    auto b = f.bytes();
    b.push_back(0);
    Error e = decode_error(b);
    EXPECT_EQ(e.field(), "end");
    EXPECT_EQ(e.kind(), ErrorKind::kParse);
  }
  {
    RawFile f({}, 0);
    f.end(0);
    EXPECT_EQ(decode_error(f.bytes()).field(), "patterns");
  }
  {
    RawFile f({"a"}, -3);
    f.end(0);
    EXPECT_EQ(decode_error(f.bytes()).field(), "start_wall_clock_ns");
  }
  {
    RawFile f({"a.*.>"});
    f.end(0);
    EXPECT_TRUE(decode_recording(f.bytes(), "ok"));
  }
  {
    RawFile f({"a.>.b"});
    f.end(0);
    EXPECT_EQ(decode_error(f.bytes()).field(), "patterns[0]");
  }
}

TEST(Recording, OversizedLengthsAreRefusedBeforeAllocating) {
  RawFile f({"a"});
  // A payload length above 8 MiB, with a valid head checksum and almost no bytes behind it.
  ByteWriter head;
  head.u8('M');
  head.u64(0);
  head.u16(1);
  head.u32(static_cast<std::uint32_t>(kMaxMessageBytes + 1));
  head.u32(crc32(head.bytes()));
  auto b = f.bytes();
  b.insert(b.end(), head.bytes().begin(), head.bytes().end());
  Error e = decode_error(b);
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  EXPECT_EQ(e.field(), "records[0].payload");

  RawFile g({"a"});
  g.record('M', 0, std::string(1025, 'a'), "");
  EXPECT_EQ(decode_error(g.bytes()).kind(), ErrorKind::kTooLarge);

  testing::ScratchDir dir;
  ASSERT_TRUE(write_recording(dir / "big.avrec", two_users()));
  auto r = read_recording(dir / "big.avrec", {.max_file_bytes = 100});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kTooLarge);
}

TEST(Recording, WrongMagicFormatOrVersion) {
  auto b = encoded(small());
  auto m = b;
  m[1] = 'X';
  EXPECT_EQ(decode_error(m).field(), "magic");
  EXPECT_EQ(decode_error(bytes_of("{\"format\": \"avateer.recording\"}")).field(), "magic");
  // A model container is not a recording.
  EXPECT_EQ(decode_error(encode_container(fixtures::container()).value()).field(), "magic");

  RawFile v2({"a"}, 0, 2);
  v2.end(0);
  Error e = decode_error(v2.bytes());
  EXPECT_EQ(e.kind(), ErrorKind::kVersion);
  EXPECT_EQ(e.field(), "version");
  EXPECT_NE(e.what().find("found 2"), std::string::npos) << e.message();

  RawFile other({"a"}, 0, 1, "avateer.recordinG");
  other.end(0);
  EXPECT_EQ(decode_error(other.bytes()).kind(), ErrorKind::kVersion);
  EXPECT_EQ(decode_error(other.bytes()).field(), "format");
}

TEST(Recording, EveryTruncationIsAnError) {
  const Recording r = small();
  const auto bytes = encoded(r);
  const std::size_t header_bytes = 8 + 2 + 17 + 4 + 8 + 4 + (2 + 13) + (2 + 7) + 4;
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE("cut to " + std::to_string(n) + " of " + std::to_string(bytes.size()) + " bytes");
    const std::span<const std::uint8_t> cut(bytes.data(), n);
    auto strict = decode_recording(cut, "cut.avrec");
    ASSERT_FALSE(strict);
    EXPECT_EQ(strict.error().kind(), ErrorKind::kParse) << strict.error().message();
    EXPECT_NE(strict.error().what().find("truncated"), std::string::npos) << strict.error().message();
    EXPECT_EQ(strict.error().source(), "cut.avrec");

    auto salvaged = decode_recording(cut, "cut.avrec", {.allow_truncated_tail = true});
    if (n < header_bytes) {
      ASSERT_FALSE(salvaged) << "a file cut inside its header has nothing to salvage";
      continue;
    }
    ASSERT_TRUE(salvaged) << salvaged.error().message();
    ASSERT_TRUE(salvaged->truncation.has_value());
    EXPECT_EQ(*salvaged->truncation, strict.error());
    EXPECT_EQ(salvaged->header, r.header);
    const auto& got = salvaged->messages;
    ASSERT_LE(got.size(), r.messages.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], r.messages[i]);
    // The field names the first record that is missing.
    EXPECT_EQ(salvaged->truncation->field(), "records[" + std::to_string(got.size()) + "]");
  }
  // The whole file minus its end record: every message, and the truncation noted.
  auto no_end = decode_recording(std::span(bytes.data(), bytes.size() - 19), "no-end", {.allow_truncated_tail = true});
  ASSERT_TRUE(no_end);
  EXPECT_EQ(no_end->messages, r.messages);
  EXPECT_NE(no_end->truncation->what().find("without an end record"), std::string::npos);
}

TEST(Recording, EverySingleByteCorruptionIsCaught) {
  const auto bytes = encoded(small());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    auto damaged = bytes;
    damaged[i] ^= 0x5a;
    EXPECT_FALSE(decode_recording(damaged, "damaged.avrec")) << "byte " << i;
    // Damage is never mistaken for a forgivable truncation.
    EXPECT_FALSE(decode_recording(damaged, "damaged.avrec", {.allow_truncated_tail = true})) << "byte " << i;
  }
}

TEST(Recording, ChecksumErrorsNameTheRecordAndField) {
  const Recording r = small();
  const auto bytes = encoded(r);
  // The last byte of the third message's payload sits just before its crc32 and the end record.
  auto payload = bytes;
  payload[bytes.size() - 19 - 4 - 1] ^= 1;
  Error e = decode_error(payload);
  EXPECT_EQ(e.kind(), ErrorKind::kChecksum);
  EXPECT_EQ(e.field(), "records[2].crc32");
  EXPECT_NE(e.message().find("raw.avrec"), std::string::npos);

  // The first record's head follows the header; its second byte is the time offset.
  const std::size_t header_bytes = bytes.size() - (19 + 22 + 3 + 4) - (19 + 7 + 4) - (19 + 20 + 5 + 4) - 19;
  auto head = bytes;
  head[header_bytes + 1] ^= 1;
  e = decode_error(head);
  EXPECT_EQ(e.kind(), ErrorKind::kChecksum);
  EXPECT_EQ(e.field(), "records[0].head_crc32");

  auto start = bytes;
  start[8 + 2 + 17 + 4] ^= 1;  // start_wall_clock_ns
  e = decode_error(start);
  EXPECT_EQ(e.kind(), ErrorKind::kChecksum);
  EXPECT_EQ(e.field(), "header_crc32");

  auto end = bytes;
  end[bytes.size() - 18] ^= 1;  // the end record's count
  EXPECT_EQ(decode_error(end).field(), "records[3].head_crc32");
}

TEST(RecordingWriter, FinishRenamesIntoPlace) {
  testing::ScratchDir dir;
  const Recording r = two_users();
  auto w = RecordingWriter::create(dir / "live.avrec", r.header);
  ASSERT_TRUE(w) << w.error().message();
  EXPECT_TRUE(w->is_open());
  EXPECT_EQ(w->temp_path().parent_path(), dir.path());
  EXPECT_TRUE(fs::exists(w->temp_path()));
  for (const RecordedMessage& m : r.messages) ASSERT_TRUE(w->append(m));
  EXPECT_EQ(w->messages(), r.messages.size());
  EXPECT_FALSE(fs::exists(dir / "live.avrec")) << "a half-written recording never sits at the final path";

  // While it runs, the partial file reads as truncated, and salvages to what was appended.
  auto partial = read_recording(w->temp_path());
  ASSERT_FALSE(partial);
  EXPECT_EQ(partial.error().kind(), ErrorKind::kParse);
  auto salvaged = read_recording(w->temp_path(), {.allow_truncated_tail = true});
  ASSERT_TRUE(salvaged) << salvaged.error().message();
  EXPECT_EQ(salvaged->messages, r.messages);

  const fs::path temp = w->temp_path();
  ASSERT_TRUE(w->finish());
  EXPECT_FALSE(w->is_open());
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(w->file_bytes(), fs::file_size(dir / "live.avrec"));
  auto back = read_recording(dir / "live.avrec");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, r);
  // The same bytes as the one-shot encoder.
  const auto one_shot = encoded(r);
  EXPECT_EQ(read_file(dir / "live.avrec", 1 << 20).value(), std::string(one_shot.begin(), one_shot.end()));

  // Closed now.
  EXPECT_FALSE(w->append(r.messages[0]));
  EXPECT_FALSE(w->finish());
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u) << "no temporary file left behind";
}

TEST(RecordingWriter, FinishReplacesAnOldRecording) {
  testing::ScratchDir dir;
  ASSERT_TRUE(write_recording(dir / "r.avrec", two_users()));
  auto w = RecordingWriter::create(dir / "r.avrec", small().header);
  ASSERT_TRUE(w);
  EXPECT_EQ(read_recording(dir / "r.avrec").value(), two_users()) << "the old file stays until finish()";
  ASSERT_TRUE(w->finish());
  auto back = read_recording(dir / "r.avrec");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->header, small().header);
  EXPECT_TRUE(back->messages.empty());
}

TEST(RecordingWriter, AbandonAndDestructionLeaveNothing) {
  testing::ScratchDir dir;
  fs::path temp;
  {
    auto w = RecordingWriter::create(dir / "a.avrec", small().header);
    ASSERT_TRUE(w);
    ASSERT_TRUE(w->append(small().messages[0]));
    temp = w->temp_path();
    w->abandon();
    EXPECT_FALSE(w->is_open());
    EXPECT_FALSE(fs::exists(temp));
    w->abandon();  // idempotent
    EXPECT_FALSE(w->append(small().messages[0]));
  }
  {
    auto w = RecordingWriter::create(dir / "b.avrec", small().header);
    ASSERT_TRUE(w);
    ASSERT_TRUE(w->append(small().messages[0]));
    temp = w->temp_path();
    RecordingWriter moved = std::move(w).value();
    EXPECT_TRUE(moved.is_open());
    EXPECT_TRUE(fs::exists(temp));
  }  // destroyed unfinished: abandoned
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(RecordingWriter, RefusedMessagesLeaveTheWriterUsable) {
  testing::ScratchDir dir;
  auto w = RecordingWriter::create(dir / "r.avrec", small().header);
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->append("debug.a", 100, bytes_of("1")));
  Status bad = w->append("debug.a b", 200, {});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "records[1].subject");
  EXPECT_EQ(bad.error().source(), (dir / "r.avrec").string());
  EXPECT_EQ(w->append("nowhere.x", 200, {}).error().field(), "records[1].subject");
  EXPECT_EQ(w->append("debug.a", 99, {}).error().field(), "records[1].time_offset_ns");
  const std::vector<std::uint8_t> huge(kMaxMessageBytes + 1, 0);
  EXPECT_EQ(w->append("debug.a", 200, huge).error().kind(), ErrorKind::kTooLarge);
  ASSERT_TRUE(w->append("debug.b", 100, bytes_of("2")));
  ASSERT_TRUE(w->finish());
  auto back = read_recording(dir / "r.avrec");
  ASSERT_TRUE(back) << back.error().message();
  ASSERT_EQ(back->messages.size(), 2u);
  EXPECT_EQ(back->messages[1].subject, "debug.b");
}

TEST(RecordingWriter, CreateFailures) {
  testing::ScratchDir dir;
  auto missing = RecordingWriter::create(dir / "no" / "such" / "r.avrec", small().header);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  RecordingHeader bad;
  auto invalid = RecordingWriter::create(dir / "r.avrec", bad);
  ASSERT_FALSE(invalid);
  EXPECT_EQ(invalid.error().field(), "patterns");
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

// Writes the seed corpus when AVATEER_WRITE_SEED_CORPUS=1 (then commit fuzz/corpus/recording/);
// otherwise checks the committed files: they decode and re-encode to the same bytes, and the
// truncated one is refused (and salvaged when allowed).
TEST(Recording, SeedCorpus) {
  const fs::path dir = testing::source_root() / "fuzz" / "corpus" / "recording";
  Recording wildcard;
  wildcard.header.patterns = {">", "avateer.*.*.announce"};
  wildcard.header.start_wall_clock_ns = 5;
  wildcard.messages = {{"_INBOX.x1", 0, {}}, {"avateer.lab.alice.announce", 3, bytes_of("not flatbuffers")}};
  Recording empty;
  empty.header.patterns = {"avateer.lab.alice.*", "avateer.lab.bob.*"};
  const auto users = encoded(two_users());
  const std::vector<std::pair<std::string, std::vector<std::uint8_t>>> files = {
      {"two_users.avrec", users},
      {"small.avrec", encoded(small())},
      {"wildcard.avrec", encoded(wildcard)},
      {"empty.avrec", encoded(empty)},
      {"truncated.avrec", std::vector<std::uint8_t>(users.begin(), users.begin() + static_cast<std::ptrdiff_t>(users.size() * 3 / 5))},
  };
  if (const char* w = std::getenv("AVATEER_WRITE_SEED_CORPUS"); w && std::string(w) == "1") {
    fs::create_directories(dir);
    for (const auto& [name, bytes] : files) {
      ASSERT_TRUE(write_file_atomic(dir / name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size())));
    }
    return;
  }
  for (const auto& [name, expected] : files) {
    SCOPED_TRACE(name);
    auto r = read_recording(dir / name);
    if (name == "truncated.avrec") {
      ASSERT_FALSE(r);
      EXPECT_EQ(r.error().kind(), ErrorKind::kParse) << r.error().message() << " (regenerate: AVATEER_WRITE_SEED_CORPUS=1)";
      auto salvaged = read_recording(dir / name, {.allow_truncated_tail = true});
      ASSERT_TRUE(salvaged) << salvaged.error().message();
      EXPECT_FALSE(salvaged->messages.empty());
      continue;
    }
    ASSERT_TRUE(r) << r.error().message() << " (regenerate: AVATEER_WRITE_SEED_CORPUS=1)";
    // The file's own bytes, not `expected`: the FaceFrame payloads inside were encoded by whichever
    // compiler wrote the seeds, and their float rounding may differ between g++ and clang builds.
    auto bytes = read_file(dir / name, 1 << 20);
    ASSERT_TRUE(bytes) << bytes.error().message();
    EXPECT_EQ(encoded(*r), std::vector<std::uint8_t>(bytes->begin(), bytes->end())) << "a decode and re-encode changed the file";
    // And it still holds what the test writes (subjects and times; payload bytes may differ).
    const Recording want = decode_recording(expected, "expected").value();
    ASSERT_EQ(r->messages.size(), want.messages.size()) << "regenerate: AVATEER_WRITE_SEED_CORPUS=1";
    for (std::size_t i = 0; i < want.messages.size(); ++i) {
      EXPECT_EQ(r->messages[i].subject, want.messages[i].subject);
      EXPECT_EQ(r->messages[i].time_offset_ns, want.messages[i].time_offset_ns);
    }
    EXPECT_LT(expected.size(), 8000u) << "seed files stay small";
  }
}

}  // namespace
}  // namespace avateer::schema
