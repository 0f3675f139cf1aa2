// Asset fetch: the chunk codec, AssetServer, fetch_asset().
#include "avateer/net/assets.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <utility>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/names.h"

namespace avateer::net {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::array<std::uint8_t, 4> kRequestMagic = {'A', 'V', 'Q', '1'};
constexpr std::array<std::uint8_t, 4> kReplyMagic = {'A', 'V', 'R', '1'};
// serve() refuses (counts, does not answer) requests above this before they are parsed.
constexpr std::size_t kMaxRequestMessageBytes = kAssetRequestBytes * 8;

void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

Error invalid(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, source, field, what);
}

std::string quote_name(std::string_view s) { return "\"" + printable_subject(s) + "\""; }

// An id whose '.'-separated tokens are all non-empty (is_valid_id already forbids a leading '.').
bool is_subject_id(std::string_view id) { return schema::is_valid_id(id) && id.back() != '.' && id.find("..") == std::string_view::npos; }

Status check_room_user(std::string_view room, std::string_view user, const std::string& source) {
  if (!schema::is_valid_channel_name(room)) return invalid(source, "room", quote_name(room) + " is not 1-64 of [A-Za-z0-9_-]");
  if (!schema::is_valid_channel_name(user)) return invalid(source, "user", quote_name(user) + " is not 1-64 of [A-Za-z0-9_-]");
  return Ok{};
}

std::string prefix_of(std::string_view room, std::string_view user) {
  std::string s(kSubjectPrefix);
  s.append(".").append(room).append(".").append(user).append(".").append(kAssetToken).append(".");
  return s;
}

// The kOk reply to `chunk` of `bytes` (chunk < asset_chunk_count(bytes.size(), chunk_bytes)).
std::vector<std::uint8_t> chunk_reply(std::span<const std::uint8_t> bytes, std::uint32_t chunk, std::size_t chunk_bytes) {
  const std::size_t offset = static_cast<std::size_t>(chunk) * chunk_bytes;
  AssetReplyHeader h;
  h.total_bytes = bytes.size();
  h.chunk = chunk;
  h.chunk_count = static_cast<std::uint32_t>(asset_chunk_count(bytes.size(), chunk_bytes));
  h.chunk_bytes = static_cast<std::uint32_t>(chunk_bytes);
  return encode_asset_reply(h, bytes.subspan(offset, std::min(chunk_bytes, bytes.size() - offset)));
}

std::vector<std::uint8_t> refusal(AssetReplyStatus status, std::string_view reason) {
  const std::string_view r = reason.substr(0, kMaxAssetReasonBytes);
  AssetReplyHeader h;
  h.status = status;
  return encode_asset_reply(h, {reinterpret_cast<const std::uint8_t*>(r.data()), r.size()});
}

}  // namespace

Result<std::string> asset_subject(std::string_view room, std::string_view user, std::string_view id) {
  if (Status s = check_room_user(room, user, "asset"); !s) return s.error();
  if (!is_subject_id(id))
    return invalid("asset", "id", quote_name(id) + " is not an id usable in a subject (1-64 of [A-Za-z0-9_.-], no empty token)");
  return prefix_of(room, user).append(id);
}

const char* to_string(AssetReplyStatus status) {
  switch (status) {
    case AssetReplyStatus::kOk: return "ok";
    case AssetReplyStatus::kUnknownAsset: return "unknown asset";
    case AssetReplyStatus::kBadRequest: return "bad request";
    case AssetReplyStatus::kNoSuchChunk: return "no such chunk";
  }
  return "?";
}

std::uint64_t asset_chunk_count(std::uint64_t total_bytes, std::uint64_t chunk_bytes) {
  if (total_bytes == 0) return 1;
  return total_bytes / chunk_bytes + (total_bytes % chunk_bytes != 0 ? 1 : 0);
}

// --- codec

std::array<std::uint8_t, kAssetRequestBytes> encode_asset_request(const AssetRequest& request) {
  std::array<std::uint8_t, kAssetRequestBytes> out{};
  std::memcpy(out.data(), kRequestMagic.data(), kRequestMagic.size());
  put_u32(out.data() + 4, request.chunk);
  return out;
}

