// avateer/net/assets.h — fetching a user's template or avatar bytes over NATS request/reply.
//
// A renderer that lacks an asset a ChannelAnnounce lists (AssetInfo: id, kind, sha256, size)
// asks its publisher for it, chunk by chunk, on
//
//     avateer.<room>.<user>._asset.<id>
//
// Chunks keep each reply under NATS's max_payload (1 MiB by default): 256 KiB by default. The
// fetched bytes are checked against the announce's size and SHA-256 before they are returned.
//
//   // publisher
//   Result<AssetServer> assets = AssetServer::start(client, "lab", "alice");
//   Result<schema::AssetInfo> info = assets->add("alice_face.v1", "template", read_bytes(path));
//   announce.assets.push_back(*info);                     // then Announcer::start / update
//   // renderer
//   Result<std::vector<std::uint8_t>> bytes = fetch_asset(client, "lab", "alice", announce.assets[0], 10s);
//   if (!bytes) log(bytes.error().message());            // kChecksum, kIo, kInvalid: see fetch_asset
//
// Wire format (all integers little-endian; parsers treat every byte as untrusted):
//   request  8 bytes:  "AVQ1" | u32 chunk index.  Anything else is malformed.
//   reply    32-byte header, then the payload:
//            "AVR1" | u8 status | 3 zero bytes | u64 total_bytes | u32 chunk | u32 chunk_count |
//            u32 chunk_bytes | u32 payload_bytes
//            status kOk: payload = bytes [chunk * chunk_bytes, +payload_bytes) of the asset;
//              chunk_count = ceil(total_bytes / chunk_bytes) (1 for an empty asset), chunk <
//              chunk_count, payload_bytes = chunk_bytes except for the last chunk.
//            other statuses: all numbers 0 but payload_bytes; the payload is a short ASCII reason
//              (at most kMaxAssetReasonBytes).
//   Every reply carries the whole header, so the first one tells the fetcher the chunk count.
//
// Ids: asset ids are data_schema ids ([A-Za-z0-9_.-]); a '.' makes more subject tokens, which is
// fine, but an id with an empty token ("a..b", "a.") cannot be a subject and is refused.
//
// Threading: AssetServer answers on one libnats delivery thread; add(), remove(), assets() and
// stats() may be called from any thread meanwhile (a chunk being sent keeps its asset alive).
// fetch_asset() is a blocking free function, safe to call concurrently. The codec functions are
// pure. Ownership: AssetServer is an RAII handle (movable, not copyable) holding its assets'
// bytes; destroying it stops serving (the Client may go first: the subscription then just stops).
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/client.h"

