// libFuzzer target: asset requests and replies (net/assets.h) are untrusted bytes, parsed by the
// AssetServer and by fetch_asset(). Whatever parses must re-encode to exactly the input, and a
// parsed kOk reply must describe a chunk that lies inside its asset. Verdict: it parses as a
// request or as a reply.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "avateer/net/assets.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  using namespace avateer::net;
  const std::span<const std::uint8_t> bytes = input;
  const std::uint8_t* data = input.data();
  const std::size_t size = input.size();
  const std::string source = "avateer.fuzz.user._asset.x";

  auto request = parse_asset_request(bytes, source);
  if (request) {
    const auto again = encode_asset_request(*request);
    if (size != again.size() || !std::equal(again.begin(), again.end(), data)) std::abort();
  }

  auto reply = parse_asset_reply(bytes, source);
  if (reply) {
    const AssetReplyHeader& h = reply->header;
    if (reply->payload.size() != h.payload_bytes) std::abort();
    if (h.status == AssetReplyStatus::kOk) {
      if (h.chunk >= h.chunk_count || h.total_bytes > kMaxAssetBytes) std::abort();
      if (std::uint64_t{h.chunk} * h.chunk_bytes + h.payload_bytes > h.total_bytes) std::abort();
    }
    const std::vector<std::uint8_t> again = encode_asset_reply(h, reply->payload);
    if (again.size() != size || !std::equal(again.begin(), again.end(), data)) std::abort();
  }
  if (request || reply) return avateer::Ok{};
  return reply.error();
}
