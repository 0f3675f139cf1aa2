// body_source.h and openni.h: clips in memory (order, loop times), replays of recordings written
// here, files that fail at open, NiTE2's joint and orientation conversions, and the clear error
// when NiTE2 is not installed (live capture itself cannot be tested without a sensor).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/avatar_runtime/openni.h"
#include "avateer/data_schema/recording.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

using avateer::testing::ScratchDir;
using schema::SkeletonFrame;
using schema::SkeletonJoint;

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

SkeletonFrame frame_at(std::int64_t t, float x, const std::string& user = "") {
  SkeletonFrame f;
  f.user = user;
  f.capture_time_ns = t;
  for (auto& j : f.joints) {
    j.position = {x, 1, 2};
    j.confidence = 1;
  }
  f.joints[2].position.y() = 1.7f;
  return f;
}

std::vector<SkeletonFrame> drain(BodySource& s, int max = 1000) {
  std::vector<SkeletonFrame> out;
  for (int i = 0; i < max; ++i) {
    auto f = s.next();
    EXPECT_TRUE(f) << f.error().message();
    if (!f || !*f) break;
    out.push_back(**f);
  }
  return out;
}

TEST(ClipSource, RebasesTimesAndEnds) {
  auto s = clip_source({frame_at(500, 0), frame_at(600, 1), frame_at(800, 2)}, {.description = "three"});
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ((*s)->description(), "three");
  EXPECT_FALSE((*s)->live());
  EXPECT_DOUBLE_EQ((*s)->fps(), 2 / 300e-9);
  const auto frames = drain(**s);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].capture_time_ns, 0);
  EXPECT_EQ(frames[2].capture_time_ns, 300);
  EXPECT_EQ(frames[2].sequence, 2u);
  auto again = (*s)->next();
  ASSERT_TRUE(again);
  EXPECT_FALSE(*again);  // still the end
}

TEST(ClipSource, LoopsWithRisingTimes) {
  auto s = clip_source({frame_at(0, 0), frame_at(100, 1), frame_at(200, 2)}, {.loop = true});
  ASSERT_TRUE(s);
  const auto frames = drain(**s, 7);
  ASSERT_EQ(frames.size(), 7u);
  // One pass lasts the last time (200) plus one mean period (100).
  const std::int64_t expect[] = {0, 100, 200, 300, 400, 500, 600};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(frames[static_cast<std::size_t>(i)].capture_time_ns, expect[i]);
    EXPECT_EQ(frames[static_cast<std::size_t>(i)].sequence, static_cast<std::uint64_t>(i));
    EXPECT_EQ(frames[static_cast<std::size_t>(i)].joints[0].position.x(), static_cast<float>(i % 3));
  }
}

TEST(ClipSource, RefusesTimesThatDoNotRise) {
  auto s = clip_source({frame_at(0, 0), frame_at(100, 1), frame_at(100, 2)}, {.description = "bad"});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "frames[2].capture_time_ns");
  EXPECT_FALSE(clip_source({}, {}));
}

TEST(FileSources, FailAtOpenNamingTheFile) {
  auto b = open_bvh_source("/nonexistent/walk.bvh", {});
  ASSERT_FALSE(b);
  EXPECT_TRUE(has(b.error().message(), "/nonexistent/walk.bvh"));
  auto k = open_kinect_source("/nonexistent/P1.csv", KinectFormat::kMsrc12, {});
  ASSERT_FALSE(k);
  EXPECT_TRUE(has(k.error().message(), "/nonexistent/P1.csv"));
  ScratchDir dir;
  std::ofstream(dir / "bad.txt") << "1 2 3\n";
  auto bad = open_kinect_source(dir / "bad.txt", KinectFormat::kUtKinect, {});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().source(), (dir / "bad.txt").string());
  EXPECT_EQ(bad.error().field(), "line 1");
}

schema::Recording recording_of(const std::vector<std::pair<std::string, SkeletonFrame>>& frames) {
  schema::Recording r;
  r.header.patterns = {"avateer.lab.*.*"};
  std::int64_t t = 0;
  for (const auto& [subject, f] : frames) {
    auto bytes = schema::encode_skeleton_frame(f);
    EXPECT_TRUE(bytes) << bytes.error().message();
    r.messages.push_back({subject, t, *bytes});
    t += 33'000'000;
  }
  return r;
}

