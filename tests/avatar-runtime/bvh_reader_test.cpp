// The BVH reader on hand-written inputs: what it keeps, the layouts it accepts, and the errors it
// gives for malformed files (kind, the line and the field, expected vs found).
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <string>

#include "avateer/avatar_runtime/bvh.h"
#include "bvh_fixtures.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

using testing::contains;
using testing::kChainBvh;
using testing::parse_failure;
using testing::replaced;

// The same motion with the source line numbers cleared, to compare layouts that move lines.
BvhMotion without_lines(BvhMotion m) {
  for (BvhJoint& j : m.joints) j.line = 0;
  return m;
}

TEST(BvhReader, ChainKeepsHierarchyChannelsAndMotion) {
  Result<BvhMotion> r = parse_bvh(kChainBvh, "chain.bvh");
  ASSERT_TRUE(r.ok()) << r.error().message();
  const BvhMotion& m = r.value();
  ASSERT_EQ(m.joints.size(), 3u);
  EXPECT_EQ(m.joints[0].name, "Hips");
  EXPECT_EQ(m.joints[1].name, "Spine");
  EXPECT_EQ(m.joints[2].name, "Head");
  EXPECT_EQ(m.joints[0].parent, std::nullopt);
  EXPECT_EQ(m.joints[1].parent, 0);
  EXPECT_EQ(m.joints[2].parent, 1);
  EXPECT_EQ(m.joints[0].line, 2);
  EXPECT_EQ(m.joints[1].line, 6);
  EXPECT_EQ(m.joints[2].line, 10);
  EXPECT_EQ(m.joints[1].offset, Eigen::Vector3d(0, 2, 0));
  EXPECT_EQ(m.joints[2].offset, Eigen::Vector3d(0, 3, 0));
  EXPECT_EQ(m.joints[0].end_site, std::nullopt);
  EXPECT_EQ(m.joints[2].end_site, Eigen::Vector3d(0, 1, 0));
  const std::vector<BvhChannel> six = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition,
                                       BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation};
  const std::vector<BvhChannel> zxy = {BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation};
  EXPECT_EQ(m.joints[0].channels, six);
  EXPECT_EQ(m.joints[1].channels, zxy);
  EXPECT_EQ(m.joints[0].first_column, 0);
  EXPECT_EQ(m.joints[1].first_column, 6);
  EXPECT_EQ(m.joints[2].first_column, 9);
  EXPECT_EQ(m.channel_count, 12);
  EXPECT_EQ(m.frame_count, 2);
  EXPECT_DOUBLE_EQ(m.frame_time, 0.04);
  EXPECT_EQ(m.metres_per_unit, 1.0);
  ASSERT_EQ(m.values.size(), 24u);
  EXPECT_EQ(m.frame(1)[0], 1.0);   // Hips Xposition
  EXPECT_EQ(m.frame(1)[6], 90.0);  // Spine Zrotation
  EXPECT_EQ(m.find_joint("Spine"), 1);
  EXPECT_EQ(m.find_joint("spine"), std::nullopt);
}

TEST(BvhReader, AcceptsAnyWhitespaceLayout) {
  const BvhMotion reference = parse_bvh(kChainBvh, "lf").value();
  // CRLF and lone-CR line ends keep the line numbers.
  std::string crlf, cr;
  for (char c : kChainBvh) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    cr += c == '\n' ? '\r' : c;
  }
  EXPECT_EQ(parse_bvh(crlf, "crlf").value(), reference);
  EXPECT_EQ(parse_bvh(cr, "cr").value(), reference);
  // Tabs, blank lines, a byte-order mark, braces glued to names, everything on few lines, the
  // colons of Frames/Frame Time apart from or glued to their values, trailing spaces, no final LF.
  const std::string squeezed =
      "\xEF\xBB\xBFHIERARCHY\n\n ROOT Hips{\tOFFSET 0 0 0 CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n JOINT\tSpine {OFFSET 0\t2 0\n CHANNELS 3 zrotation XROTATION Yrotation\n"
      "JOINT Head\n{ OFFSET 0 3 0 CHANNELS 3 Zrotation Xrotation Yrotation End Site { OFFSET 0 1 0 }}}}\n"
      "MOTION\nFrames : 2\nFrame Time:0.04   \n\n0 0 0 0 0 0 0 0 0 0 0 0  \n\t1 0 0 0 0 0 +90 0 0 0 0 0";
  Result<BvhMotion> s = parse_bvh(squeezed, "squeezed");
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(without_lines(s.value()), without_lines(reference));
}