Result<AssetRequest> parse_asset_request(std::span<const std::uint8_t> bytes, const std::string& source) {
  if (bytes.size() != kAssetRequestBytes) {
    return Error(ErrorKind::kParse, source, "", "expected an asset request of 8 bytes, found " + std::to_string(bytes.size()));
  }
  if (std::memcmp(bytes.data(), kRequestMagic.data(), kRequestMagic.size()) != 0) {
    return Error(ErrorKind::kParse, source, "magic", "expected \"AVQ1\"");
  }
  return AssetRequest{get_u32(bytes.data() + 4)};
}

std::vector<std::uint8_t> encode_asset_reply(AssetReplyHeader header, std::span<const std::uint8_t> payload) {
  header.payload_bytes = static_cast<std::uint32_t>(payload.size());
  std::vector<std::uint8_t> out(kAssetReplyHeaderBytes + payload.size());
  std::uint8_t* p = out.data();
  std::memcpy(p, kReplyMagic.data(), kReplyMagic.size());
  p[4] = static_cast<std::uint8_t>(header.status);
  put_u64(p + 8, header.total_bytes);
  put_u32(p + 16, header.chunk);
  put_u32(p + 20, header.chunk_count);
  put_u32(p + 24, header.chunk_bytes);
  put_u32(p + 28, header.payload_bytes);
  if (!payload.empty()) std::memcpy(p + kAssetReplyHeaderBytes, payload.data(), payload.size());
  return out;
}

Result<AssetReplyView> parse_asset_reply(std::span<const std::uint8_t> bytes, const std::string& source) {
  if (bytes.size() < kAssetReplyHeaderBytes) {
    return Error(ErrorKind::kParse, source, "", "expected an asset reply of at least 32 bytes, found " + std::to_string(bytes.size()));
  }
  const std::uint8_t* p = bytes.data();
  if (std::memcmp(p, kReplyMagic.data(), kReplyMagic.size()) != 0) return Error(ErrorKind::kParse, source, "magic", "expected \"AVR1\"");
  if (p[4] > static_cast<std::uint8_t>(AssetReplyStatus::kNoSuchChunk)) return invalid(source, "status", "unknown status " + std::to_string(p[4]));
  if (p[5] != 0 || p[6] != 0 || p[7] != 0) return invalid(source, "reserved", "expected 3 zero bytes");
  AssetReplyView r;
  AssetReplyHeader& h = r.header;
  h.status = static_cast<AssetReplyStatus>(p[4]);
  h.total_bytes = get_u64(p + 8);
  h.chunk = get_u32(p + 16);
  h.chunk_count = get_u32(p + 20);
  h.chunk_bytes = get_u32(p + 24);
  h.payload_bytes = get_u32(p + 28);
  const std::size_t rest = bytes.size() - kAssetReplyHeaderBytes;
  if (h.payload_bytes != rest) {
    return invalid(source, "payload_bytes", "the header says " + std::to_string(h.payload_bytes) + ", the message holds " + std::to_string(rest));
  }
  r.payload = bytes.subspan(kAssetReplyHeaderBytes);
  if (h.status != AssetReplyStatus::kOk) {
    if (h.total_bytes != 0 || h.chunk != 0 || h.chunk_count != 0 || h.chunk_bytes != 0) {
      return invalid(source, "status", std::string("a \"") + to_string(h.status) + "\" reply must have zero sizes and indices");
    }
    if (rest > kMaxAssetReasonBytes) return invalid(source, "payload_bytes", "a reason of " + std::to_string(rest) + " bytes, the limit is 256");
    return r;
  }
  if (h.total_bytes > kMaxAssetBytes)
    return Error(ErrorKind::kTooLarge, source, "total_bytes",
                 std::to_string(h.total_bytes) + " bytes, the limit is " + std::to_string(kMaxAssetBytes));
  if (h.chunk_bytes < kMinAssetChunkBytes || h.chunk_bytes > kMaxAssetChunkBytes) {
    return invalid(source, "chunk_bytes", "expected 1024..4194304, found " + std::to_string(h.chunk_bytes));
  }
  const std::uint64_t count = asset_chunk_count(h.total_bytes, h.chunk_bytes);
  if (h.chunk_count != count) {
    return invalid(source, "chunk_count",
                   "expected " + std::to_string(count) + " for " + std::to_string(h.total_bytes) + " bytes, found " + std::to_string(h.chunk_count));
  }
  if (h.chunk >= h.chunk_count)
    return invalid(source, "chunk", std::to_string(h.chunk) + " is not below chunk_count " + std::to_string(h.chunk_count));
  const std::uint64_t offset = std::uint64_t{h.chunk} * h.chunk_bytes;
  const std::uint64_t want = std::min<std::uint64_t>(h.chunk_bytes, h.total_bytes - offset);
  if (h.payload_bytes != want) {
    return invalid(source, "payload_bytes",
                   "chunk " + std::to_string(h.chunk) + " should hold " + std::to_string(want) + " bytes, found " + std::to_string(h.payload_bytes));
  }
  return r;
}

