#include <gtest/gtest.h>

#include <random>

#include "avateer/data_schema/landmark_packing.h"
#include "fixtures.h"

namespace avateer::schema {
namespace {

// A cut message is rejected, or (when only trailing alignment padding was cut, which FlatBuffers
// never reads) decodes to exactly the original. It never decodes to something else.
template <class Decode>
void expect_every_truncation_rejected(const std::vector<std::uint8_t>& bytes, Decode decode) {
  const auto whole = decode(bytes, "whole");
  ASSERT_TRUE(whole);
  int accepted = 0;
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto r = decode(std::span(bytes.data(), n), "cut");
    if (!r) continue;
    ++accepted;
    EXPECT_EQ(r.value(), whole.value()) << "a message cut to " << n << " of " << bytes.size() << " bytes decoded differently";
    EXPECT_GE(n + 8, bytes.size()) << "only padding at the very end may be cut";
  }
  EXPECT_LE(accepted, 7);
}

// Random corruption must never crash; whatever decodes must have passed validation.
template <class Decode>
void corrupt_randomly(const std::vector<std::uint8_t>& bytes, Decode decode) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3000; ++trial) {
    auto d = bytes;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) d[rng() % d.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    (void)decode(d, "corrupt");
  }
}

TEST(SkeletonFrame, RoundTripIsExact) {
  const SkeletonFrame f = fixtures::skeleton();
  auto bytes = encode_skeleton_frame(f);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = decode_skeleton_frame(*bytes, "avateer.lab.alice.body");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, f);
  EXPECT_EQ(identify_message(*bytes), MessageKind::kSkeletonFrame);
}

// A file source's own time travels beside the capture time (wire.md "Time"); absent stays absent,
// and a negative one is refused, named, by the encoder and the decoder.
TEST(SkeletonFrame, MediaTimeIsOptionalAndNotNegative) {
  SkeletonFrame f = fixtures::skeleton();
  EXPECT_FALSE(decode_skeleton_frame(encode_skeleton_frame(f).value(), "s")->media_time_ns);
  f.media_time_ns = 1'234'567'890;
  auto back = decode_skeleton_frame(encode_skeleton_frame(f).value(), "s");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->media_time_ns, f.media_time_ns);
  f.media_time_ns = -1;
  auto bad = encode_skeleton_frame(f);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "media_time_ns");
}

TEST(FaceFrame, MediaTimeIsOptionalAndNotNegative) {
  FaceFrame f = fixtures::face_frame(68, 120);
  EXPECT_FALSE(decode_face_frame(encode_face_frame(f).value(), "s")->media_time_ns);
  f.media_time_ns = 40'000'000;
  auto back = decode_face_frame(encode_face_frame(f).value(), "s");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->media_time_ns, f.media_time_ns);
  f.media_time_ns = -5;
  auto bad = encode_face_frame(f);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "media_time_ns");
}

TEST(SkeletonFrame, JointOrderAndHierarchy) {
  EXPECT_STREQ(joint_name(SkeletonJoint::kTorso), "torso");
  EXPECT_STREQ(joint_name(SkeletonJoint::kLeftCollar), "left_collar");
  EXPECT_STREQ(joint_name(SkeletonJoint::kRightFoot), "right_foot");
  EXPECT_FALSE(joint_parent(SkeletonJoint::kTorso).has_value());
  EXPECT_EQ(joint_parent(SkeletonJoint::kHead), SkeletonJoint::kNeck);
  EXPECT_EQ(joint_parent(SkeletonJoint::kLeftWrist), SkeletonJoint::kLeftElbow);
  EXPECT_EQ(joint_parent(SkeletonJoint::kRightHip), SkeletonJoint::kTorso);
  // Parents come before children in the traversal order.
  for (int i = 1; i < kSkeletonJointCount; ++i) EXPECT_LT(static_cast<int>(*joint_parent(static_cast<SkeletonJoint>(i))), i);
}

TEST(SkeletonFrame, Malformed) {
  auto bytes = encode_skeleton_frame(fixtures::skeleton()).value();
  expect_every_truncation_rejected(bytes, decode_skeleton_frame);
  corrupt_randomly(bytes, decode_skeleton_frame);
  SkeletonFrame f = fixtures::skeleton();
  f.joints[3].position.x() = std::nanf("");
  auto e = encode_skeleton_frame(f);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().field().find("joints[3]"), std::string::npos);
  f = fixtures::skeleton();
  f.user = "no spaces";
  EXPECT_FALSE(encode_skeleton_frame(f));
  f = fixtures::skeleton();
  f.joints[0].orientation = Eigen::Matrix3f::Identity() * 2.0f;
  EXPECT_FALSE(encode_skeleton_frame(f));
  // Another message's bytes are not a skeleton.
  auto face = encode_face_frame(fixtures::face_frame()).value();
  auto r = decode_skeleton_frame(face, "s");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "file_identifier");
}