TEST(BvhReader, MetresPerUnitScalesOffsetsEndSitesAndPositionsNotRotations) {
  const BvhMotion m = parse_bvh(kChainBvh, "chain", {.metres_per_unit = 0.5}).value();
  EXPECT_EQ(m.metres_per_unit, 0.5);
  EXPECT_EQ(m.joints[1].offset, Eigen::Vector3d(0, 1, 0));      // 2 x 0.5
  EXPECT_EQ(m.joints[2].end_site, Eigen::Vector3d(0, 0.5, 0));  // 1 x 0.5
  EXPECT_EQ(m.frame(1)[0], 0.5);                                // Xposition 1 x 0.5
  EXPECT_EQ(m.frame(1)[6], 90.0);                               // Zrotation stays in degrees
}

TEST(BvhReader, SeveralRootsEachStartATreeAndTheirColumnsFollowInFileOrder) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
      "ROOT B\n{\n OFFSET 5 0 0\n CHANNELS 1 Yrotation\n JOINT C\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.5\n1 2 3 45\n";
  Result<BvhMotion> r = parse_bvh(text, "two_roots");
  ASSERT_TRUE(r.ok()) << r.error().message();
  const BvhMotion& m = r.value();
  ASSERT_EQ(m.joints.size(), 3u);
  EXPECT_EQ(m.joints[0].parent, std::nullopt);
  EXPECT_EQ(m.joints[1].parent, std::nullopt);
  EXPECT_EQ(m.joints[2].parent, 1);
  EXPECT_EQ(m.joints[1].first_column, 3);
  EXPECT_EQ(m.joints[2].first_column, 4);
  EXPECT_TRUE(m.joints[2].channels.empty());
  EXPECT_EQ(m.channel_count, 4);
  EXPECT_EQ(m.frame(0)[3], 45.0);
}

TEST(BvhReader, JointNamesMayHoldSpacesAndPunctuation) {
  const std::string text = replaced(kChainBvh, "JOINT Spine", "JOINT mixamorig:Spine 1");
  const BvhMotion m = parse_bvh(text, "names").value();
  EXPECT_EQ(m.joints[1].name, "mixamorig:Spine 1");
}

TEST(BvhReader, ZeroFramesIsAValidMotion) {
  std::string text(kChainBvh.substr(0, kChainBvh.find("Frames: 2")));
  text += "Frames: 0\nFrame Time: 0.04\n";
  const BvhMotion m = parse_bvh(text, "empty_motion").value();
  EXPECT_EQ(m.frame_count, 0);
  EXPECT_TRUE(m.values.empty());
}

TEST(BvhReader, TinyNumbersUnderflowToZeroButHugeOnesAreRefused) {
  const BvhMotion m = parse_bvh(replaced(kChainBvh, "OFFSET 0 2 0", "OFFSET 0 2 1e-400"), "tiny").value();
  EXPECT_EQ(m.joints[1].offset.z(), 0.0);
  const Error e = parse_failure(replaced(kChainBvh, "OFFSET 0 2 0", "OFFSET 0 2 1e400"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 8: joint \"Spine\": OFFSET") << e.message();
  const Error big = parse_failure(replaced(kChainBvh, "OFFSET 0 2 0", "OFFSET 0 2 2e12"));
  EXPECT_TRUE(contains(big.what(), "1e12")) << big.message();
}

TEST(BvhReader, ReadsFilesAndNamesThePathInErrors) {
  avateer::testing::ScratchDir dir;
  const auto path = dir / "chain.bvh";
  std::ofstream(path, std::ios::binary) << kChainBvh;
  Result<BvhMotion> r = read_bvh(path);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value(), parse_bvh(kChainBvh, "x").value());

  const Result<BvhMotion> missing = read_bvh(dir / "missing.bvh");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  EXPECT_TRUE(contains(missing.error().message(), "missing.bvh")) << missing.error().message();

  const Result<BvhMotion> big = read_bvh(path, {.max_file_bytes = 100});
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().kind(), ErrorKind::kTooLarge);
  const auto path2 = dir / "bad.bvh";
  std::ofstream(path2, std::ios::binary) << replaced(kChainBvh, "OFFSET 0 3 0", "OFFSET 0 3 nan");
  const Result<BvhMotion> bad = read_bvh(path2);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().source(), path2.string());
  EXPECT_EQ(bad.error().field(), "line 12: joint \"Head\": OFFSET");
}

// ---- malformed hierarchies ------------------------------------------------------------------

