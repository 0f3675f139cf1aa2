// Recordings of NATS messages: the file format of data-schema/docs/recording.md, its validation,
// and the streaming writer.
#include "avateer/data_schema/recording.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <random>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/model_container.h"  // crc32
#include "avateer/data_schema/wire.h"             // kMaxMessageBytes

namespace avateer::schema {
namespace {

static_assert(std::endian::native == std::endian::little, "the recording code assumes a little-endian host");

constexpr std::uint8_t kMagic[8] = {0x89, 'A', 'V', 'R', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::uint8_t kMessageKind = 'M';
constexpr std::uint8_t kEndKind = 'E';
// A record head: kind u8, value u64 (time offset or message count), subject length u16,
// payload length u32, CRC-32 of those 15 bytes.
constexpr std::size_t kHeadBytes = 1 + 8 + 2 + 4;
constexpr std::size_t kHeadWithCrcBytes = kHeadBytes + 4;
constexpr std::size_t kPrintableBytes = 80;

// --- names in errors ---------------------------------------------------------------------------

std::string printable(std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  const std::size_t n = std::min(s.size(), kPrintableBytes);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\' && c != '"') {
      out.push_back(static_cast<char>(c));
    } else {
      out.append("\\x").push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  if (s.size() > n) out.append("...");
  return out;
}

std::string indexed(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

// --- subjects ------------------------------------------------------------------------------------

// The next '.'-separated token of s from pos (pos moves past it and its dot).
std::string_view next_token(std::string_view s, std::size_t& pos) {
  const std::size_t dot = s.find('.', pos);
  const std::size_t end = dot == std::string_view::npos ? s.size() : dot;
  const std::string_view t = s.substr(pos, end - pos);
  pos = dot == std::string_view::npos ? s.size() + 1 : dot + 1;
  return t;
}

// --- the rules -----------------------------------------------------------------------------------

Status check_header(const RecordingHeader& h, const std::string& source) {
  if (h.patterns.empty() || h.patterns.size() > kMaxRecordingPatterns) {
    return Error(h.patterns.empty() ? ErrorKind::kInvalid : ErrorKind::kTooLarge, source, "patterns",
                 std::to_string(h.patterns.size()) + " patterns, expected 1.." + std::to_string(kMaxRecordingPatterns));
  }
  for (std::size_t i = 0; i < h.patterns.size(); ++i) {
    const std::string& p = h.patterns[i];
    if (p.size() > kMaxRecordedSubjectBytes) {
      return Error(ErrorKind::kTooLarge, source, indexed("patterns", i),
                   std::to_string(p.size()) + " bytes, the limit is " + std::to_string(kMaxRecordedSubjectBytes));
    }
    if (!is_valid_recording_pattern(p)) {
      return Error(ErrorKind::kInvalid, source, indexed("patterns", i), "\"" + printable(p) + "\" is not a NATS subscription pattern");
    }
  }
  if (h.start_wall_clock_ns < 0) {
    return Error(ErrorKind::kInvalid, source, "start_wall_clock_ns", std::to_string(h.start_wall_clock_ns) + ", expected >= 0 (Unix epoch ns)");
  }
  return Ok{};
}

// One message's rules, for `list`[index] ("messages" or "records"). Allocates only to report.
Status check_message(std::string_view subject, std::int64_t offset_ns, std::size_t payload_bytes, std::int64_t previous_offset_ns,
                     const std::vector<std::string>& patterns, std::string_view source, const char* list, std::size_t index) {
  const auto field = [&](const char* leaf) { return indexed(list, index) + leaf; };
  if (subject.size() > kMaxRecordedSubjectBytes) {
    return Error(ErrorKind::kTooLarge, std::string(source), field(".subject"),
                 std::to_string(subject.size()) + " bytes, the limit is " + std::to_string(kMaxRecordedSubjectBytes));
  }
  if (!is_valid_recorded_subject(subject)) {
    return Error(ErrorKind::kInvalid, std::string(source), field(".subject"),
                 "\"" + printable(subject) + "\" is not a literal NATS subject (non-empty tokens, no white space, control bytes or wildcards)");
  }
  bool matched = false;
  for (const std::string& p : patterns) {
    if (pattern_matches(p, subject)) {
      matched = true;
      break;
    }
  }
  if (!matched)
    return Error(ErrorKind::kInvalid, std::string(source), field(".subject"),
                 "\"" + printable(subject) + "\" matches none of the recording's patterns");
  if (offset_ns < 0 || offset_ns > kMaxRecordingOffsetNs) {
    return Error(ErrorKind::kInvalid, std::string(source), field(".time_offset_ns"), std::to_string(offset_ns) + ", expected 0 .. 1e15 (11.6 days)");
  }
  if (offset_ns < previous_offset_ns) {
    return Error(ErrorKind::kInvalid, std::string(source), field(".time_offset_ns"),
                 std::to_string(offset_ns) + " is before the previous message's " + std::to_string(previous_offset_ns) + " (offsets never decrease)");
  }
  if (payload_bytes > kMaxMessageBytes) {
    return Error(ErrorKind::kTooLarge, std::string(source), field(".payload"),
                 std::to_string(payload_bytes) + " bytes, the limit is " + std::to_string(kMaxMessageBytes));
  }
  return Ok{};
}

// --- encoding ------------------------------------------------------------------------------------

// The header, for a header that passed check_header().
void encode_header(ByteWriter& out, const RecordingHeader& h) {
  const std::size_t start = out.size();
  out.raw(std::span<const std::uint8_t>(kMagic, sizeof kMagic));
  out.u16(static_cast<std::uint16_t>(kRecordingFormat.size()));
  out.raw(kRecordingFormat);
  out.u32(kRecordingVersion);
  out.i64(h.start_wall_clock_ns);
  out.u32(static_cast<std::uint32_t>(h.patterns.size()));
  for (const std::string& p : h.patterns) {
    out.u16(static_cast<std::uint16_t>(p.size()));
    out.raw(p);
  }
  out.u32(crc32(std::span(out.bytes()).subspan(start)));
}

void encode_head(ByteWriter& out, std::uint8_t kind, std::uint64_t value, std::uint16_t subject_bytes, std::uint32_t payload_bytes) {
  const std::size_t start = out.size();
  out.u8(kind);
  out.u64(value);
  out.u16(subject_bytes);
  out.u32(payload_bytes);
  out.u32(crc32(std::span(out.bytes()).subspan(start)));
}

// One message record, for a message that passed check_message().
void encode_message(ByteWriter& out, std::string_view subject, std::int64_t offset_ns, std::span<const std::uint8_t> payload) {
  encode_head(out, kMessageKind, static_cast<std::uint64_t>(offset_ns), static_cast<std::uint16_t>(subject.size()),
              static_cast<std::uint32_t>(payload.size()));
  const std::size_t body = out.size();
  out.raw(subject);
  out.raw(payload);
  out.u32(crc32(std::span(out.bytes()).subspan(body)));
}

void encode_end(ByteWriter& out, std::uint64_t message_count) { encode_head(out, kEndKind, message_count, 0, 0); }

// --- decoding ------------------------------------------------------------------------------------

// A bounds-checked little-endian cursor; every read needs has(n) first.
class Cursor {
 public:
  explicit Cursor(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  bool has(std::size_t n) const { return n <= remaining(); }
  template <class T>
  T le() {
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::span<const std::uint8_t> take(std::size_t n) {
    auto s = bytes_.subspan(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

std::string_view as_text(std::span<const std::uint8_t> b) { return {reinterpret_cast<const char*>(b.data()), b.size()}; }

Result<RecordingHeader> decode_header(Cursor& c, std::span<const std::uint8_t> bytes, const std::string& source) {
  auto truncated = [&](const char* field) {
    return Error(ErrorKind::kParse, source, field, "truncated: the file ends inside its header, after " + std::to_string(bytes.size()) + " bytes");
  };
  if (bytes.empty()) return truncated("magic");
  if (!c.has(sizeof kMagic) || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    if (bytes.size() < sizeof kMagic && std::memcmp(bytes.data(), kMagic, bytes.size()) == 0) return truncated("magic");
    return Error(ErrorKind::kParse, source, "magic", "not an avateer recording (the first 8 bytes differ)");
  }
  c.take(sizeof kMagic);
  if (!c.has(2)) return truncated("format");
  const auto format_bytes = c.le<std::uint16_t>();
  if (!c.has(format_bytes)) return truncated("format");
  const std::string_view format = as_text(c.take(format_bytes));
  if (format != kRecordingFormat) {
    return Error(ErrorKind::kVersion, source, "format", "expected \"" + std::string(kRecordingFormat) + "\", found \"" + printable(format) + "\"");
  }
  if (!c.has(4)) return truncated("version");
  const auto version = c.le<std::uint32_t>();
  if (version != kRecordingVersion) {
    return Error(ErrorKind::kVersion, source, "version",
                 "this build reads version " + std::to_string(kRecordingVersion) + ", found " + std::to_string(version));
  }
  RecordingHeader h;
  if (!c.has(8 + 4)) return truncated("start_wall_clock_ns");
  h.start_wall_clock_ns = c.le<std::int64_t>();
  const auto count = c.le<std::uint32_t>();
  if (count > kMaxRecordingPatterns) {
    return Error(ErrorKind::kTooLarge, source, "patterns",
                 std::to_string(count) + " patterns, the limit is " + std::to_string(kMaxRecordingPatterns));
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!c.has(2)) return truncated("patterns");
    const auto n = c.le<std::uint16_t>();
    if (n > kMaxRecordedSubjectBytes) {
      return Error(ErrorKind::kTooLarge, source, indexed("patterns", i),
                   std::to_string(n) + " bytes, the limit is " + std::to_string(kMaxRecordedSubjectBytes));
    }
    if (!c.has(n)) return truncated("patterns");
    h.patterns.emplace_back(as_text(c.take(n)));
  }
  const std::size_t end = c.pos();
  if (!c.has(4)) return truncated("header_crc32");
  if (c.le<std::uint32_t>() != crc32(bytes.subspan(0, end))) {
    return Error(ErrorKind::kChecksum, source, "header_crc32", "header checksum mismatch (the file is damaged)");
  }
  if (Status s = check_header(h, source); !s) return s.error();
  return h;
}

}  // namespace

bool is_valid_recorded_subject(std::string_view subject) { return is_valid_nats_subject(subject, false); }
bool is_valid_recording_pattern(std::string_view pattern) { return is_valid_nats_subject(pattern, true); }

bool pattern_matches(std::string_view pattern, std::string_view subject) {
  std::size_t p = 0, s = 0;
  while (p <= pattern.size()) {
    const std::string_view pt = next_token(pattern, p);
    if (s > subject.size()) return false;  // the subject has fewer tokens
    if (pt == ">") return true;            // one or more tokens remain
    const std::string_view st = next_token(subject, s);
    if (pt != "*" && pt != st) return false;
  }
  return s > subject.size();  // and no more subject tokens
}

Status validate(const Recording& r) {
  const std::string source = "recording";
  if (Status s = check_header(r.header, source); !s) return s;
  std::int64_t previous = 0;
  for (std::size_t i = 0; i < r.messages.size(); ++i) {
    const RecordedMessage& m = r.messages[i];
    if (Status s = check_message(m.subject, m.time_offset_ns, m.payload.size(), previous, r.header.patterns, source, "messages", i); !s) return s;
    previous = m.time_offset_ns;
  }
  return Ok{};
}

Result<std::vector<std::uint8_t>> encode_recording(const Recording& r) {
  if (Status s = validate(r); !s) return s.error();
  std::size_t size = 256 + kHeadWithCrcBytes;
  for (const std::string& p : r.header.patterns) size += 2 + p.size();
  for (const RecordedMessage& m : r.messages) size += kHeadWithCrcBytes + m.subject.size() + m.payload.size() + 4;
  ByteWriter out;
  out.reserve(size);
  encode_header(out, r.header);
  for (const RecordedMessage& m : r.messages) encode_message(out, m.subject, m.time_offset_ns, m.payload);
  encode_end(out, r.messages.size());
  return out.take();
}

Result<Recording> decode_recording(std::span<const std::uint8_t> bytes, const std::string& source, const ReadOptions& options) {
  Cursor c(bytes);
  Result<RecordingHeader> header = decode_header(c, bytes, source);
  if (!header) return header.error();
  Recording r;
  r.header = std::move(header).value();
  // A cut file: an error, or (allow_truncated_tail) the records so far.
  auto truncated = [&](std::size_t i, const std::string& what) -> Result<Recording> {
    Error e(ErrorKind::kParse, source, indexed("records", i), "truncated: " + what);
    if (!options.allow_truncated_tail) return e;
    r.truncation = std::move(e);
    return std::move(r);
  };
  std::int64_t previous = 0;
  for (std::size_t i = 0;; ++i) {
    const std::string field = indexed("records", i);
    if (!c.has(kHeadWithCrcBytes)) {
      return truncated(i, c.remaining() == 0 ? "the file ends after " + std::to_string(i) + " messages, without an end record"
                                             : "the file ends inside the record's head");
    }
    const std::size_t head_start = c.pos();
    const auto kind = c.le<std::uint8_t>();
    const auto value = c.le<std::uint64_t>();
    const auto subject_bytes = c.le<std::uint16_t>();
    const auto payload_bytes = c.le<std::uint32_t>();
    if (c.le<std::uint32_t>() != crc32(bytes.subspan(head_start, kHeadBytes))) {
      return Error(ErrorKind::kChecksum, source, field + ".head_crc32", "record head checksum mismatch (the file is damaged)");
    }
    if (kind == kEndKind) {
      if (subject_bytes != 0 || payload_bytes != 0) {
        return Error(ErrorKind::kInvalid, source, field,
                     "the end record has subject and payload lengths " + std::to_string(subject_bytes) + " and " + std::to_string(payload_bytes) +
                         ", expected 0 and 0");
      }
      if (value != r.messages.size()) {
        return Error(ErrorKind::kInvalid, source, field + ".message_count",
                     "the end record counts " + std::to_string(value) + " messages, the file holds " + std::to_string(r.messages.size()));
      }
      if (c.remaining() != 0)
        return Error(ErrorKind::kParse, source, "end", std::to_string(c.remaining()) + " unexpected bytes after the end record");
      return r;
    }
    if (kind != kMessageKind) {
      return Error(ErrorKind::kInvalid, source, field + ".kind", "record kind " + std::to_string(kind) + ", expected 'M' (77) or 'E' (69)");
    }
    if (subject_bytes == 0 || subject_bytes > kMaxRecordedSubjectBytes) {
      return Error(subject_bytes == 0 ? ErrorKind::kInvalid : ErrorKind::kTooLarge, source, field + ".subject",
                   "length " + std::to_string(subject_bytes) + ", expected 1.." + std::to_string(kMaxRecordedSubjectBytes));
    }
    if (payload_bytes > kMaxMessageBytes) {
      return Error(ErrorKind::kTooLarge, source, field + ".payload",
                   std::to_string(payload_bytes) + " bytes, the limit is " + std::to_string(kMaxMessageBytes));
    }
    const std::size_t body_bytes = std::size_t{subject_bytes} + payload_bytes;
    if (!c.has(body_bytes + 4)) {
      return truncated(i,
                       "the record's head announces " + std::to_string(body_bytes + 4) + " more bytes, " + std::to_string(c.remaining()) + " remain");
    }
    const auto body = c.take(body_bytes);
    if (c.le<std::uint32_t>() != crc32(body)) {
      return Error(ErrorKind::kChecksum, source, field + ".crc32", "subject and payload checksum mismatch (the file is damaged)");
    }
    const std::string_view subject = as_text(body.first(subject_bytes));
    const auto offset = static_cast<std::int64_t>(value);
    if (Status s = check_message(subject, offset, payload_bytes, previous, r.header.patterns, source, "records", i); !s) return s.error();
    previous = offset;
    const auto payload = body.subspan(subject_bytes);
    r.messages.push_back({std::string(subject), offset, std::vector<std::uint8_t>(payload.begin(), payload.end())});
  }
}

Status write_recording(const std::filesystem::path& path, const Recording& r) {
  auto bytes = encode_recording(r);
  if (!bytes) return bytes.error().with_source(path.string());
  return write_file_atomic(path, as_text(*bytes));
}

Result<Recording> read_recording(const std::filesystem::path& path, const ReadOptions& options) {
  const std::size_t limit = static_cast<std::size_t>(std::min<std::uint64_t>(options.max_file_bytes, SIZE_MAX));
  auto bytes = read_file(path, limit);
  if (!bytes) return bytes.error();
  return decode_recording(std::span(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size()), path.string(), options);
}

// --- RecordingWriter -----------------------------------------------------------------------------

Result<RecordingWriter> RecordingWriter::create(const std::filesystem::path& path, const RecordingHeader& header) {
  if (Status s = check_header(header, path.string()); !s) return s.error();
  if (path.filename().empty()) return Error(ErrorKind::kInvalid, path.string(), "", "a recording needs a file name");
  RecordingWriter w;
  w.path_ = path;
  std::random_device rd;
  w.temp_path_ = path;
  w.temp_path_ += "." + std::to_string(::getpid()) + "-" + std::to_string(rd()) + ".partial";
  w.fd_ = ::open(w.temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (w.fd_ < 0) {
    return Error(ErrorKind::kIo, path.string(), "", "cannot create the temporary file " + w.temp_path_.string() + ": " + std::strerror(errno));
  }
  w.patterns_ = header.patterns;
  encode_header(w.buffer_, header);
  if (Status s = w.write_all(w.buffer_.bytes()); !s) {
    w.close_and_remove();
    return s.error();
  }
  return w;
}

RecordingWriter::RecordingWriter(RecordingWriter&& o) noexcept
    : path_(std::move(o.path_)),
      temp_path_(std::move(o.temp_path_)),
      patterns_(std::move(o.patterns_)),
      fd_(o.fd_),
      broken_(std::move(o.broken_)),
      last_offset_ns_(o.last_offset_ns_),
      messages_(o.messages_),
      file_bytes_(o.file_bytes_),
      buffer_(std::move(o.buffer_)) {
  o.fd_ = -1;
}

RecordingWriter& RecordingWriter::operator=(RecordingWriter&& o) noexcept {
  if (this != &o) {
    abandon();
    path_ = std::move(o.path_);
    temp_path_ = std::move(o.temp_path_);
    patterns_ = std::move(o.patterns_);
    fd_ = o.fd_;
    o.fd_ = -1;
    broken_ = std::move(o.broken_);
    last_offset_ns_ = o.last_offset_ns_;
    messages_ = o.messages_;
    file_bytes_ = o.file_bytes_;
    buffer_ = std::move(o.buffer_);
  }
  return *this;
}

RecordingWriter::~RecordingWriter() { abandon(); }

Status RecordingWriter::write_all(std::span<const std::uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      broken_ = Error(ErrorKind::kIo, path_.string(), "", "write to " + temp_path_.string() + " failed: " + std::strerror(errno));
      return *broken_;
    }
    done += static_cast<std::size_t>(n);
    file_bytes_ += static_cast<std::size_t>(n);
  }
  return Ok{};
}

void RecordingWriter::close_and_remove() {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
  ::unlink(temp_path_.c_str());
}

Status RecordingWriter::append(std::string_view subject, std::int64_t time_offset_ns, std::span<const std::uint8_t> payload) {
  if (fd_ < 0) return Error(ErrorKind::kInvalid, path_.string(), "", "closed: the writer has finished or was abandoned");
  if (broken_) return *broken_;
  if (Status s = check_message(subject, time_offset_ns, payload.size(), last_offset_ns_, patterns_, path_.native(), "records", messages_); !s)
    return s;
  buffer_.clear();
  encode_message(buffer_, subject, time_offset_ns, payload);
  if (Status s = write_all(buffer_.bytes()); !s) return s;
  last_offset_ns_ = time_offset_ns;
  ++messages_;
  return Ok{};
}

Status RecordingWriter::finish() {
  if (fd_ < 0) return Error(ErrorKind::kInvalid, path_.string(), "", "closed: the writer has finished or was abandoned");
  auto fail = [&](Error e) {
    close_and_remove();
    return e;
  };
  if (broken_) return fail(*broken_);
  buffer_.clear();
  encode_end(buffer_, messages_);
  if (Status s = write_all(buffer_.bytes()); !s) return fail(s.error());
  if (::fsync(fd_) != 0) return fail(Error(ErrorKind::kIo, path_.string(), "", std::string("flush failed: ") + std::strerror(errno)));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(temp_path_.c_str());
    return Error(ErrorKind::kIo, path_.string(), "", "close failed: " + why);
  }
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(temp_path_.c_str());
    return Error(ErrorKind::kIo, path_.string(), "", "rename of " + temp_path_.string() + " failed: " + why);
  }
  const std::filesystem::path dir = path_.has_parent_path() ? path_.parent_path() : std::filesystem::path(".");
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {  // make the rename durable
    ::fsync(dfd);
    ::close(dfd);
  }
  return Ok{};
}

void RecordingWriter::abandon() { close_and_remove(); }

}  // namespace avateer::schema
