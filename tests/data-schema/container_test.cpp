#include <gtest/gtest.h>

#include <cstring>

#include "avateer/data_schema/files.h"
#include "fixtures.h"
#include "testing.h"

namespace avateer::schema {
namespace {

std::vector<std::uint8_t> good_bytes() { return encode_container(fixtures::container()).value(); }

TEST(Container, RoundTripThroughAFile) {
  testing::ScratchDir dir;
  const Container c = fixtures::container();
  ASSERT_TRUE(write_container(dir / "m.avtm", c));
  auto back = read_container(dir / "m.avtm");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, c);
  ByteReader r(back->find("mean_shape")->bytes, "m.avtm: mean_shape");
  EXPECT_EQ(r.u32("count").value(), 68u);
  EXPECT_EQ(r.f64_array("mean", 10).value(), (std::vector<double>{1.5, -2.25, 3.0}));
  EXPECT_EQ(r.string("greeting").value(), "hello");
  EXPECT_TRUE(r.finish("mean_shape"));
}

TEST(Container, EveryTruncationIsAnError) {
  const auto bytes = good_bytes();
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto r = decode_container(std::span(bytes.data(), n), "cut.avtm");
    ASSERT_FALSE(r) << "accepted a container cut to " << n << " of " << bytes.size() << " bytes";
    EXPECT_NE(r.error().message().find("cut.avtm"), std::string::npos);
  }
}

TEST(Container, EverySingleByteCorruptionIsCaught) {
  const auto bytes = good_bytes();
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    auto damaged = bytes;
    damaged[i] ^= 0x5a;
    EXPECT_FALSE(decode_container(damaged, "damaged.avtm")) << "byte " << i;
  }
}

TEST(Container, BadChecksumNamesTheBlock) {
  auto bytes = good_bytes();
  bytes.back() ^= 1;  // last payload byte of "profiles.level0"
  auto r = decode_container(bytes, "m.avtm");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kChecksum);
  EXPECT_NE(r.error().field().find("profiles.level0"), std::string::npos) << r.error().message();
}

TEST(Container, WrongVersionAndMagic) {
  auto bytes = good_bytes();
  auto v2 = bytes;
  v2[8] = 2;
  auto r = decode_container(v2, "v2.avtm");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kVersion);
  EXPECT_EQ(r.error().field(), "container_version");
  auto text = bytes;
  text[4] = '\n';  // a CR lost in text-mode transfer
  r = decode_container(text, "t.avtm");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "magic");
}

TEST(Container, OversizedIsRefusedBeforeReading) {
  ContainerLimits small;
  small.max_block_bytes = 100;
  auto r = decode_container(good_bytes(), "big.avtm", small);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kTooLarge);
  EXPECT_NE(r.error().field().find("profiles.level0"), std::string::npos);
  ContainerLimits tiny_total;
  tiny_total.max_total_bytes = 64;
  EXPECT_EQ(decode_container(good_bytes(), "big.avtm", tiny_total).error().kind(), ErrorKind::kTooLarge);
  testing::ScratchDir dir;
  ASSERT_TRUE(write_container(dir / "m.avtm", fixtures::container()));
  EXPECT_EQ(read_container(dir / "m.avtm", tiny_total).error().kind(), ErrorKind::kTooLarge);
  // A block claiming more bytes than exist (a huge size field) is a truncation, not an allocation.
  auto bytes = good_bytes();
  Container one{"avateer.asm", 1, {{"b", {1, 2, 3}}}};
  auto ob = encode_container(one).value();
  const std::size_t size_at = ob.size() - 3 - 4 - 8;
  const std::uint64_t huge = std::uint64_t{1} << 29;
  std::memcpy(&ob[size_at], &huge, 8);
  r = decode_container(ob, "huge.avtm");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kParse);
}

TEST(Container, WriterRefusesBadNamesAndDuplicates) {
  Container c = fixtures::container();
  c.blocks.push_back(c.blocks[0]);
  EXPECT_FALSE(encode_container(c));
  c = fixtures::container();
  c.blocks[0].name = "bad name";
  EXPECT_FALSE(encode_container(c));
  c = fixtures::container();
  c.format = "";
  EXPECT_FALSE(encode_container(c));
}

TEST(ByteReader, CountsBeyondTheBytesLeftAreRefused) {
  ByteWriter w;
  w.u64(std::uint64_t{1} << 60);  // an f64 array "of 2^60 values" with no values
  auto bytes = w.take();
  ByteReader r(bytes, "blk");
  auto a = r.f64_array("values", std::uint64_t{1} << 62);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message().find("values"), std::string::npos);
}

TEST(Files, AtomicWriteReplacesAndLeavesNoTemporaries) {
  testing::ScratchDir dir;
  ASSERT_TRUE(write_file_atomic(dir / "f.txt", "one"));
  ASSERT_TRUE(write_file_atomic(dir / "f.txt", "two"));
  EXPECT_EQ(read_file(dir / "f.txt", 100).value(), "two");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1);
  auto bad = write_file_atomic(dir / "missing-folder" / "f.txt", "x");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().kind(), ErrorKind::kIo);
  EXPECT_EQ(read_file(dir / "f.txt", 2).error().kind(), ErrorKind::kTooLarge);
  EXPECT_EQ(read_file(dir.path(), 100).error().kind(), ErrorKind::kIo);
}

TEST(Files, Sha256KnownAnswer) {
  EXPECT_EQ(sha256_hex(std::string_view("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  testing::ScratchDir dir;
  ASSERT_TRUE(write_file_atomic(dir / "abc", "abc"));
  EXPECT_EQ(sha256_file(dir / "abc").value(), sha256_hex(std::string_view("abc")));
  EXPECT_TRUE(is_sha256_hex(sha256_hex(std::string_view(""))));
}

}  // namespace
}  // namespace avateer::schema
