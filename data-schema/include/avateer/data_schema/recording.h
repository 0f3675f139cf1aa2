// avateer/data_schema/recording.h — recordings of NATS messages, with their timing, in one file.
//
// A recording holds the raw messages a recorder received on a set of subscription patterns:
// each message's subject, its payload bytes exactly as published, and when it arrived, in
// nanoseconds after the recording started. It serves tests, demos and debugging: record a
// session once (net/recording.h: Recorder), replay it with the original timing (net::replay).
// The payloads are not decoded here: a recording may hold any message, even a malformed one,
// which is what makes it useful for debugging receivers.
//
// On disk (`.avrec`, version 1; full layout and rules in data-schema/docs/recording.md):
//   header   magic 89 'A' 'V' 'R' 0D 0A 1A 0A, format "avateer.recording", version u32 = 1,
//            start_wall_clock_ns, the subscription patterns, header CRC-32
//   records  one per message: kind 'M', time_offset_ns, subject and payload lengths, a CRC-32 of
//            those (the record head), then subject, payload and a CRC-32 of both
//   end      kind 'E' and the message count, with a CRC-32; nothing after it
// All integers little-endian. The end record is what tells a finished recording from one whose
// recorder was killed: a file without it is truncated.
//
//   Recording r;
//   r.header.patterns = {"avateer.lab.*.*"};
//   r.messages.push_back({"avateer.lab.alice.body", 0, bytes});
//   Status s = write_recording("session.avrec", r);            // validates, then atomic write
//   Result<Recording> back = read_recording("session.avrec");  // back.value() == r
//
//   Result<RecordingWriter> w = RecordingWriter::create("live.avrec", header);  // streaming
//   w->append(subject, offset_ns, payload);  ...                // "live.avrec.<pid>-<n>.partial"
//   Status done = w->finish();                                  // renamed to live.avrec
//
// Validation (validate(), every writer, every reader): 1..256 patterns, each a NATS subscription
// pattern; start_wall_clock_ns >= 0; each subject a literal NATS subject of 1..1024 bytes matching
// at least one pattern; time offsets >= 0 and non-decreasing; payloads at most
// kMaxMessageBytes (wire.h). Errors name the file (or "recording") and the field:
// `patterns[2]`, `messages[7].subject` (validate), `records[7].crc32` (readers; record i holds
// messages[i]).
//
// Thread safety: free functions are pure or touch only the files named; RecordingWriter is not
// thread-safe (one thread, or a lock: net's Recorder holds one).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/model_container.h"  // ByteWriter
#include "avateer/data_schema/names.h"
#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::string_view kRecordingFormat = "avateer.recording";
inline constexpr std::uint32_t kRecordingVersion = 1;
// The longest subject or pattern stored (the same limit as net::kMaxSubjectBytes).
inline constexpr std::size_t kMaxRecordedSubjectBytes = kMaxNatsSubjectBytes;
// The most subscription patterns one recording names.
inline constexpr std::size_t kMaxRecordingPatterns = 256;
// The largest file read_recording() reads by default (it reads the whole file into memory).
// The latest a message may come after the start, in ns (11.6 days): replay's clock arithmetic
// stays far from overflow at any speed it accepts.
inline constexpr std::int64_t kMaxRecordingOffsetNs = 1'000'000'000'000'000;
inline constexpr std::uint64_t kDefaultMaxRecordingFileBytes = std::uint64_t{2} << 30;  // 2 GiB

struct RecordingHeader {
  // The subscription patterns the recorder listened to, e.g. "avateer.lab.*.*" or
  // "avateer.lab.alice.*" (NATS wildcards: '*' one token, '>' the rest). Every recorded subject
  // matches at least one of them.
  std::vector<std::string> patterns;
  // Wall-clock time when the recording started, in nanoseconds since the Unix epoch (>= 0).
  // Message times are offsets from this instant, on the recorder's monotonic clock.
  std::int64_t start_wall_clock_ns = 0;
  bool operator==(const RecordingHeader&) const = default;
};

struct RecordedMessage {
  std::string subject;                // the literal subject it arrived on
  std::int64_t time_offset_ns = 0;    // arrival, ns after the start (monotonic clock), >= 0
  std::vector<std::uint8_t> payload;  // the bytes as published, at most kMaxMessageBytes
  bool operator==(const RecordedMessage&) const = default;
};

struct Recording {
  RecordingHeader header;
  std::vector<RecordedMessage> messages;  // in arrival order (time offsets non-decreasing)
  // Set only by a read with ReadOptions::allow_truncated_tail that met a truncated file (a
  // recorder killed mid-write): the error a strict read gives (kind kParse, field "records[i]").
  // `messages` then holds every complete record before the cut. Writers ignore it: what they
  // write is always complete.
  std::optional<Error> truncation;
  bool operator==(const Recording&) const = default;
};

struct ReadOptions {
  // Accept a file that ends early — inside a record or between records, before the end record —
  // and return the complete records before the cut, with Recording::truncation set. Only running
  // out of bytes is forgiven: a damaged record (bad checksum, invalid field) is an error whatever
  // this says, and so is a file cut inside its header.
  bool allow_truncated_tail = false;
  // read_recording(): larger files are refused (kTooLarge) before they are read.
  std::uint64_t max_file_bytes = kDefaultMaxRecordingFileBytes;
};