namespace avateer::net {

// The fourth token of an asset subject.
inline constexpr std::string_view kAssetToken = "_asset";
// The largest asset served or fetched: 256 MiB (a fetch allocates the announced size).
inline constexpr std::uint64_t kMaxAssetBytes = std::uint64_t{256} << 20;
// Chunk sizes an AssetServer accepts. Keep chunk_bytes + kAssetReplyHeaderBytes under the
// server's max_payload, or replies are refused by the server and fetches time out.
inline constexpr std::size_t kDefaultAssetChunkBytes = std::size_t{256} << 10;
inline constexpr std::size_t kMinAssetChunkBytes = 1024;
inline constexpr std::size_t kMaxAssetChunkBytes = std::size_t{4} << 20;
inline constexpr std::size_t kAssetRequestBytes = 8;
inline constexpr std::size_t kAssetReplyHeaderBytes = 32;
inline constexpr std::size_t kMaxAssetReasonBytes = 256;

// `avateer.<room>.<user>._asset.<id>`. Fails (kInvalid, field "room", "user" or "id") on an
// invalid name or an id that is not a usable subject tail.
Result<std::string> asset_subject(std::string_view room, std::string_view user, std::string_view id);

// --- The codec (pure; fuzzed by tests/net/fuzz_asset_request.cpp).

struct AssetRequest {
  std::uint32_t chunk = 0;  // 0-based chunk index
  bool operator==(const AssetRequest&) const = default;
};

enum class AssetReplyStatus : std::uint8_t {
  kOk = 0,
  kUnknownAsset = 1,  // this server has no asset with the subject's id
  kBadRequest = 2,    // the request payload was malformed
  kNoSuchChunk = 3,   // the chunk index is beyond the asset's chunk count
};
const char* to_string(AssetReplyStatus status);  // "ok", "unknown asset", "bad request", "no such chunk"

struct AssetReplyHeader {
  AssetReplyStatus status = AssetReplyStatus::kOk;
  std::uint64_t total_bytes = 0;
  std::uint32_t chunk = 0;
  std::uint32_t chunk_count = 0;
  std::uint32_t chunk_bytes = 0;
  std::uint32_t payload_bytes = 0;
  bool operator==(const AssetReplyHeader&) const = default;
};

// A parsed reply; `payload` views the bytes given to parse_asset_reply().
struct AssetReplyView {
  AssetReplyHeader header;
  std::span<const std::uint8_t> payload;
};

// ceil(total_bytes / chunk_bytes), and 1 for total_bytes = 0. Requires chunk_bytes > 0.
std::uint64_t asset_chunk_count(std::uint64_t total_bytes, std::uint64_t chunk_bytes);

std::array<std::uint8_t, kAssetRequestBytes> encode_asset_request(const AssetRequest& request);
// Fails (kParse, source = `source`) unless `bytes` is exactly a request as above.
Result<AssetRequest> parse_asset_request(std::span<const std::uint8_t> bytes, const std::string& source);

// The header (payload_bytes is set from payload.size()) followed by `payload`. Encodes what it is
// given; parse_asset_reply() is the judge of consistency.
std::vector<std::uint8_t> encode_asset_reply(AssetReplyHeader header, std::span<const std::uint8_t> payload);
// Fails (kParse for a short buffer or a wrong magic, kInvalid naming the header field otherwise)
// unless every rule of the wire format above holds, including total_bytes <= kMaxAssetBytes and
// kMinAssetChunkBytes <= chunk_bytes <= kMaxAssetChunkBytes.
Result<AssetReplyView> parse_asset_reply(std::span<const std::uint8_t> bytes, const std::string& source);

// --- Joining chunks, and assets in a recording (data-schema/docs/recording.md, "Assets").

// The parts of an asset subject `avateer.<room>.<user>._asset.<id>`.
struct AssetSubject {
  std::string room, user, id;
  bool operator==(const AssetSubject&) const = default;
};
// Fails (kInvalid, source = the printable subject) on any other subject. Pure.
Result<AssetSubject> parse_asset_subject(std::string_view subject);

// The kOk replies that serve `bytes` whole, chunk 0 first: what an AssetServer answers to each
// chunk's request, and what a recording carries of an asset. Fails (kInvalid, field
// "chunk_bytes") outside kMinAssetChunkBytes..kMaxAssetChunkBytes, (kTooLarge) above
// kMaxAssetBytes.
Result<std::vector<std::vector<std::uint8_t>>> asset_replies(std::span<const std::uint8_t> bytes, std::size_t chunk_bytes = kDefaultAssetChunkBytes);

// Joins the replies of one asset, chunk 0 first, with fetch_asset's checks (fetch_asset uses
// it; so does a reader of a recording's assets). Errors name `source` (the asset's subject).
class AssetJoiner {
 public:
  explicit AssetJoiner(std::string source);
  // The chunk that add() takes next (0 first), and whether every chunk is in.
  std::uint32_t next_chunk() const { return next_; }
  bool complete() const { return next_ > 0 && next_ == first_.chunk_count; }
  std::uint32_t chunk_count() const { return next_ > 0 ? first_.chunk_count : 0; }  // 0 until chunk 0 is in
  // Takes a parsed reply: it must be kOk (else kInvalid, field "status", or kIo, field "id", for
  // kUnknownAsset; the reason quoted), answer next_chunk() (field "chunk") and agree with chunk
  // 0's total_bytes and chunk_bytes (those fields). Not after complete().
  Status add(const AssetReplyView& reply);
  // The joined bytes, checked against the announce's size and sha256 (kChecksum, those fields).
  // kInvalid (field "chunk") unless complete().
  Result<std::vector<std::uint8_t>> finish(const schema::AssetInfo& expected) &&;