// --- Joining chunks; assets in a recording

Result<AssetSubject> parse_asset_subject(std::string_view subject) {
  const std::string source = printable_subject(subject);
  const std::string head = std::string(kSubjectPrefix) + ".";
  const auto bad = [&] { return invalid(source, "", "not an asset subject avateer.<room>.<user>._asset.<id>"); };
  if (!subject.starts_with(head)) return bad();
  const std::string_view rest = subject.substr(head.size());
  const std::size_t a = rest.find('.');
  const std::size_t b = a == std::string_view::npos ? a : rest.find('.', a + 1);
  if (b == std::string_view::npos || rest.substr(b + 1, kAssetToken.size() + 1) != std::string(kAssetToken) + ".") return bad();
  AssetSubject out{std::string(rest.substr(0, a)), std::string(rest.substr(a + 1, b - a - 1)), std::string(rest.substr(b + kAssetToken.size() + 2))};
  if (!check_room_user(out.room, out.user, source) || !is_subject_id(out.id)) return bad();
  return out;
}

Result<std::vector<std::vector<std::uint8_t>>> asset_replies(std::span<const std::uint8_t> bytes, std::size_t chunk_bytes) {
  if (chunk_bytes < kMinAssetChunkBytes || chunk_bytes > kMaxAssetChunkBytes) {
    return invalid("asset_replies", "chunk_bytes", "expected 1024..4194304, found " + std::to_string(chunk_bytes));
  }
  if (bytes.size() > kMaxAssetBytes) {
    return Error(ErrorKind::kTooLarge, "asset_replies", "bytes",
                 std::to_string(bytes.size()) + " bytes, the limit is " + std::to_string(kMaxAssetBytes));
  }
  std::vector<std::vector<std::uint8_t>> out;
  const std::uint64_t count = asset_chunk_count(bytes.size(), chunk_bytes);
  for (std::uint32_t chunk = 0; chunk < count; ++chunk) out.push_back(chunk_reply(bytes, chunk, chunk_bytes));
  return out;
}

AssetJoiner::AssetJoiner(std::string source) : source_(std::move(source)) {}

Status AssetJoiner::add(const AssetReplyView& reply) {
  const AssetReplyHeader& h = reply.header;
  if (h.status != AssetReplyStatus::kOk) {
    const std::string reason(reinterpret_cast<const char*>(reply.payload.data()), reply.payload.size());
    const std::string what = std::string("the server answered \"") + to_string(h.status) + "\": " + printable_subject(reason);
    if (h.status == AssetReplyStatus::kUnknownAsset) return Error(ErrorKind::kIo, source_, "id", what);
    return invalid(source_, "status", what);
  }
  if (complete()) return invalid(source_, "chunk", "chunk " + std::to_string(h.chunk) + " after the last one");
  if (h.chunk != next_) return invalid(source_, "chunk", "asked for chunk " + std::to_string(next_) + ", got " + std::to_string(h.chunk));
  if (next_ == 0) {
    first_ = h;  // no reserve: a hostile chunk 0 may claim 256 MiB
  } else if (h.total_bytes != first_.total_bytes || h.chunk_bytes != first_.chunk_bytes) {
    return invalid(source_, h.total_bytes != first_.total_bytes ? "total_bytes" : "chunk_bytes",
                   "chunk " + std::to_string(h.chunk) + " contradicts chunk 0 (the asset changed while it was fetched?)");
  }
  bytes_.insert(bytes_.end(), reply.payload.begin(), reply.payload.end());
  ++next_;
  return Ok{};
}

