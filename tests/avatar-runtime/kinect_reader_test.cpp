// kinect.h on hand-written recordings of the three formats: the joint mapping, times, skipped and
// repeated frames, separators and line ends, and errors that name the line and column.
#include <gtest/gtest.h>

#include <sstream>

#include "avateer/avatar_runtime/kinect.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonJoint;

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A person facing the sensor 2.5 m away, in SDK order (+X = the sensor's left = the person's
// right, so the person's left joints have negative x).
const std::array<Eigen::Vector3f, kKinectJointCount> kStanding = {{
    {0, 0, 2.5f},           {0, 0.1f, 2.5f},        {0, 0.45f, 2.5f},       {0, 0.65f, 2.5f},        // hip c, spine, shoulder c, head
    {-0.18f, 0.4f, 2.5f},   {-0.25f, 0.15f, 2.5f},  {-0.27f, -0.08f, 2.5f}, {-0.28f, -0.15f, 2.5f},  // left arm
    {0.18f, 0.4f, 2.5f},    {0.25f, 0.15f, 2.5f},   {0.27f, -0.08f, 2.5f},  {0.28f, -0.15f, 2.5f},   // right arm
    {-0.08f, -0.05f, 2.5f}, {-0.09f, -0.45f, 2.5f}, {-0.09f, -0.85f, 2.5f}, {-0.09f, -0.9f, 2.4f},   // left leg
    {0.08f, -0.05f, 2.5f},  {0.09f, -0.45f, 2.5f},  {0.09f, -0.85f, 2.5f},  {0.09f, -0.9f, 2.4f},    // right leg
}};

std::string xyz(const Eigen::Vector3f& p, float dx, const char* sep) {
  std::ostringstream s;
  s << p.x() + dx << sep << p.y() << sep << p.z();
  return s.str();
}

std::string msrc12_row(long long usec, float dx = 0, const char* sep = " ", bool zero = false) {
  std::ostringstream s;
  s << usec;
  for (const auto& p : kStanding) s << sep << (zero ? "0" + std::string(sep) + "0" + sep + "0" : xyz(p, dx, sep)) << sep << (zero ? "0" : "1.000000");
  return s.str();
}

std::string utkinect_row(int frame, float dx = 0) {
  std::ostringstream s;
  s << frame;
  for (const auto& p : kStanding) s << "  " << xyz(p, dx, "  ");
  return s.str();
}

// One MSR Action3D frame: 20 lines in the dataset's order, c = 1 except the derived joints (0).
std::string msr3d_frame(float dx = 0) {
  std::ostringstream s;
  for (int k = 0; k < kKinectJointCount; ++k) {
    const int sdk = kMsrAction3dOrder[k];
    const bool derived = sdk == 0 || sdk == 1 || sdk == 2 || sdk == 15 || sdk == 19;
    s << xyz(kStanding[static_cast<std::size_t>(sdk)], dx, " ") << " " << (derived ? "0.000000" : "1.000000") << "\n";
  }
  return s.str();
}

Error failure(const std::string& text, KinectFormat f) {
  auto c = parse_kinect(text, f, "rec.txt");
  EXPECT_FALSE(c) << text.substr(0, 200);
  return c ? Error(ErrorKind::kIo, "", "", "(parsed)") : c.error();
}

void expect_standing(const schema::SkeletonFrame& f, float dx = 0) {
  const auto at = [&](SkeletonJoint j) { return f.joints[static_cast<int>(j)].position; };
  EXPECT_TRUE(at(SkeletonJoint::kTorso).isApprox(kStanding[0] + Eigen::Vector3f(dx, 0, 0)));
  EXPECT_TRUE(at(SkeletonJoint::kNeck).isApprox(kStanding[2] + Eigen::Vector3f(dx, 0, 0)));
  EXPECT_TRUE(at(SkeletonJoint::kHead).isApprox(kStanding[3] + Eigen::Vector3f(dx, 0, 0)));
  EXPECT_TRUE(at(SkeletonJoint::kLeftWrist).isApprox(kStanding[6] + Eigen::Vector3f(dx, 0, 0)));
  EXPECT_TRUE(at(SkeletonJoint::kRightElbow).isApprox(kStanding[9] + Eigen::Vector3f(dx, 0, 0)));
  EXPECT_TRUE(at(SkeletonJoint::kLeftFoot).isApprox(kStanding[14] + Eigen::Vector3f(dx, 0, 0)));  // the ankle
  EXPECT_TRUE(at(SkeletonJoint::kRightHip).isApprox(kStanding[16] + Eigen::Vector3f(dx, 0, 0)));
  // Collars synthesised a third of the way from the shoulder centre.
  const Eigen::Vector3f collar = kStanding[2] + (kStanding[4] - kStanding[2]) / 3.0f + Eigen::Vector3f(dx, 0, 0);
  EXPECT_TRUE(at(SkeletonJoint::kLeftCollar).isApprox(collar, 1e-5f));
  for (const auto& j : f.joints) EXPECT_FALSE(j.orientation);
  // The person's left is the smaller x.
  EXPECT_LT(at(SkeletonJoint::kLeftShoulder).x(), at(SkeletonJoint::kRightShoulder).x());
}

TEST(KinectMap, SdkJointsFeedTheSeventeen) {
  const JointMap m = kinect_joint_map();
  EXPECT_EQ(m[SkeletonJoint::kTorso]->name, "HipCenter");
  EXPECT_EQ(m[SkeletonJoint::kNeck]->name, "ShoulderCenter");
  EXPECT_EQ(m[SkeletonJoint::kLeftWrist]->name, "WristLeft");
  EXPECT_EQ(m[SkeletonJoint::kRightFoot]->name, "AnkleRight");
  EXPECT_EQ(m[SkeletonJoint::kRightFoot]->index, 18);
  EXPECT_FALSE(m[SkeletonJoint::kLeftCollar]);
  // MSR Action3D's order, from its drawskt.m bones: 1 shoulder L, 3 shoulder centre, 7 hip centre, 20 head.
  EXPECT_STREQ(kinect_joint_name(kMsrAction3dOrder[0]), "ShoulderLeft");
  EXPECT_STREQ(kinect_joint_name(kMsrAction3dOrder[2]), "ShoulderCenter");
  EXPECT_STREQ(kinect_joint_name(kMsrAction3dOrder[6]), "HipCenter");
  EXPECT_STREQ(kinect_joint_name(kMsrAction3dOrder[19]), "Head");
  std::array<bool, kKinectJointCount> seen{};
  for (int k : kMsrAction3dOrder) seen[static_cast<std::size_t>(k)] = true;
  for (bool b : seen) EXPECT_TRUE(b);  // a permutation
  EXPECT_EQ(*parse_kinect_format("msr3d"), KinectFormat::kMsrAction3d);
  EXPECT_FALSE(parse_kinect_format("MSRC12"));
}

TEST(KinectMsrc12, SkipsUntrackedRowsAndTimesFromTheFirstTracked) {
  const std::string text = msrc12_row(1000, 0, " ", true) + "\r\n" + msrc12_row(34000, 0, " ", true) + "\r\n" + msrc12_row(67000) + "\r\n" +
                           msrc12_row(100000, 0.1f) + "\r\n\r\n" + msrc12_row(133500, 0.2f) + "\r\n";
  auto c = parse_kinect(text, KinectFormat::kMsrc12, "P1.csv");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->rows, 5u);
  EXPECT_EQ(c->untracked_skipped, 2u);
  ASSERT_EQ(c->frames.size(), 3u);
  EXPECT_EQ(c->frames[0].capture_time_ns, 0);
  EXPECT_EQ(c->frames[1].capture_time_ns, 33'000'000);
  EXPECT_EQ(c->frames[2].capture_time_ns, 66'500'000);
  EXPECT_NEAR(c->fps, 2 / 0.0665, 1e-9);
  expect_standing(c->frames[0]);
  expect_standing(c->frames[2], 0.2f);
  EXPECT_EQ(c->frames[2].sequence, 2u);
  for (const auto& j : c->frames[0].joints) EXPECT_EQ(j.confidence, 1.0f);
  // Commas work as separators too.
  auto commas = parse_kinect(msrc12_row(5, 0, ","), KinectFormat::kMsrc12, "c.csv");
  ASSERT_TRUE(commas) << commas.error().message();
  expect_standing(commas->frames[0]);
}