TEST(BvhReaderErrors, TruncatedHierarchy) {
  // Cut just after the Head's OFFSET line (line 12): the input ends inside "Head".
  const std::string text(kChainBvh.substr(0, kChainBvh.find("      CHANNELS 3 Zrotation Xrotation Yrotation\n      End")));
  const Error e = parse_failure(text);
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.source(), "test.bvh");
  EXPECT_EQ(e.field(), "line 13: joint \"Head\"") << e.message();
  EXPECT_TRUE(contains(e.what(), "truncated")) << e.message();
  EXPECT_TRUE(contains(e.what(), "opened at line 10")) << e.message();
  // Every prefix of the file fails cleanly (none crashes, none parses but the whole).
  for (std::size_t n = 0; n < kChainBvh.size() - 1; ++n) {
    const Result<BvhMotion> r = parse_bvh(kChainBvh.substr(0, n), "prefix");
    EXPECT_FALSE(r.ok()) << "prefix of " << n << " bytes parsed";
    if (!r.ok()) {
      EXPECT_FALSE(r.error().message().empty());
    }
  }
}

TEST(BvhReaderErrors, MissingMotion) {
  const std::string text(kChainBvh.substr(0, kChainBvh.find("MOTION")));
  const Error e = parse_failure(text);
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 21: MOTION") << e.message();  // the input ends at the start of line 21
  EXPECT_TRUE(contains(e.what(), "MOTION section is missing")) << e.message();
}