Result<std::vector<std::uint8_t>> AssetJoiner::finish(const schema::AssetInfo& expected) && {
  if (!complete()) {
    return invalid(source_, "chunk",
                   "incomplete: " + std::to_string(next_) + " of " + (next_ ? std::to_string(first_.chunk_count) : std::string("?")) + " chunks");
  }
  if (first_.total_bytes != expected.size) {
    return Error(ErrorKind::kChecksum, source_, "size",
                 "the announce says " + std::to_string(expected.size) + " bytes, the server has " + std::to_string(first_.total_bytes));
  }
  const std::string digest = schema::sha256_hex(std::span<const std::uint8_t>(bytes_));
  if (digest != expected.sha256) return Error(ErrorKind::kChecksum, source_, "sha256", "expected " + expected.sha256 + ", computed " + digest);
  return std::move(bytes_);
}

// --- AssetServer

namespace {
struct StoredAsset {
  schema::AssetInfo info;
  std::vector<std::uint8_t> bytes;
};
}  // namespace

struct AssetServer::State {
  std::string prefix;  // avateer.<room>.<user>._asset.
  std::size_t chunk_bytes = kDefaultAssetChunkBytes;

  mutable std::mutex mu;
  std::map<std::string, std::shared_ptr<const StoredAsset>, std::less<>> assets;  // under mu

  std::atomic<std::uint64_t> requests{0}, chunks_served{0}, unknown_asset{0}, malformed{0};

  Subscription sub;  // declared last: reset first, while the members above are alive

  std::vector<std::uint8_t> answer(const MessageView& m) {
    requests.fetch_add(1, std::memory_order_relaxed);
    const std::string source = printable_subject(m.subject);
    const Result<AssetRequest> req = parse_asset_request(m.data, source);
    if (!req) {
      malformed.fetch_add(1, std::memory_order_relaxed);
      return refusal(AssetReplyStatus::kBadRequest, req.error().what());
    }
    const std::string_view id = m.subject.substr(std::min(prefix.size(), m.subject.size()));
    std::shared_ptr<const StoredAsset> asset;
    {
      std::lock_guard lock(mu);
      if (auto it = assets.find(id); it != assets.end()) asset = it->second;
    }
    if (!asset) {
      unknown_asset.fetch_add(1, std::memory_order_relaxed);
      return refusal(AssetReplyStatus::kUnknownAsset, "no asset " + quote_name(id) + " here");
    }
    const std::uint64_t total = asset->bytes.size();
    const std::uint64_t count = asset_chunk_count(total, chunk_bytes);
    if (req->chunk >= count) {
      malformed.fetch_add(1, std::memory_order_relaxed);
      return refusal(AssetReplyStatus::kNoSuchChunk, "chunk " + std::to_string(req->chunk) + " of " + std::to_string(count));
    }
    chunks_served.fetch_add(1, std::memory_order_relaxed);
    return chunk_reply(asset->bytes, req->chunk, chunk_bytes);
  }
};

Result<AssetServer> AssetServer::start(Client& client, std::string_view room, std::string_view user, const AssetServerOptions& options) {
  if (Status s = check_room_user(room, user, "AssetServer"); !s) return s.error();
  if (options.chunk_bytes < kMinAssetChunkBytes || options.chunk_bytes > kMaxAssetChunkBytes) {
    return invalid("AssetServerOptions", "chunk_bytes", "expected 1024..4194304, found " + std::to_string(options.chunk_bytes));
  }
  auto state = std::make_unique<State>();
  state->prefix = prefix_of(room, user);
  state->chunk_bytes = options.chunk_bytes;
  State* raw = state.get();
  SubscribeOptions so;
  so.max_message_bytes = kMaxRequestMessageBytes;
  Result<Subscription> sub = client.serve(
      state->prefix + ">", [raw](const MessageView& m) { return raw->answer(m); }, so);
  if (!sub) return sub.error();
  state->sub = std::move(sub).value();
  return AssetServer(std::move(state));
}

AssetServer::AssetServer(std::unique_ptr<State> state) : state_(std::move(state)) {}
AssetServer::AssetServer(AssetServer&&) noexcept = default;
AssetServer& AssetServer::operator=(AssetServer&&) noexcept = default;
AssetServer::~AssetServer() = default;