TEST(KinectMsrc12, ErrorsNameLineAndColumn) {
  std::string row = msrc12_row(67000);
  std::string bad = row;
  // Column 23 is ElbowLeft y (1 timestamp, then 4 per joint: ElbowLeft is SDK joint 5, x in column 22).
  std::istringstream in(row);
  std::vector<std::string> cols;
  for (std::string c; in >> c;) cols.push_back(c);
  cols[22] = "x0.1";
  std::string joined;
  for (const auto& c : cols) joined += c + " ";
  Error e = failure(msrc12_row(1, 0, " ", true) + "\n" + joined + "\n", KinectFormat::kMsrc12);
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.source(), "rec.txt");
  EXPECT_EQ(e.field(), "line 2: column 23 (ElbowLeft y)");
  EXPECT_TRUE(has(e.what(), "expected a finite number, found \"x0.1\"")) << e.what();

  e = failure(row + " 7\n", KinectFormat::kMsrc12);
  EXPECT_EQ(e.field(), "line 1");
  EXPECT_TRUE(has(e.what(), "expected 81 columns")) << e.what();
  EXPECT_TRUE(has(e.what(), "found 82"));

  cols[22] = "0.1";
  cols[4] = "1.5";  // HipCenter w
  joined.clear();
  for (const auto& c : cols) joined += c + " ";
  e = failure(joined, KinectFormat::kMsrc12);
  EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  EXPECT_EQ(e.field(), "line 1: column 5 (HipCenter w)");

  e = failure(msrc12_row(67000) + "\n" + msrc12_row(50000) + "\n", KinectFormat::kMsrc12);
  EXPECT_EQ(e.field(), "line 2: column 1");
  EXPECT_TRUE(has(e.what(), "goes back in time"));

  e = failure(msrc12_row(1, 0, " ", true) + "\n", KinectFormat::kMsrc12);
  EXPECT_TRUE(has(e.what(), "no tracked skeleton"));
  e = failure("\n\n", KinectFormat::kMsrc12);
  EXPECT_TRUE(has(e.what(), "no frames"));
  e = failure(msrc12_row(1, 1000.0f), KinectFormat::kMsrc12);
  EXPECT_TRUE(has(e.what(), "beyond 100 m")) << e.what();
  e = failure(msrc12_row(-5), KinectFormat::kMsrc12);
  EXPECT_EQ(e.field(), "line 1: column 1 (timestamp_usec)");
  e = failure(std::string(100, ' '), KinectFormat::kMsrc12);
  auto big = parse_kinect(std::string(200, ' '), KinectFormat::kMsrc12, "big", {.max_file_bytes = 100});
  ASSERT_FALSE(big);
  EXPECT_EQ(big.error().kind(), ErrorKind::kTooLarge);
}