TEST(BvhReaderErrors, MissingOpeningBrace) {
  const Error e = parse_failure(replaced(kChainBvh, "    {\n      OFFSET 0 3 0", "      OFFSET 0 3 0"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 11: JOINT \"Head\"") << e.message();
  EXPECT_TRUE(contains(e.what(), "expected '{'")) << e.message();
  EXPECT_TRUE(contains(e.what(), "\"OFFSET\"")) << e.message();
}

TEST(BvhReaderErrors, MissingClosingBrace) {
  // Drop line 20, the root's '}': MOTION is then read inside "Hips".
  const Error e = parse_failure(replaced(kChainBvh, "  }\n}\nMOTION", "  }\nMOTION"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 20: joint \"Hips\"") << e.message();
  EXPECT_TRUE(contains(e.what(), "a '}' is missing")) << e.message();
}

TEST(BvhReaderErrors, UnknownKeywords) {
  Error e = parse_failure(replaced(kChainBvh, "OFFSET 0 2 0", "OFSET 0 2 0"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 8: joint \"Spine\"") << e.message();
  EXPECT_TRUE(contains(e.what(), "unknown keyword \"OFSET\"")) << e.message();

  e = parse_failure(replaced(kChainBvh, "HIERARCHY", "HIERACHY"));
  EXPECT_EQ(e.field(), "line 1: HIERARCHY") << e.message();

  e = parse_failure(replaced(kChainBvh, "      End Site\n      {\n        OFFSET 0 1 0\n",
                             "      End Site\n      {\n        OFFSET 0 1 0\n        CHANNELS 1 Xrotation\n"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 17: joint \"Head\": End Site: CHANNELS") << e.message();

  e = parse_failure(replaced(kChainBvh, "Frames: 2", "Frame: 2"));
  EXPECT_EQ(e.field(), "line 22: Frames:") << e.message();
}

TEST(BvhReaderErrors, ChannelCountsThatDisagree) {
  // Declares 3 but lists 2, then JOINT.
  Error e = parse_failure(
      replaced(kChainBvh, "    CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT Head", "    CHANNELS 3 Zrotation Xrotation\n    JOINT Head"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 9: joint \"Spine\": CHANNELS") << e.message();
  EXPECT_TRUE(contains(e.what(), "declares 3 channels but lists 2")) << e.message();
  EXPECT_TRUE(contains(e.what(), "\"JOINT\"")) << e.message();
  // Declares 2 but lists 3.
  e = parse_failure(replaced(kChainBvh, "    CHANNELS 3 Zrotation", "    CHANNELS 2 Zrotation"));
  EXPECT_EQ(e.field(), "line 9: joint \"Spine\": CHANNELS") << e.message();
  EXPECT_TRUE(contains(e.what(), "lists more")) << e.message();
  // A count outside 0..6, and a channel listed twice.
  e = parse_failure(replaced(kChainBvh, "    CHANNELS 3 Zrotation", "    CHANNELS 7 Zrotation"));
  EXPECT_TRUE(contains(e.what(), "from 0 to 6, found \"7\"")) << e.message();
  e = parse_failure(replaced(kChainBvh, "    CHANNELS 3 Zrotation Xrotation Yrotation", "    CHANNELS 3 Zrotation Xrotation Zrotation"));
  EXPECT_TRUE(contains(e.what(), "Zrotation is listed twice")) << e.message();
}

TEST(BvhReaderErrors, OffsetsNeedThreeFiniteNumbers) {
  Error e = parse_failure(replaced(kChainBvh, "OFFSET 0 2 0", "OFFSET 0 2"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 8: joint \"Spine\": OFFSET") << e.message();
  EXPECT_TRUE(contains(e.what(), "value 3 of 3: expected a number, found \"CHANNELS\"")) << e.message();
  e = parse_failure(replaced(kChainBvh, "OFFSET 0 2 0", "OFFSET 0 inf 0"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_TRUE(contains(e.what(), "finite")) << e.message();
  // A joint without OFFSET (before its child), and an End Site without OFFSET.
  e = parse_failure(replaced(kChainBvh, "    OFFSET 0 2 0\n", ""));
  EXPECT_EQ(e.field(), "line 6: joint \"Spine\": OFFSET") << e.message();
  EXPECT_TRUE(contains(e.what(), "missing before its first child (JOINT at line 9)")) << e.message();
  e = parse_failure(replaced(kChainBvh, "        OFFSET 0 1 0\n", ""));
  EXPECT_EQ(e.field(), "line 14: joint \"Head\": End Site: OFFSET") << e.message();
}

TEST(BvhReaderErrors, DuplicateJointNames) {
  const Error e = parse_failure(replaced(kChainBvh, "JOINT Head", "JOINT Spine"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 10: JOINT \"Spine\"") << e.message();
  EXPECT_TRUE(contains(e.what(), "duplicate joint name: joint 1 at line 6")) << e.message();
}

TEST(BvhReaderErrors, HierarchyWithoutChannels) {
  const std::string text = "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 1\n";
  const Error e = parse_failure(text);
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_TRUE(contains(e.what(), "no joint has channels")) << e.message();
}

// ---- malformed MOTION sections --------------------------------------------------------------

TEST(BvhReaderErrors, RowWithTheWrongNumberOfValues) {
  Error e = parse_failure(replaced(kChainBvh, "1 0 0 0 0 0 90 0 0 0 0 0", "1 0 0 0 0 0 90 0 0 0 0"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 25: frame 1") << e.message();
  EXPECT_TRUE(contains(e.what(), "expected 12 values (one per channel), found 11")) << e.message();
  e = parse_failure(replaced(kChainBvh, "1 0 0 0 0 0 90 0 0 0 0 0", "1 0 0 0 0 0 90 0 0 0 0 0 7 8"));
  EXPECT_EQ(e.field(), "line 25: frame 1") << e.message();
  EXPECT_TRUE(contains(e.what(), "found 14")) << e.message();
}

TEST(BvhReaderErrors, NanAndInfInRows) {
  // Column 8 is Spine's Xrotation (Hips has columns 1-6, Spine 7-9).
  Error e = parse_failure(replaced(kChainBvh, "1 0 0 0 0 0 90 0 0", "1 0 0 0 0 0 90 NaN 0"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 25: frame 1: column 8 (joint \"Spine\": Xrotation)") << e.message();
  EXPECT_TRUE(contains(e.what(), "expected a finite number, found \"NaN\"")) << e.message();
  e = parse_failure(replaced(kChainBvh, "0 0 0 0 0 0 0 0 0 0 0 0", "-inf 0 0 0 0 0 0 0 0 0 0 0"));
  EXPECT_EQ(e.field(), "line 24: frame 0: column 1 (joint \"Hips\": Xposition)") << e.message();
  e = parse_failure(replaced(kChainBvh, "0 0 0 0 0 0 0 0 0 0 0 0", "0 0 0 0 0 0 0 0 0 0 0 1.#QNAN"));
  EXPECT_TRUE(contains(e.what(), "expected a number, found \"1.#QNAN\"")) << e.message();
}

TEST(BvhReaderErrors, NegativeOrNonIntegerFrameCount) {
  Error e = parse_failure(replaced(kChainBvh, "Frames: 2", "Frames: -2"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 22: Frames") << e.message();
  EXPECT_TRUE(contains(e.what(), "found \"-2\"")) << e.message();
  e = parse_failure(replaced(kChainBvh, "Frames: 2", "Frames: 2.0"));
  EXPECT_EQ(e.field(), "line 22: Frames") << e.message();
}

TEST(BvhReaderErrors, HugeFrameCountWithoutData) {
  // Above max_frames: refused before anything is allocated.
  Error e = parse_failure(replaced(kChainBvh, "Frames: 2", "Frames: 99999999999999999999"));
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  EXPECT_EQ(e.field(), "line 22: Frames") << e.message();
  // Within the limits, but the 50 bytes of rows cannot hold 1,000,000 x 12 values (each needs 2 bytes).
  e = parse_failure(replaced(kChainBvh, "Frames: 2", "Frames: 1000000"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 22: Frames") << e.message();
  EXPECT_TRUE(contains(e.what(), "need at least 23999999 bytes")) << e.message();
  // A tighter max_values applies too.
  e = parse_failure(kChainBvh, {.max_values = 20});
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  EXPECT_TRUE(contains(e.what(), "2 frames x 12 channels = 24 values")) << e.message();
}

TEST(BvhReaderErrors, FewerOrMoreRowsThanDeclared) {
  // Three frames declared, two rows given (written wide enough to pass the byte-count check).
  const std::string wide = replaced(kChainBvh, "0 0 0 0 0 0 0 0 0 0 0 0\n", "0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00 0.00\n");
  Error e = parse_failure(replaced(wide, "Frames: 2", "Frames: 3"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 22: Frames") << e.message();
  EXPECT_TRUE(contains(e.what(), "ends after 2 rows (at line 26)")) << e.message();
  e = parse_failure(replaced(kChainBvh, "Frames: 2", "Frames: 1"));
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 25: MOTION") << e.message();
}

TEST(BvhReaderErrors, FrameTimeMustBePositive) {
  for (const char* bad : {"0", "-0.04", "nan", "x", "1e400"}) {
    const Error e = parse_failure(replaced(kChainBvh, "Frame Time: 0.04", std::string("Frame Time: ") + bad));
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid) << bad;
    EXPECT_EQ(e.field(), "line 23: Frame Time") << e.message();
  }
  const Error e = parse_failure(replaced(kChainBvh, "Frame Time: 0.04", "Frame Time: 0.04 0"));
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 23: Frame Time") << e.message();
}

// ---- hostile sizes, and inputs that are not BVH at all ----------------------------------------

TEST(BvhReaderErrors, DeepNestingIsRefusedWithoutRecursion) {
  // 100,000 nested joints: refused at max_depth (128) with a bounded stack.
  std::string text = "HIERARCHY\nROOT J0 {\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n";
  for (int i = 1; i < 100000; ++i) text += "JOINT J" + std::to_string(i) + " { OFFSET 0 1 0 CHANNELS 1 Xrotation\n";
  const Error e = parse_failure(text, {.max_joints = 200000});
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  EXPECT_EQ(e.field(), "line 132: JOINT") << e.message();  // J128 is on line 4 + 128
  EXPECT_TRUE(contains(e.what(), "max_depth = 128")) << e.message();
}

TEST(BvhReaderErrors, TooManyJoints) {
  std::string text = "HIERARCHY\nROOT R { OFFSET 0 0 0 CHANNELS 1 Xrotation\n";
  for (int i = 0; i < 10; ++i) text += "JOINT J" + std::to_string(i) + " { OFFSET 0 1 0 CHANNELS 1 Xrotation }\n";
  text += "}\nMOTION\nFrames: 0\nFrame Time: 1\n";
  EXPECT_TRUE(parse_bvh(text, "ok", {.max_joints = 11}).ok());
  const Error e = parse_failure(text, {.max_joints = 10});
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  EXPECT_EQ(e.field(), "line 12: JOINT") << e.message();  // the 11th joint, J9
}

TEST(BvhReaderErrors, TextOverTheSizeLimit) {
  const Error e = parse_failure(kChainBvh, {.max_file_bytes = 64});
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  EXPECT_TRUE(contains(e.what(), "more than max_file_bytes = 64")) << e.message();
}

TEST(BvhReaderErrors, InvalidOptions) {
  for (double f : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const Error e = parse_failure(kChainBvh, {.metres_per_unit = f});
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_EQ(e.field(), "options.metres_per_unit");
  }
}

TEST(BvhReaderErrors, NotBvhAtAll) {
  for (std::string_view text : {std::string_view(""), std::string_view("   \n\r\n"), std::string_view("HIERARCHY"),
                                std::string_view("HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n"), std::string_view("\x00\xff{}}}", 6),
                                std::string_view("{\"json\": true}"), std::string_view("HIERARCHY\n}\n")}) {
    const Result<BvhMotion> r = parse_bvh(text, "junk");
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(contains(r.error().message(), "junk: line ")) << r.error().message();
  }
  // Bytes outside printable ASCII are escaped in messages.
  const Error e = parse_failure(std::string_view("\x01\x80 x", 4));
  EXPECT_TRUE(contains(e.what(), "\"\\x01\\x80\"")) << e.message();
}

}  // namespace
}  // namespace avateer::avatar