Result<schema::AssetInfo> AssetServer::add(std::string_view id, std::string_view kind, std::vector<std::uint8_t> bytes) {
  if (!is_subject_id(id))
    return invalid("AssetServer::add", "id", quote_name(id) + " is not an id usable in a subject (1-64 of [A-Za-z0-9_.-], no empty token)");
  if (!schema::is_valid_id(kind)) return invalid("AssetServer::add", "kind", quote_name(kind) + " is not a valid id");
  if (bytes.size() > kMaxAssetBytes) {
    return Error(ErrorKind::kTooLarge, "AssetServer::add", "bytes",
                 std::to_string(bytes.size()) + " bytes, the limit is " + std::to_string(kMaxAssetBytes));
  }
  auto stored = std::make_shared<StoredAsset>();
  stored->info = {std::string(id), std::string(kind), schema::sha256_hex(std::span<const std::uint8_t>(bytes)), bytes.size()};
  stored->bytes = std::move(bytes);
  schema::AssetInfo info = stored->info;
  std::lock_guard lock(state_->mu);
  state_->assets[info.id] = std::move(stored);
  return info;
}

bool AssetServer::remove(std::string_view id) {
  std::lock_guard lock(state_->mu);
  auto it = state_->assets.find(id);
  if (it == state_->assets.end()) return false;
  state_->assets.erase(it);
  return true;
}

std::vector<schema::AssetInfo> AssetServer::assets() const {
  std::lock_guard lock(state_->mu);
  std::vector<schema::AssetInfo> out;
  for (const auto& [id, a] : state_->assets) out.push_back(a->info);
  return out;
}

AssetServerStats AssetServer::stats() const {
  const SubscriptionStats sub = state_->sub.stats();
  return {state_->requests.load(), state_->chunks_served.load(), state_->unknown_asset.load(), state_->malformed.load() + sub.malformed};
}

// --- fetch_asset

Result<std::vector<std::uint8_t>> fetch_asset(Client& client, std::string_view room, std::string_view user, const schema::AssetInfo& expected,
                                              std::chrono::milliseconds timeout) {
  Result<std::string> subject_r = asset_subject(room, user, expected.id);
  if (!subject_r) return subject_r.error().with_source("fetch_asset");
  const std::string& subject = subject_r.value();
  if (!schema::is_sha256_hex(expected.sha256))
    return invalid(subject, "expected.sha256", "expected 64 lowercase hex digits, found " + quote_name(expected.sha256));
  if (expected.size > kMaxAssetBytes) {
    return Error(ErrorKind::kTooLarge, subject, "expected.size",
                 std::to_string(expected.size) + " bytes, the limit is " + std::to_string(kMaxAssetBytes));
  }
  if (timeout.count() <= 0) return invalid(subject, "timeout", "expected > 0 ms, found " + std::to_string(timeout.count()));

  const Clock::time_point deadline = Clock::now() + timeout;
  AssetJoiner joiner(subject);
  while (!joiner.complete()) {
    const std::uint32_t chunk = joiner.next_chunk();
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      return Error(ErrorKind::kIo, subject, "",
                   "no complete asset within " + std::to_string(timeout.count()) + " ms (" + std::to_string(chunk) + " of " +
                       std::to_string(std::max<std::uint32_t>(1, joiner.chunk_count())) + " chunks)");
    }
    const std::array<std::uint8_t, kAssetRequestBytes> request = encode_asset_request({chunk});
    Result<std::vector<std::uint8_t>> bytes = client.request(subject, request, left);
    if (!bytes) return bytes.error();
    Result<AssetReplyView> reply = parse_asset_reply(bytes.value(), subject);
    if (!reply) return reply.error().kind() == ErrorKind::kParse ? invalid(subject, reply.error().field(), reply.error().what()) : reply.error();
    if (Status s = joiner.add(*reply); !s) return s.error();
    // The size is known from chunk 0: stop before fetching the rest of a wrong asset.
    if (chunk == 0 && reply->header.total_bytes != expected.size) {
      return Error(ErrorKind::kChecksum, subject, "size",
                   "the announce says " + std::to_string(expected.size) + " bytes, the server has " + std::to_string(reply->header.total_bytes));
    }
  }
  return std::move(joiner).finish(expected);
}

}  // namespace avateer::net
