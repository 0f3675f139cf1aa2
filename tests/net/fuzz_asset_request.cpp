// libFuzzer target: asset requests and replies (net/assets.h) are untrusted bytes, parsed by the
// AssetServer and by fetch_asset(). Whatever parses must re-encode to exactly the input, and a
// parsed kOk reply must describe a chunk that lies inside its asset.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "avateer/net/assets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace avateer::net;
  const std::span<const std::uint8_t> bytes(data, size);
  const std::string source = "avateer.fuzz.user._asset.x";

  if (auto request = parse_asset_request(bytes, source)) {
    const auto again = encode_asset_request(*request);
    if (size != again.size() || !std::equal(again.begin(), again.end(), data)) std::abort();
  }

  if (auto reply = parse_asset_reply(bytes, source)) {
    const AssetReplyHeader& h = reply->header;
    if (reply->payload.size() != h.payload_bytes) std::abort();
    if (h.status == AssetReplyStatus::kOk) {
      if (h.chunk >= h.chunk_count || h.total_bytes > kMaxAssetBytes) std::abort();
      if (std::uint64_t{h.chunk} * h.chunk_bytes + h.payload_bytes > h.total_bytes) std::abort();
    }
    const std::vector<std::uint8_t> again = encode_asset_reply(h, reply->payload);
    if (again.size() != size || !std::equal(again.begin(), again.end(), data)) std::abort();
  }
  return 0;
}
