// Asset fetch: the chunk codec, and AssetServer + fetch_asset() through a real nats-server with
// the default max_payload (1 MiB), so that a 1.5 MB asset has to travel in chunks.
#include "avateer/net/assets.h"

#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <string>

#include "avateer/data_schema/files.h"
#include "net_test_support.h"

namespace avateer::net {
namespace {

using namespace std::chrono_literals;

std::vector<std::uint8_t> random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

// --- codec (no network)

TEST(AssetCodec, RequestRoundTripsAndRejectsOtherBytes) {
  const auto bytes = encode_asset_request({7});
  auto back = parse_asset_request(bytes, "s");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->chunk, 7u);
  EXPECT_FALSE(parse_asset_request({}, "s"));
  EXPECT_FALSE(parse_asset_request(std::span(bytes).first(7), "s"));
  auto wrong = bytes;
  wrong[3] = '2';
  auto bad = parse_asset_request(wrong, "avateer.lab.alice._asset.x");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().source(), "avateer.lab.alice._asset.x");
  EXPECT_EQ(bad.error().field(), "magic");
}

TEST(AssetCodec, ReplyHeaderMustDescribeItsChunk) {
  const std::vector<std::uint8_t> payload(1024, 0xab);
  AssetReplyHeader h{.total_bytes = 2048 + 10, .chunk = 1, .chunk_count = 3, .chunk_bytes = 1024};
  auto ok = parse_asset_reply(encode_asset_reply(h, payload), "s");
  ASSERT_TRUE(ok) << ok.error().message();
  EXPECT_EQ(ok->header.payload_bytes, 1024u);
  EXPECT_EQ(ok->payload.size(), 1024u);

  auto field_of = [&](AssetReplyHeader x, std::span<const std::uint8_t> p) {
    auto r = parse_asset_reply(encode_asset_reply(x, p), "s");
    return r ? std::string("(parsed)") : r.error().field();
  };
  AssetReplyHeader x = h;
  x.chunk_count = 4;
  EXPECT_EQ(field_of(x, payload), "chunk_count");
  x = h;
  x.chunk = 3;
  EXPECT_EQ(field_of(x, payload), "chunk");
  x = h;
  x.chunk = 2;  // the last chunk holds 10 bytes
  EXPECT_EQ(field_of(x, payload), "payload_bytes");
  x = h;
  x.chunk_bytes = 16;
  EXPECT_EQ(field_of(x, payload), "chunk_bytes");
  x = h;
  x.total_bytes = kMaxAssetBytes + 1;
  EXPECT_EQ(field_of(x, payload), "total_bytes");
  x = {};
  x.status = AssetReplyStatus::kUnknownAsset;
  x.chunk = 1;
  EXPECT_EQ(field_of(x, {}), "status");

  std::vector<std::uint8_t> lying = encode_asset_reply(h, payload);
  lying.pop_back();  // payload_bytes now says one more than the message holds
  EXPECT_FALSE(parse_asset_reply(lying, "s"));
  EXPECT_FALSE(parse_asset_reply(std::span(lying).first(31), "s"));
  EXPECT_EQ(asset_chunk_count(0, 1024), 1u);
  EXPECT_EQ(asset_chunk_count(1024, 1024), 1u);
  EXPECT_EQ(asset_chunk_count(1025, 1024), 2u);
}

TEST(AssetCodec, SubjectsNeedUsableIds) {
  EXPECT_EQ(asset_subject("lab", "alice", "face.v1").value(), "avateer.lab.alice._asset.face.v1");
  EXPECT_EQ(asset_subject("lab", "alice", "a..b").error().field(), "id");
  EXPECT_EQ(asset_subject("lab", "alice", "a.").error().field(), "id");
  EXPECT_EQ(asset_subject("lab", "al ice", "a").error().field(), "user");
  EXPECT_EQ(asset_subject("l*b", "alice", "a").error().field(), "room");
}

// --- through a server

class Assets : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = LocalServer::start(testing::server_options());  // max_payload: the default 1 MiB
    ASSERT_TRUE(s) << s.error().message();
    server_.emplace(std::move(s).value());
    auto a = Client::connect(server_->url(), {.name = "asset-server"});
    auto b = Client::connect(server_->url(), {.name = "asset-fetcher"});
    ASSERT_TRUE(a && b);
    owner_.emplace(std::move(a).value());
    fetcher_.emplace(std::move(b).value());
    auto assets = AssetServer::start(*owner_, "lab", "alice");
    ASSERT_TRUE(assets) << assets.error().message();
    assets_.emplace(std::move(assets).value());
    ASSERT_TRUE(owner_->flush(2000ms));
  }

  std::optional<LocalServer> server_;
  std::optional<Client> owner_, fetcher_;
  std::optional<AssetServer> assets_;
};