TEST(KinectUtKinect, RepeatedFrameNumbersKeepTheLaterRow) {
  const std::string text =
      utkinect_row(190) + "\n" + utkinect_row(190, 0.05f) + "\n" + utkinect_row(194, 0.1f) + "\n" + utkinect_row(200, 0.2f) + "\n";
  auto c = parse_kinect(text, KinectFormat::kUtKinect, "joints_s01.txt");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->rows, 4u);
  EXPECT_EQ(c->duplicates_dropped, 1u);
  ASSERT_EQ(c->frames.size(), 3u);
  expect_standing(c->frames[0], 0.05f);  // the second row of frame 190
  EXPECT_EQ(c->frames[1].capture_time_ns, std::llround(4 / 30.0 * 1e9));
  EXPECT_EQ(c->frames[2].capture_time_ns, std::llround(10 / 30.0 * 1e9));
  EXPECT_EQ(c->time_base_fps, 30.0);
  auto at15 = parse_kinect(text, KinectFormat::kUtKinect, "joints_s01.txt", {.fps = 15});
  ASSERT_TRUE(at15);
  EXPECT_EQ(at15->frames[2].capture_time_ns, std::llround(10 / 15.0 * 1e9));
  Error e = failure(utkinect_row(200) + "\n" + utkinect_row(190), KinectFormat::kUtKinect);
  EXPECT_EQ(e.field(), "line 2: column 1");
  e = failure(utkinect_row(7).substr(0, 40) + "\n", KinectFormat::kUtKinect);
  EXPECT_EQ(e.field(), "line 1");
  EXPECT_TRUE(has(e.what(), "expected 61 columns (frameNo, then x y z of 20 joints)")) << e.what();
  e = failure(utkinect_row(7) + " \n" + "8.5" + utkinect_row(7).substr(1), KinectFormat::kUtKinect);
  EXPECT_EQ(e.field(), "line 2: column 1 (frameNo)");
  EXPECT_FALSE(parse_kinect(text, KinectFormat::kUtKinect, "x", {.fps = -1}));
}

