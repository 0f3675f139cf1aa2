// Assets without a network: asset_replies() (what an AssetServer answers, and what a recording
// carries), AssetJoiner (what fetch_asset and a recording's reader join them with), and asset
// subjects (net/assets.h; data-schema/docs/recording.md, "Assets in a recording").
#include <gtest/gtest.h>

#include <random>

#include "avateer/data_schema/files.h"
#include "avateer/net/assets.h"

namespace avateer::net {
namespace {

std::vector<std::uint8_t> random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

schema::AssetInfo info_of(const std::vector<std::uint8_t>& bytes) { return {"a.glb", "template", schema::sha256_hex(bytes), bytes.size()}; }

Result<std::vector<std::uint8_t>> join(const std::vector<std::vector<std::uint8_t>>& replies, const schema::AssetInfo& expected) {
  AssetJoiner j("avateer.lab.alice._asset.a.glb");
  for (const auto& r : replies) {
    auto parsed = parse_asset_reply(r, "s");
    if (!parsed) return parsed.error();
    if (Status s = j.add(*parsed); !s) return s.error();
  }
  return std::move(j).finish(expected);
}

TEST(AssetChunks, RepliesServeTheBytesInChunksAndJoinBack) {
  const auto bytes = random_bytes(600'000, 3);
  auto replies = asset_replies(bytes);
  ASSERT_TRUE(replies) << replies.error().message();
  ASSERT_EQ(replies->size(), 3u);  // 256 KiB chunks
  for (std::size_t i = 0; i < replies->size(); ++i) {
    auto r = parse_asset_reply((*replies)[i], "s");
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_EQ(r->header.status, AssetReplyStatus::kOk);
    EXPECT_EQ(r->header.chunk, i);
    EXPECT_EQ(r->header.chunk_count, 3u);
    EXPECT_EQ(r->header.total_bytes, bytes.size());
    EXPECT_EQ(r->header.chunk_bytes, kDefaultAssetChunkBytes);
  }
  auto joined = join(*replies, info_of(bytes));
  ASSERT_TRUE(joined) << joined.error().message();
  EXPECT_EQ(*joined, bytes);

  auto small_chunks = asset_replies(bytes, 1024);
  ASSERT_TRUE(small_chunks);
  EXPECT_EQ(small_chunks->size(), (bytes.size() + 1023) / 1024);
  EXPECT_EQ(join(*small_chunks, info_of(bytes)).value(), bytes);
}

TEST(AssetChunks, AnEmptyAssetIsOneEmptyChunk) {
  const std::vector<std::uint8_t> empty;
  auto replies = asset_replies(empty);
  ASSERT_TRUE(replies);
  ASSERT_EQ(replies->size(), 1u);
  EXPECT_EQ((*replies)[0].size(), kAssetReplyHeaderBytes);
  auto joined = join(*replies, info_of(empty));
  ASSERT_TRUE(joined) << joined.error().message();
  EXPECT_TRUE(joined->empty());
}

TEST(AssetChunks, ABadChunkSizeIsRefused) {
  auto r = asset_replies(random_bytes(10, 1), 100);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "chunk_bytes");
}

TEST(AssetChunks, TheJoinerRefusesWhatAFetcherRefuses) {
  const auto bytes = random_bytes(5000, 4);
  const auto replies = asset_replies(bytes, 1024).value();  // 5 chunks
  auto field = [&](const std::vector<std::vector<std::uint8_t>>& rs, const schema::AssetInfo& expected) {
    auto r = join(rs, expected);
    return r ? std::string("(joined)") : r.error().field();
  };
  EXPECT_EQ(field({replies[1]}, info_of(bytes)), "chunk");                          // chunk 0 first
  EXPECT_EQ(field({replies[0], replies[2]}, info_of(bytes)), "chunk");              // in order
  EXPECT_EQ(field({replies.begin(), replies.end() - 1}, info_of(bytes)), "chunk");  // incomplete
  auto wrong_size = info_of(bytes);
  wrong_size.size = 4999;
  EXPECT_EQ(field(replies, wrong_size), "size");
  auto wrong_hash = info_of(bytes);
  wrong_hash.sha256 = std::string(64, '0');
  EXPECT_EQ(field(replies, wrong_hash), "sha256");
  // A chunk of another version of the asset.
  const auto other = asset_replies(random_bytes(6000, 5), 1024).value();
  EXPECT_EQ(field({replies[0], other[1]}, info_of(bytes)), "total_bytes");
  // A refusal instead of a chunk.
  AssetJoiner j("s");
  AssetReplyHeader unknown{.status = AssetReplyStatus::kUnknownAsset};
  const auto refusal = encode_asset_reply(unknown, std::vector<std::uint8_t>{'n', 'o'});
  Status s = j.add(parse_asset_reply(refusal, "s").value());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::kIo);
  EXPECT_EQ(s.error().field(), "id");
}

TEST(AssetChunks, AssetSubjectsParseBackToTheirParts) {
  const std::string subject = asset_subject("lab", "alice", "avateer-default.manifest.json").value();
  auto parts = parse_asset_subject(subject);
  ASSERT_TRUE(parts) << parts.error().message();
  EXPECT_EQ(*parts, (AssetSubject{"lab", "alice", "avateer-default.manifest.json"}));
  for (const char* other :
       {"avateer.lab.alice.face", "avateer.lab.alice._asset", "avateer.lab.alice._asset.", "avateer.lab._who", "avateer.l*b.alice._asset.x",
        "avateer.lab.alice._assets.x", "other.lab.alice._asset.x", "avateer.lab.alice._asset.a..b"}) {
    EXPECT_FALSE(parse_asset_subject(other)) << other;
  }
}

}  // namespace
}  // namespace avateer::net