TEST(FaceFrame, RoundTripWithinTheQuantisationTarget) {
  const FaceFrame f = fixtures::face_frame();
  auto bytes = encode_face_frame(f);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = decode_face_frame(*bytes, "avateer.lab.bob.face");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->user, f.user);
  EXPECT_EQ(back->sequence, f.sequence);
  EXPECT_EQ(back->template_id, f.template_id);
  EXPECT_EQ(back->head_pose, f.head_pose);
  EXPECT_EQ(back->weights, f.weights);
  EXPECT_EQ(back->fit_quality, f.fit_quality);
  EXPECT_TRUE(back->visible.empty());  // all visible
  const Eigen::ArrayX2d err = back->landmarks - f.landmarks;
  EXPECT_LE(std::sqrt(err.col(0).square().mean()), 0.05);
  EXPECT_LE(std::sqrt(err.col(1).square().mean()), 0.05);
  // 500 landmarks of a 300 px face: 11 bits per coordinate, 1375 bytes of landmark data; the
  // rest (ids, pose, weights by name, FlatBuffers tables) stays under 300 bytes.
  const PackedLandmarks packed = pack_landmarks(f.landmarks).value();
  EXPECT_EQ(packed.bits_x, 11);
  EXPECT_EQ(packed.bits_y, 11);
  EXPECT_EQ(packed.data.size(), 1375u);
  EXPECT_LT(bytes->size(), packed.data.size() + 300) << "bytes per FaceFrame";
}

TEST(FaceFrame, OptionalFieldsAndVisibility) {
  FaceFrame f = fixtures::face_frame(68, 120);
  f.head_pose.reset();
  f.weights.clear();
  f.fit_quality.reset();
  f.visible.assign(68, true);
  f.visible[5] = f.visible[67] = false;
  auto back = decode_face_frame(encode_face_frame(f).value(), "s");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_FALSE(back->head_pose);
  EXPECT_FALSE(back->fit_quality);
  EXPECT_TRUE(back->weights.empty());
  EXPECT_EQ(back->visible, f.visible);
}

// A frame in which the capturer found no face: no landmarks, no pose, no weights, quality 0.
TEST(FaceFrame, AFrameWithoutAFace) {
  FaceFrame f = fixtures::face_frame(68, 120);
  f.landmarks.resize(0, 2);
  f.visible.clear();
  f.head_pose.reset();
  f.weights.clear();
  f.fit_quality.reset();
  auto bytes = encode_face_frame(f);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = decode_face_frame(*bytes, "s");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->landmarks.rows(), 0);
  ASSERT_TRUE(back->fit_quality);
  EXPECT_EQ(*back->fit_quality, 0.0f);
  EXPECT_EQ(back->sequence, f.sequence);
  EXPECT_EQ(back->user, f.user);
  // Without landmarks there is nothing to pose or weigh: refused when sending.
  FaceFrame posed = f;
  posed.head_pose = HeadPose{};
  EXPECT_EQ(encode_face_frame(posed).error().field(), "landmarks");
  FaceFrame weighed = f;
  weighed.weights = {{"AU12_L", 0.5f}};
  EXPECT_EQ(encode_face_frame(weighed).error().field(), "landmarks");
  FaceFrame sure = f;
  sure.fit_quality = 0.5f;
  EXPECT_EQ(encode_face_frame(sure).error().field(), "fit_quality");
}

TEST(FaceFrame, Malformed) {
  auto bytes = encode_face_frame(fixtures::face_frame(68, 100)).value();
  expect_every_truncation_rejected(bytes, decode_face_frame);
  corrupt_randomly(bytes, decode_face_frame);
  FaceFrame f = fixtures::face_frame();
  f.weights[0].value = std::nanf("");
  EXPECT_FALSE(encode_face_frame(f));
  f = fixtures::face_frame();
  f.head_pose->rotation.coeffs() *= 2.0f;
  auto e = encode_face_frame(f);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().field(), "head_pose.rotation");
  f = fixtures::face_frame();
  f.landmarks(3, 0) = INFINITY;
  EXPECT_FALSE(encode_face_frame(f));
}

TEST(LandmarkPacking, FewestBitsMeetingTheTarget) {
  std::mt19937 rng(3);
  for (double size : {20.0, 100.0, 300.0, 1000.0, 4000.0}) {
    std::uniform_real_distribution<double> u(0, size);
    Eigen::MatrixX2d p(500, 2);
    for (int i = 0; i < 500; ++i) p.row(i) << 50 + u(rng), 70 + u(rng);
    PackingReport rep;
    auto packed = pack_landmarks(p, 0.05, &rep);
    ASSERT_TRUE(packed);
    EXPECT_LE(rep.rms_x, 0.05);
    EXPECT_LE(rep.rms_y, 0.05);
    auto back = unpack_landmarks(*packed);
    ASSERT_TRUE(back);
    const Eigen::ArrayX2d err = *back - p;
    EXPECT_LE(std::sqrt(err.col(0).square().mean()), 0.05) << size;
    // One bit fewer would miss the target (so the choice is the fewest).
    const int bits = packed->bits_x;
    ASSERT_GT(bits, 0);
    const double step_fewer = packed->extent_x / ((1u << (bits - 1)) - 1.0);
    EXPECT_GT(step_fewer / std::sqrt(12.0), 0.045) << "size " << size << " bits " << bits;
  }
}