TEST(KinectMsrAction3d, ReordersJointsAndMapsConfidence) {
  const std::string text = msr3d_frame() + msr3d_frame(0.1f) + "\n" + msr3d_frame(0.2f);
  auto c = parse_kinect(text, KinectFormat::kMsrAction3d, "a01_skeleton3D.txt");
  ASSERT_TRUE(c) << c.error().message();
  ASSERT_EQ(c->frames.size(), 3u);
  EXPECT_EQ(c->rows, 3u);
  expect_standing(c->frames[0]);
  expect_standing(c->frames[1], 0.1f);
  EXPECT_EQ(c->frames[2].capture_time_ns, std::llround(2 / 15.0 * 1e9));
  // c = 0 on the derived joints reads as "inferred" (0.5), c = 1 as 1.
  const auto& f = c->frames[0];
  EXPECT_EQ(f.joints[static_cast<int>(SkeletonJoint::kTorso)].confidence, 0.5f);
  EXPECT_EQ(f.joints[static_cast<int>(SkeletonJoint::kNeck)].confidence, 0.5f);
  EXPECT_EQ(f.joints[static_cast<int>(SkeletonJoint::kHead)].confidence, 1.0f);
  EXPECT_EQ(f.joints[static_cast<int>(SkeletonJoint::kLeftCollar)].confidence, 0.5f);  // min(neck, shoulder)
}

TEST(KinectMsrAction3d, ErrorsNameLineColumnAndFrame) {
  std::string frame = msr3d_frame();
  Error e = failure(frame + frame.substr(0, frame.find('\n') + 1), KinectFormat::kMsrAction3d);
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.field(), "line 21");
  EXPECT_TRUE(has(e.what(), "ends inside a frame: this line is joint 1 of 20 of frame 2")) << e.what();
  // Line 23 is frame 2's joint 3 (the shoulder centre); its y is column 2.
  std::string second = msr3d_frame();
  std::vector<std::string> lines;
  std::istringstream in(second);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  lines[2] = "0 nan 2.5 0";
  std::string joined;
  for (const auto& l : lines) joined += l + "\n";
  e = failure(frame + joined, KinectFormat::kMsrAction3d);
  EXPECT_EQ(e.field(), "line 23: column 2 (frame 2, ShoulderCenter y)");
  lines[2] = "0 0.45 2.5 0 9";
  joined.clear();
  for (const auto& l : lines) joined += l + "\n";
  e = failure(frame + joined, KinectFormat::kMsrAction3d);
  EXPECT_EQ(e.field(), "line 23");
  EXPECT_TRUE(has(e.what(), "expected 4 columns"));
}

}  // namespace
}  // namespace avateer::avatar