// Whether `subject` is a literal NATS subject as stored here: 1..kMaxRecordedSubjectBytes bytes,
// non-empty '.'-separated tokens, no white space, control bytes (<= 0x20, 0x7f) or wildcards.
// Every channel subject (avateer.<room>.<user>.<stream>) is one. The rule is names.h's
// is_valid_nats_subject(s, false), which net/ uses too.
bool is_valid_recorded_subject(std::string_view subject);
// Whether `pattern` is a NATS subscription pattern: as above, but a token may be '*', and the
// last token may be '>'.
bool is_valid_recording_pattern(std::string_view pattern);
// Whether a literal subject matches a pattern by the NATS rules: '*' matches one token, a final
// '>' one or more. Both are assumed valid.
bool pattern_matches(std::string_view pattern, std::string_view subject);

// Checks every rule listed at the top. Fails (kInvalid; kTooLarge for a payload) naming the first
// bad field ("recording" as the source).
Status validate(const Recording& r);

// The file's bytes. Validates first (refuses what a reader would refuse).
Result<std::vector<std::uint8_t>> encode_recording(const Recording& r);
// Parses and checks a whole recording: magic, format and version (kVersion), header checksum,
// every record's head and body checksums (kChecksum), every field, the end record's count, and
// no bytes after it. A file cut short is kParse, "truncated", naming the record (unless
// options.allow_truncated_tail). `source` names the input in errors.
Result<Recording> decode_recording(std::span<const std::uint8_t> bytes, const std::string& source, const ReadOptions& options = {});

// encode_recording() then write_file_atomic() (files.h).
Status write_recording(const std::filesystem::path& path, const Recording& r);
// read_file() (refusing files above options.max_file_bytes) then decode_recording().
Result<Recording> read_recording(const std::filesystem::path& path, const ReadOptions& options = {});

// Writes a recording message by message, as they arrive, so that a long session never sits in
// memory. The bytes go to a temporary file beside the target ("<name>.<pid>-<n>.partial"), one
// write() per record; finish() appends the end record, flushes to disk and renames the file into
// place. So a half-written recording never sits at the final path: a recorder that is killed
// leaves the .partial file, which read_recording(..., {.allow_truncated_tail = true}) salvages.
//
// Lifecycle: create() -> append()* -> finish() or abandon(). Destroying a writer that has not
// finished abandons it (the temporary file is removed). Movable, not copyable.
// Errors: append() refuses a message that breaks a rule (kInvalid / kTooLarge) without writing
// anything, and the writer stays usable. An I/O error (e.g. a full disk) breaks the writer: that
// call and every later append() and finish() return it, and only abandon() remains useful.
// After finish() or abandon(), append() and finish() fail (kInvalid, "closed").
class RecordingWriter {
 public:
  // Validates the header, creates the temporary file (O_EXCL, mode 0644) in path's folder and
  // writes the header. Fails (kInvalid) on a bad header, (kIo) when the folder is not writable.
  static Result<RecordingWriter> create(const std::filesystem::path& path, const RecordingHeader& header);

  RecordingWriter(RecordingWriter&& other) noexcept;
  RecordingWriter& operator=(RecordingWriter&& other) noexcept;  // abandons this one first
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  ~RecordingWriter();  // abandon() unless finished

  // Appends one message. `subject` must be valid and match a header pattern, `time_offset_ns`
  // >= 0 and >= the previous message's, `payload` at most kMaxMessageBytes. The record is
  // encoded into a reused buffer (no allocation once it is large enough) and written at once.
  Status append(std::string_view subject, std::int64_t time_offset_ns, std::span<const std::uint8_t> payload);
  Status append(const RecordedMessage& m) { return append(m.subject, m.time_offset_ns, m.payload); }

  // Writes the end record, fsyncs, closes and renames the temporary file to path(). On failure
  // the temporary file is removed and nothing is left at path() by this writer.
  Status finish();
  // Closes and removes the temporary file. Idempotent; a no-op after finish().
  void abandon();

  const std::filesystem::path& path() const { return path_; }            // the final path
  const std::filesystem::path& temp_path() const { return temp_path_; }  // where the bytes go now
  bool is_open() const { return fd_ >= 0; }                              // created, not yet finished or abandoned
  std::uint64_t messages() const { return messages_; }                   // messages appended so far
  std::uint64_t file_bytes() const { return file_bytes_; }               // bytes written so far, header included

 private:
  RecordingWriter() = default;
  Status write_all(std::span<const std::uint8_t> bytes);
  void close_and_remove();

  std::filesystem::path path_, temp_path_;
  std::vector<std::string> patterns_;
  int fd_ = -1;
  std::optional<Error> broken_;  // the I/O error that broke the writer
  std::int64_t last_offset_ns_ = 0;
  std::uint64_t messages_ = 0;
  std::uint64_t file_bytes_ = 0;
  ByteWriter buffer_;  // one encoded record, reused
};

}  // namespace avateer::schema