TEST_F(Assets, FetchesAMultiChunkAssetAndChecksIt) {
  const std::vector<std::uint8_t> bytes = random_bytes(1'500'000, 1);  // 6 chunks of 256 KiB
  auto info = assets_->add("alice_face.v1", "template", bytes);
  ASSERT_TRUE(info) << info.error().message();
  EXPECT_EQ(info->size, bytes.size());
  EXPECT_EQ(info->sha256, schema::sha256_hex(std::span<const std::uint8_t>(bytes)));
  EXPECT_EQ(assets_->assets(), std::vector<schema::AssetInfo>{*info});

  auto got = fetch_asset(*fetcher_, "lab", "alice", *info, 10s);
  ASSERT_TRUE(got) << got.error().message();
  EXPECT_TRUE(*got == bytes);
  EXPECT_EQ(assets_->stats(), (AssetServerStats{.requests = 6, .chunks_served = 6}));

  // An empty asset is one empty chunk.
  auto empty = assets_->add("empty", "avatar", {});
  ASSERT_TRUE(empty);
  auto none = fetch_asset(*fetcher_, "lab", "alice", *empty, 5s);
  ASSERT_TRUE(none) << none.error().message();
  EXPECT_TRUE(none->empty());
}

TEST_F(Assets, AWrongHashOrSizeIsAChecksumError) {
  auto info = assets_->add("avatar", "avatar", random_bytes(300'000, 2));
  ASSERT_TRUE(info);
  schema::AssetInfo wrong = *info;
  wrong.sha256 = schema::sha256_hex(std::string_view("something else"));
  auto r = fetch_asset(*fetcher_, "lab", "alice", wrong, 5s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kChecksum);
  EXPECT_EQ(r.error().field(), "sha256");
  EXPECT_EQ(r.error().source(), "avateer.lab.alice._asset.avatar");

  wrong = *info;
  wrong.size += 1;
  r = fetch_asset(*fetcher_, "lab", "alice", wrong, 5s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kChecksum);
  EXPECT_EQ(r.error().field(), "size");

  wrong = *info;
  wrong.sha256 = "not-hex";
  r = fetch_asset(*fetcher_, "lab", "alice", wrong, 5s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
}

TEST_F(Assets, UnknownAssetOrUserIsAClearError) {
  ASSERT_TRUE(assets_->add("known", "template", random_bytes(10, 3)));
  schema::AssetInfo missing{"missing", "template", schema::sha256_hex(std::string_view("")), 0};
  auto r = fetch_asset(*fetcher_, "lab", "alice", missing, 5s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kIo);
  EXPECT_EQ(r.error().field(), "id");
  EXPECT_NE(r.error().message().find("avateer.lab.alice._asset.missing"), std::string::npos) << r.error().message();
  EXPECT_EQ(assets_->stats().unknown_asset, 1u);

  // Nobody serves bob: the server says so at once.
  const auto t0 = std::chrono::steady_clock::now();
  auto nobody = fetch_asset(*fetcher_, "lab", "bob", missing, 5s);
  ASSERT_FALSE(nobody);
  EXPECT_EQ(nobody.error().kind(), ErrorKind::kIo);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);

  EXPECT_TRUE(assets_->remove("known"));
  EXPECT_FALSE(assets_->remove("known"));
  EXPECT_TRUE(assets_->assets().empty());
}

TEST_F(Assets, HostileRequestsAreCountedAndRefused) {
  auto info = assets_->add("face", "template", random_bytes(5000, 4));
  ASSERT_TRUE(info);
  const std::string subject = "avateer.lab.alice._asset.face";

  auto garbage = fetcher_->request(subject, bytes_of("AVQ1\xff"), 2000ms);
  ASSERT_TRUE(garbage) << garbage.error().message();
  auto refused = parse_asset_reply(*garbage, subject);
  ASSERT_TRUE(refused) << refused.error().message();
  EXPECT_EQ(refused->header.status, AssetReplyStatus::kBadRequest);

  const auto beyond = encode_asset_request({0xffffffffu});
  auto out_of_range = fetcher_->request(subject, beyond, 2000ms);
  ASSERT_TRUE(out_of_range);
  EXPECT_EQ(parse_asset_reply(*out_of_range, subject)->header.status, AssetReplyStatus::kNoSuchChunk);

  // Too large to be a request: counted by the subscription, not answered.
  auto huge = fetcher_->request(subject, std::vector<std::uint8_t>(100'000, 'A'), 300ms);
  EXPECT_FALSE(huge);

  // Still serving.
  auto got = fetch_asset(*fetcher_, "lab", "alice", *info, 5s);
  ASSERT_TRUE(got) << got.error().message();
  EXPECT_TRUE(testing::wait_until([&] { return assets_->stats().malformed == 3; }));
  const AssetServerStats s = assets_->stats();
  EXPECT_EQ(s.malformed, 3u);
  EXPECT_EQ(s.chunks_served, 1u);  // 5000 bytes: one 256 KiB chunk
}

TEST_F(Assets, BadNamesAndOptionsAreRefused) {
  auto room = AssetServer::start(*owner_, "la b", "alice");
  ASSERT_FALSE(room);
  EXPECT_EQ(room.error().field(), "room");
  auto chunk = AssetServer::start(*owner_, "lab", "alice", {.chunk_bytes = 10});
  ASSERT_FALSE(chunk);
  EXPECT_EQ(chunk.error().field(), "chunk_bytes");
  auto id = assets_->add("a..b", "template", {});
  ASSERT_FALSE(id);
  EXPECT_EQ(id.error().field(), "id");
  auto kind = assets_->add("ok", "", {});
  ASSERT_FALSE(kind);
  EXPECT_EQ(kind.error().field(), "kind");
}

}  // namespace
}  // namespace avateer::net