TEST(LandmarkPacking, DegenerateBoxesAndBadPackets) {
  Eigen::MatrixX2d same = Eigen::MatrixX2d::Constant(10, 2, 42.0);
  auto p = pack_landmarks(same);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->bits_x, 0);
  EXPECT_TRUE(p->data.empty());
  EXPECT_LT((unpack_landmarks(*p).value().array() - 42.0).abs().maxCoeff(), 1e-4);
  PackedLandmarks bad = pack_landmarks(fixtures::face_frame(50).landmarks).value();
  bad.data.pop_back();
  EXPECT_FALSE(unpack_landmarks(bad));
  bad = pack_landmarks(fixtures::face_frame(50).landmarks).value();
  bad.bits_x = 40;
  EXPECT_FALSE(unpack_landmarks(bad));
  bad = pack_landmarks(fixtures::face_frame(50).landmarks).value();
  bad.extent_y = NAN;
  EXPECT_FALSE(unpack_landmarks(bad));
}

TEST(TextureFrame, RoundTripAndRejections) {
  TextureFrame t{"bob", 9, {0xFF, 0xD8, 0xFF, 0xE0, 1, 2, 3, 0xFF, 0xD9}};
  auto bytes = encode_texture_frame(t);
  ASSERT_TRUE(bytes);
  auto back = decode_texture_frame(*bytes, "s");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, t);
  expect_every_truncation_rejected(*bytes, decode_texture_frame);
  corrupt_randomly(*bytes, decode_texture_frame);
  t.jpeg = {1, 2, 3, 4};
  EXPECT_FALSE(encode_texture_frame(t));
}

TEST(ChannelAnnounce, RoundTripAndRejections) {
  const ChannelAnnounce a = fixtures::announce();
  auto bytes = encode_channel_announce(a);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = decode_channel_announce(*bytes, "avateer.lab-1.alice.announce");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, a);
  expect_every_truncation_rejected(*bytes, decode_channel_announce);
  corrupt_randomly(*bytes, decode_channel_announce);
  ChannelAnnounce b = a;
  b.assets[0].sha256 = "ABC";
  auto e = encode_channel_announce(b);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().field(), "assets[0].sha256");
  b = a;
  b.streams.push_back(StreamKind::kBody);
  EXPECT_FALSE(encode_channel_announce(b));
  b = a;
  b.announce_period_ms = 0;
  EXPECT_FALSE(encode_channel_announce(b));
  // An asset id is a file name for a renderer's cache: none that leaves the folder gets through.
  for (const char* id : {"..", ".", "a/b", "../x", ""}) {
    b = a;
    b.assets[0].id = id;
    auto bad_id = encode_channel_announce(b);
    ASSERT_FALSE(bad_id) << id;
    EXPECT_EQ(bad_id.error().field(), "assets[0].id") << id;
  }
}

// libnats hands payloads over at any address; decoding must not depend on alignment (UBSan checks
// the reads in the sanitizer build).
TEST(Wire, DecodesFromAnyAddress) {
  const auto face = encode_face_frame(fixtures::face_frame(68, 100)).value();
  const auto body = encode_skeleton_frame(fixtures::skeleton()).value();
  const auto announce = encode_channel_announce(fixtures::announce()).value();
  for (std::size_t offset = 0; offset < 8; ++offset) {
    std::vector<std::uint8_t> buf(offset + face.size() + body.size() + announce.size());
    std::copy(face.begin(), face.end(), buf.begin() + offset);
    auto f = decode_face_frame(std::span(buf.data() + offset, face.size()), "s");
    ASSERT_TRUE(f) << "offset " << offset << ": " << f.error().message();
    std::copy(body.begin(), body.end(), buf.begin() + offset);
    EXPECT_EQ(decode_skeleton_frame(std::span(buf.data() + offset, body.size()), "s").value(), fixtures::skeleton());
    std::copy(announce.begin(), announce.end(), buf.begin() + offset);
    EXPECT_EQ(decode_channel_announce(std::span(buf.data() + offset, announce.size()), "s").value(), fixtures::announce());
  }
}

TEST(Wire, OversizedMessagesAreRefusedFirst) {
  std::vector<std::uint8_t> big(kMaxMessageBytes + 1, 0);
  auto r = decode_face_frame(big, "avateer.x.y.face");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kTooLarge);
  EXPECT_NE(r.error().message().find("avateer.x.y.face"), std::string::npos);
}

}  // namespace
}  // namespace avateer::schema