TEST(ReplaySource, YieldsTheBodyFramesOfOneUser) {
  ScratchDir dir;
  schema::Recording r = recording_of({{"avateer.lab.alice.body", frame_at(1'000'000'000, 0, "alice")},
                                      {"avateer.lab.alice.body", frame_at(1'040'000'000, 1, "alice")},
                                      {"avateer.lab.alice.body", frame_at(1'075'000'000, 2, "alice")}});
  r.messages.insert(r.messages.begin(), {"avateer.lab.alice.face", 0, {1, 2, 3}});  // another stream: ignored unread
  ASSERT_TRUE(schema::write_recording(dir / "a.avrec", r));
  auto s = open_replay_source(dir / "a.avrec");
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_TRUE(has((*s)->description(), "3 body frames of alice (capture times)")) << (*s)->description();
  const auto frames = drain(**s);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].capture_time_ns, 0);
  EXPECT_EQ(frames[1].capture_time_ns, 40'000'000);
  EXPECT_EQ(frames[2].capture_time_ns, 75'000'000);
  EXPECT_EQ(frames[2].joints[0].position.x(), 2.0f);
}

TEST(ReplaySource, FallsBackToArrivalTimesAndPicksUsers) {
  ScratchDir dir;
  // Capture times that repeat (two runs glued together): arrival offsets are used.
  schema::Recording r = recording_of({{"avateer.lab.alice.body", frame_at(5, 0, "alice")},
                                      {"avateer.lab.bob.body", frame_at(7, 9, "bob")},
                                      {"avateer.lab.alice.body", frame_at(5, 1, "alice")}});
  ASSERT_TRUE(schema::write_recording(dir / "two.avrec", r));
  auto both = open_replay_source(dir / "two.avrec");
  ASSERT_FALSE(both);
  EXPECT_TRUE(has(both.error().what(), "several users (alice, bob)")) << both.error().message();
  auto alice = open_replay_source(dir / "two.avrec", {.user = "alice"});
  ASSERT_TRUE(alice) << alice.error().message();
  EXPECT_TRUE(has((*alice)->description(), "(arrival times)"));
  const auto frames = drain(**alice);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].capture_time_ns, 66'000'000);
  auto carol = open_replay_source(dir / "two.avrec", {.user = "carol"});
  ASSERT_FALSE(carol);
  EXPECT_TRUE(has(carol.error().what(), "no body frames of user \"carol\""));
}

TEST(ReplaySource, ABadBodyMessageNamesTheRecord) {
  ScratchDir dir;
  schema::Recording r = recording_of({{"avateer.lab.alice.body", frame_at(0, 0, "alice")}});
  r.messages.push_back({"avateer.lab.alice.body", 40'000'000, {9, 9, 9, 9}});
  ASSERT_TRUE(schema::write_recording(dir / "bad.avrec", r));
  auto s = open_replay_source(dir / "bad.avrec");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().source(), (dir / "bad.avrec").string());
  EXPECT_EQ(s.error().field(), "records[1]");
  schema::Recording faces;
  faces.header.patterns = {"avateer.lab.*.*"};
  faces.messages.push_back({"avateer.lab.alice.face", 0, {1}});
  ASSERT_TRUE(schema::write_recording(dir / "faces.avrec", faces));
  auto none = open_replay_source(dir / "faces.avrec");
  ASSERT_FALSE(none);
  EXPECT_TRUE(has(none.error().what(), "no body frames"));
  EXPECT_FALSE(open_replay_source(dir / "missing.avrec"));
}

TEST(OpenNi, AbsentLibrariesGiveAClearError) {
  // Debian ships neither NiTE2 nor (on this machine) OpenNI2: the default names are not found.
  for (const OpenNiOptions& o : {OpenNiOptions{}, OpenNiOptions{"/nonexistent/libOpenNI2.so", "/nonexistent/libNiTE2.so", 100},
                                 OpenNiOptions{"libc.so.6", "/nonexistent/libNiTE2.so", 100}}) {
    Status s = check_nite_available(o);
    if (s) GTEST_SKIP() << "OpenNI2 and NiTE2 are installed here (" << o.nite_library << ")";
    EXPECT_EQ(s.error().kind(), ErrorKind::kUnsupported);
    EXPECT_TRUE(has(s.error().message(), "NiTE2 not installed (it is not in Debian)")) << s.error().message();
    auto src = open_openni_source(o);
    ASSERT_FALSE(src);
    EXPECT_EQ(src.error().kind(), ErrorKind::kUnsupported);
    EXPECT_TRUE(has(src.error().message(), kNiteMissing));
  }
  // With a library that loads but is not OpenNI2, the missing entry point is named.
  Status s = check_nite_available({"libc.so.6", "libm.so.6", 100});
  ASSERT_FALSE(s);
  EXPECT_TRUE(has(s.error().message(), "no entry point oniInitialize")) << s.error().message();
}

TEST(OpenNi, NiteJointsMapToTheSeventeen) {
  std::array<NiteJointSample, kNiteJointCount> j{};
  for (int i = 0; i < kNiteJointCount; ++i) {
    j[static_cast<std::size_t>(i)].position_mm = {100.0f * static_cast<float>(i), 1000, 2500};
    j[static_cast<std::size_t>(i)].position_confidence = i == 7 ? 0.5f : 1.0f;
  }
  j[static_cast<int>(NiteJoint::kTorso)].orientation_xyzw = {0, std::sin(0.25f), 0, std::cos(0.25f)};  // 0.5 rad about +Y
  j[static_cast<int>(NiteJoint::kTorso)].orientation_confidence = 1;
  const SkeletonFrame f = nite_to_skeleton(j, 42);
  EXPECT_EQ(f.capture_time_ns, 42);
  auto x_of = [&](SkeletonJoint s) { return f.joints[static_cast<int>(s)].position.x(); };
  EXPECT_FLOAT_EQ(x_of(SkeletonJoint::kTorso), 0.8f);  // TORSO = 8, mm -> m
  EXPECT_FLOAT_EQ(x_of(SkeletonJoint::kHead), 0.0f);
  EXPECT_FLOAT_EQ(x_of(SkeletonJoint::kNeck), 0.1f);
  EXPECT_FLOAT_EQ(x_of(SkeletonJoint::kLeftWrist), 0.6f);  // LEFT_HAND
  EXPECT_FLOAT_EQ(x_of(SkeletonJoint::kRightShoulder), 0.3f);
  EXPECT_FLOAT_EQ(x_of(SkeletonJoint::kRightFoot), 1.4f);
  EXPECT_FLOAT_EQ(f.joints[static_cast<int>(SkeletonJoint::kRightWrist)].confidence, 0.5f);
  EXPECT_FLOAT_EQ(f.joints[0].position.z(), 2.5f);
  ASSERT_TRUE(f.joints[0].orientation);
  EXPECT_TRUE(f.joints[0].orientation->isApprox(Eigen::AngleAxisf(0.5f, Eigen::Vector3f::UnitY()).toRotationMatrix(), 1e-6f));
  EXPECT_FALSE(f.joints[1].orientation);  // confidence 0: left out
  EXPECT_TRUE(f.joints[3].position.isApprox(f.joints[1].position + (f.joints[4].position - f.joints[1].position) / 3.0f, 1e-6f));
  EXPECT_EQ(nite_joint_map()[SkeletonJoint::kLeftWrist]->name, "LEFT_HAND");
  EXPECT_TRUE(check_skeleton(f, "nite").ok());
}

TEST(OpenNi, RowMajorStorageOfColumnAxes) {
  // A joint turned 90 degrees about +Y: its X axis points along -Z, its Z axis along +X.
  const Eigen::Matrix3f r = Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitY()).toRotationMatrix();
  std::array<float, 9> stored{};  // XnMatrix3X3: elements[3 * row + col]
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) stored[static_cast<std::size_t>(3 * row + col)] = r(row, col);
  }
  const Eigen::Matrix3f read = orientation_from_row_major(stored);
  EXPECT_TRUE(read.isApprox(r));
  EXPECT_TRUE(read.col(0).isApprox(Eigen::Vector3f(0, 0, -1), 1e-6f));  // the X axis is the first column
  // Reading the same buffer in Eigen's default (column-major) order transposes it.
  const Eigen::Matrix3f naive = Eigen::Map<const Eigen::Matrix3f>(stored.data());
  EXPECT_TRUE(naive.isApprox(r.transpose()));
  EXPECT_FALSE(naive.isApprox(r));
  // A quaternion's matrix has the same columns; a zero quaternion gives the identity.
  const Eigen::Quaternionf q(r);
  EXPECT_TRUE(orientation_from_quaternion({q.x(), q.y(), q.z(), q.w()}).isApprox(r, 1e-6f));
  EXPECT_TRUE(orientation_from_quaternion({0, 0, 0, 0}).isIdentity());
  EXPECT_TRUE(orientation_from_quaternion({2 * q.x(), 2 * q.y(), 2 * q.z(), 2 * q.w()}).isApprox(r, 1e-6f));
}

}  // namespace
}  // namespace avateer::avatar
