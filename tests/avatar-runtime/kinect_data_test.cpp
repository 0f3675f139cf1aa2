// kinect.h on every shared Kinect v1 recording (../shared/data/body/kinect: MSRC-12, UTKinect,
// MSR Action3D): 17 finite joints in every frame, the head above the torso, the person (facing
// the sensor) with the left shoulder on the person's left (the smaller x), rising times, and the
// bone-length spread per clip (Kinect estimates each frame anew, so it is reported, with a loose
// bound that only a wrong joint order would break). Prints the figures on stdout.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "avateer/avatar_runtime/kinect.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonJoint;

struct Recording {
  std::string file;
  KinectFormat format;
  std::size_t frames_in_file;  // rows (msrc12, utkinect: lines) or 20-line groups (msr3d), from wc -l
};

const std::vector<Recording> kRecordings = {
    {"msrc12/P1_1_1_p06.csv", KinectFormat::kMsrc12, 1027},
    {"msrc12/P1_1_5_p06.csv", KinectFormat::kMsrc12, 2495},
    {"msrc12/P1_1_7_p06.csv", KinectFormat::kMsrc12, 1183},
    {"msrc12/P1_1_12_p06.csv", KinectFormat::kMsrc12, 1171},
    {"utkinect/joints_s01_e01.txt", KinectFormat::kUtKinect, 560},
    {"utkinect/joints_s02_e01.txt", KinectFormat::kUtKinect, 597},
    {"msr_action3d/a01_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 54},
    {"msr_action3d/a02_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 34},
    {"msr_action3d/a10_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 36},
    {"msr_action3d/a11_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 44},
    {"msr_action3d/a13_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 41},
    {"msr_action3d/a14_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 46},
    {"msr_action3d/a16_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 49},
    {"msr_action3d/a20_s01_e01_skeleton3D.txt", KinectFormat::kMsrAction3d, 55},
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  const double mu = mean(v);
  double s = 0;
  for (double x : v) s += (x - mu) * (x - mu);
  return v.size() > 1 ? std::sqrt(s / static_cast<double>(v.size())) : 0;
}

TEST(KinectData, EveryRecordingConvertsWithThePersonsSidesRight) {
  AVATEER_REQUIRE_DATA(root, "body/kinect");
  for (const Recording& r : kRecordings) {
    SCOPED_TRACE(r.file);
    auto clip = read_kinect(root / r.file, r.format);
    ASSERT_TRUE(clip) << clip.error().message();
    EXPECT_EQ(clip->rows, r.frames_in_file);
    EXPECT_EQ(clip->frames.size() + clip->untracked_skipped + clip->duplicates_dropped, clip->rows);
    ASSERT_GT(clip->frames.size(), 10u);
    std::size_t head_above = 0, left_ok = 0;
    double min_depth = 1e9, max_depth = -1e9;
    std::vector<std::vector<double>> lengths(schema::kSkeletonJointCount);
    for (std::size_t f = 0; f < clip->frames.size(); ++f) {
      const schema::SkeletonFrame& s = clip->frames[f];
      ASSERT_TRUE(check_skeleton(s, r.file).ok()) << "frame " << f;
      if (f > 0) {
        ASSERT_GT(s.capture_time_ns, clip->frames[f - 1].capture_time_ns);
      }
      const auto at = [&](SkeletonJoint j) { return s.joints[static_cast<int>(j)].position; };
      head_above += at(SkeletonJoint::kHead).y() > at(SkeletonJoint::kTorso).y();
      left_ok += at(SkeletonJoint::kLeftShoulder).x() < at(SkeletonJoint::kRightShoulder).x() &&
                 at(SkeletonJoint::kLeftHip).x() < at(SkeletonJoint::kRightHip).x();
      min_depth = std::min(min_depth, static_cast<double>(at(SkeletonJoint::kTorso).z()));
      max_depth = std::max(max_depth, static_cast<double>(at(SkeletonJoint::kTorso).z()));
      for (int i = 1; i < schema::kSkeletonJointCount; ++i) {
        const int p = static_cast<int>(*schema::joint_parent(static_cast<SkeletonJoint>(i)));
        lengths[static_cast<std::size_t>(i)].push_back((s.joints[i].position - s.joints[p].position).cast<double>().norm());
      }
    }
    const double n = static_cast<double>(clip->frames.size());
    EXPECT_EQ(head_above, clip->frames.size()) << "head above the torso in " << head_above << " of " << n;
    // Turning while throwing (a20) puts the shoulders side by side in depth for a few frames.
    EXPECT_GE(static_cast<double>(left_ok), 0.9 * n) << "left shoulder and hip at the smaller x in " << left_ok << " of " << n;
    EXPECT_GT(min_depth, 0.5);  // in front of the sensor, metres
    EXPECT_LT(max_depth, 5.0);
    double worst = 0, median_sum = 0;
    std::string worst_bone;
    std::vector<double> rels;
    for (int i = 1; i < schema::kSkeletonJointCount; ++i) {
      const auto& l = lengths[static_cast<std::size_t>(i)];
      const double rel = stddev(l) / mean(l);
      rels.push_back(rel);
      if (rel > worst) {
        worst = rel;
        worst_bone = std::string(schema::joint_name(*schema::joint_parent(static_cast<SkeletonJoint>(i)))) + "-" +
                     schema::joint_name(static_cast<SkeletonJoint>(i));
      }
    }
    std::sort(rels.begin(), rels.end());
    median_sum = rels[rels.size() / 2];
    // A wrong joint order would pair joints that are not neighbours: their distance swings by far
    // more than a tracker's noise.
    EXPECT_LT(worst, 0.35) << worst_bone;
    std::printf(
        "[kinect] %-42s %4zu frames (%zu untracked, %zu repeated)  %.1f fps mean  torso depth %.2f-%.2f m  head>torso %.3f  left ok %.3f  "
        "bone rel std: median %.3f, max %.3f (%s)\n",
        r.file.c_str(), clip->frames.size(), clip->untracked_skipped, clip->duplicates_dropped, clip->fps, min_depth, max_depth,
        static_cast<double>(head_above) / n, static_cast<double>(left_ok) / n, median_sum, worst, worst_bone.c_str());
  }
}

}  // namespace
}  // namespace avateer::avatar