 private:
  std::string source_;
  AssetReplyHeader first_;
  std::uint32_t next_ = 0;
  std::vector<std::uint8_t> bytes_;
};

// --- Serving.

struct AssetServerOptions {
  // Payload bytes per reply, kMinAssetChunkBytes..kMaxAssetChunkBytes.
  std::size_t chunk_bytes = kDefaultAssetChunkBytes;
};

struct AssetServerStats {
  std::uint64_t requests = 0;       // requests received (including those refused below)
  std::uint64_t chunks_served = 0;  // kOk replies
  std::uint64_t unknown_asset = 0;  // kUnknownAsset replies
  // Refused requests: a malformed payload (answered kBadRequest), a chunk index out of range
  // (kNoSuchChunk), no reply subject or above kAssetRequestBytes * 8 bytes (not answered).
  std::uint64_t malformed = 0;
  bool operator==(const AssetServerStats&) const = default;
};

class AssetServer {
 public:
  // Starts answering avateer.<room>.<user>._asset.> on `client`. Fails (kInvalid) on a bad room,
  // user or chunk size (field "room", "user", "chunk_bytes"), (kIo) when the connection is closed.
  static Result<AssetServer> start(Client& client, std::string_view room, std::string_view user, const AssetServerOptions& options = {});

  AssetServer(AssetServer&&) noexcept;
  AssetServer& operator=(AssetServer&&) noexcept;
  AssetServer(const AssetServer&) = delete;
  AssetServer& operator=(const AssetServer&) = delete;
  ~AssetServer();  // stops serving; returns once no reply is being built

  // Serves `bytes` under `id` (replacing an asset of that id) and returns its AssetInfo (sha256
  // computed here) for the announce. Fails (kInvalid) on a bad id or kind (field "id" / "kind"),
  // (kTooLarge) above kMaxAssetBytes.
  Result<schema::AssetInfo> add(std::string_view id, std::string_view kind, std::vector<std::uint8_t> bytes);
  // Stops serving `id`; false when it was not served.
  bool remove(std::string_view id);
  // What is served, sorted by id.
  std::vector<schema::AssetInfo> assets() const;
  AssetServerStats stats() const;

  struct State;  // defined in net/src

 private:
  explicit AssetServer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// --- Fetching.

// Fetches asset `expected.id` of `user` in `room`, chunk by chunk (one request each, sent one
// after another), within `timeout` in all, and checks it against `expected`.
// Failures (source = the asset subject):
//   kInvalid   bad room, user or id; expected.sha256 not 64 lowercase hex digits; timeout <= 0;
//              a malformed reply, or one that contradicts the earlier chunks (the header field);
//              the server refused the request (kBadRequest, kNoSuchChunk: its reason quoted)
//   kTooLarge  expected.size above kMaxAssetBytes
//   kIo        no responder, no reply in time, the connection closed; the server does not have
//              this asset (field "id")
//   kChecksum  the server's size differs from expected.size (field "size"), or the SHA-256 of
//              the bytes differs from expected.sha256 (field "sha256"; both digests quoted)
Result<std::vector<std::uint8_t>> fetch_asset(Client& client, std::string_view room, std::string_view user, const schema::AssetInfo& expected,
                                              std::chrono::milliseconds timeout);

}  // namespace avateer::net
