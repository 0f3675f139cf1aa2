// The generated walk (body_source.h: synthetic_walk_source): constant bones, finite valid frames,
// the feet taking turns, a person facing the sensor (skeleton.h's conventions), deterministic
// frames and times, the pass length and --loop, and options out of range named.
#include <gtest/gtest.h>

#include <cmath>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/avatar_runtime/skeleton.h"

namespace avateer::avatar {
namespace {

using J = schema::SkeletonJoint;

Eigen::Vector3f at(const schema::SkeletonFrame& f, J j) { return f.joints[static_cast<int>(j)].position; }

std::vector<schema::SkeletonFrame> take(BodySource& s, int n) {
  std::vector<schema::SkeletonFrame> out;
  for (int i = 0; i < n; ++i) {
    auto f = s.next();
    EXPECT_TRUE(f);
    if (!f || !*f) break;
    out.push_back(**f);
  }
  return out;
}

std::unique_ptr<BodySource> walk(const SyntheticWalkOptions& o = {}) {
  auto s = synthetic_walk_source(o);
  EXPECT_TRUE(s) << s.error().message();
  return s ? std::move(s).value() : nullptr;
}

TEST(SyntheticWalk, EveryBoneKeepsItsLengthAndEveryFrameIsValid) {
  auto s = walk();
  ASSERT_TRUE(s);
  const auto frames = take(*s, 300);
  ASSERT_EQ(frames.size(), 300u);
  for (int k = 1; k < schema::kSkeletonJointCount; ++k) {
    const auto j = static_cast<J>(k);
    const J parent = *schema::joint_parent(j);
    const float first = (at(frames[0], j) - at(frames[0], parent)).norm();
    EXPECT_GT(first, 0.03f) << schema::joint_name(j);
    float lo = first, hi = first;
    for (const auto& f : frames) {
      const float len = (at(f, j) - at(f, parent)).norm();
      lo = std::min(lo, len);
      hi = std::max(hi, len);
    }
    EXPECT_LT(hi - lo, 2e-6f) << schema::joint_name(j) << " from " << schema::joint_name(parent) << ": " << lo << " .. " << hi;
  }
  for (const auto& f : frames) {
    ASSERT_TRUE(is_finite(f));
    ASSERT_TRUE(check_skeleton(f, "synthetic"));
    for (const auto& joint : f.joints) {
      EXPECT_EQ(joint.confidence, 1.0f);
      EXPECT_FALSE(joint.orientation);
    }
  }
  // Segment lengths of a 1.75 m person (Winter's fractions): thigh and shank 0.43 m, arm 0.33 + 0.26 m.
  EXPECT_NEAR((at(frames[0], J::kLeftKnee) - at(frames[0], J::kLeftHip)).norm(), 0.245 * 1.75, 1e-5);
  EXPECT_NEAR((at(frames[0], J::kRightWrist) - at(frames[0], J::kRightElbow)).norm(), 0.146 * 1.75, 1e-5);
}

TEST(SyntheticWalk, FacesTheSensorWithItsLeftAtMinusX) {
  auto s = walk();
  ASSERT_TRUE(s);
  for (const auto& f : take(*s, 66)) {
    EXPECT_LT(at(f, J::kLeftShoulder).x(), at(f, J::kRightShoulder).x());
    EXPECT_LT(at(f, J::kLeftHip).x(), at(f, J::kRightHip).x());
    EXPECT_LT(at(f, J::kLeftCollar).x(), at(f, J::kRightCollar).x());
    // forward = left x up (the person's left is up x forward): toward the sensor, -Z.
    const Eigen::Vector3f left = at(f, J::kLeftShoulder) - at(f, J::kRightShoulder);
    const Eigen::Vector3f up = at(f, J::kNeck) - at(f, J::kTorso);
    const Eigen::Vector3f forward = left.cross(up).normalized();
    EXPECT_LT(forward.z(), -0.95f);
    EXPECT_GT(at(f, J::kHead).y(), at(f, J::kNeck).y());
    EXPECT_GT(at(f, J::kNeck).y(), at(f, J::kTorso).y());
    EXPECT_GT(at(f, J::kTorso).y(), at(f, J::kLeftKnee).y());
    EXPECT_GT(at(f, J::kLeftKnee).y(), at(f, J::kLeftFoot).y());
    // In front of the sensor, standing on the floor 0.9 m below it.
    EXPECT_NEAR(at(f, J::kTorso).z(), 2.5f, 1e-5f);
    EXPECT_NEAR(std::min(at(f, J::kLeftFoot).y(), at(f, J::kRightFoot).y()), -0.9f + kSyntheticAnkleHeight * 1.75f, 1e-5f);
    // The collars where synthesise_collars puts them.
    EXPECT_TRUE(at(f, J::kLeftCollar).isApprox(at(f, J::kNeck) + kCollarFraction * (at(f, J::kLeftShoulder) - at(f, J::kNeck)), 1e-5f));
  }
}

TEST(SyntheticWalk, TheFeetAndTheArmsAlternate) {
  auto s = walk();
  ASSERT_TRUE(s);
  const auto frames = take(*s, 99);  // 3.3 s: three gait cycles of 1.1 s
  int lead_changes = 0;
  double leg_arm = 0, leg_leg = 0, arm_arm = 0;
  float max_lead = 0, min_lead = 0, max_lift = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // lead > 0: the left foot is nearer the sensor (smaller z) than the right.
    const float lead = at(frames[i], J::kRightFoot).z() - at(frames[i], J::kLeftFoot).z();
    const float lift = at(frames[i], J::kLeftFoot).y() - at(frames[i], J::kRightFoot).y();
    max_lead = std::max(max_lead, lead);
    min_lead = std::min(min_lead, lead);
    max_lift = std::max(max_lift, std::abs(lift));
    if (i > 0) {
      const float prev_lead = at(frames[i - 1], J::kRightFoot).z() - at(frames[i - 1], J::kLeftFoot).z();
      lead_changes += (lead > 0) != (prev_lead > 0);
    }
    // The arms swing against the legs: the left wrist is ahead when the right foot is.
    const float arm_lead = at(frames[i], J::kRightWrist).z() - at(frames[i], J::kLeftWrist).z();
    leg_arm += static_cast<double>(lead) * arm_lead;
    leg_leg += static_cast<double>(lead) * lead;
    arm_arm += static_cast<double>(arm_lead) * arm_lead;
  }
  // (Correlated against each other: the arms follow the thighs, the feet lag them a little.)
  EXPECT_LT(leg_arm / std::sqrt(leg_leg * arm_arm), -0.8);
  // Each foot leads by a step (~0.3-0.5 m) in turn, twice per cycle.
  EXPECT_GT(max_lead, 0.3f);
  EXPECT_LT(min_lead, -0.3f);
  EXPECT_GE(lead_changes, 5);
  EXPECT_LE(lead_changes, 7);
  // The swing foot is lifted clear of the floor (the other stands), each in turn.
  int left_up = 0, right_up = 0;
  for (const auto& f : frames) {
    const float lift = at(f, J::kLeftFoot).y() - at(f, J::kRightFoot).y();
    left_up += lift > 0.05f;
    right_up += lift < -0.05f;
  }
  EXPECT_GT(left_up, 10);
  EXPECT_GT(right_up, 10);
  EXPECT_GT(max_lift, 0.08f);
  // The body moves, but it walks in place: the torso stays within a few centimetres.
  float torso_range = 0;
  for (const auto& f : frames) torso_range = std::max(torso_range, (at(f, J::kTorso) - at(frames[0], J::kTorso)).norm());
  EXPECT_GT(torso_range, 0.01f);
  EXPECT_LT(torso_range, 0.08f);
}

TEST(SyntheticWalk, IsDeterministicWithTimesAtItsRate) {
  auto a = walk(), b = walk();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->fps(), 30.0);
  EXPECT_FALSE(a->live());
  const auto fa = take(*a, 40), fb = take(*b, 40);
  ASSERT_EQ(fa.size(), 40u);
  EXPECT_EQ(fa, fb);
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].capture_time_ns, std::llround(static_cast<double>(i) * 1e9 / 30.0));
    EXPECT_EQ(fa[i].sequence, i);
    EXPECT_TRUE(fa[i].user.empty());
  }
  EXPECT_NE(fa[0], fa[10]);  // it moves
  // One gait cycle later (1.1 s = 33 frames) the pose repeats.
  for (int k = 0; k < schema::kSkeletonJointCount; ++k) {
    EXPECT_LT((fa[33].joints[k].position - fa[0].joints[k].position).norm(), 1e-4f) << k;
  }
  const std::string d = a->description();
  EXPECT_NE(d.find("synthetic walk"), std::string::npos) << d;
  EXPECT_NE(d.find("300 frames"), std::string::npos) << d;
  const std::string map = describe(a->joint_map());
  EXPECT_NE(map.find("left_collar <- (synthesised)"), std::string::npos) << map;
  EXPECT_NE(map.find("torso <- synthetic torso"), std::string::npos) << map;
}

TEST(SyntheticWalk, EndsAfterItsSecondsOrLoopsWithoutEnd) {
  auto s = walk({.seconds = 0.5});
  ASSERT_TRUE(s);
  EXPECT_EQ(take(*s, 100).size(), 15u);
  auto end = s->next();
  ASSERT_TRUE(end);
  EXPECT_FALSE(*end);

  auto l = walk({.seconds = 0.5, .loop = true});
  ASSERT_TRUE(l);
  const auto frames = take(*l, 100);
  ASSERT_EQ(frames.size(), 100u);
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].capture_time_ns, frames[i - 1].capture_time_ns);
  // Past the end of the pass the walk goes on as it would in a longer pass: nothing jumps.
  auto longer = walk({.seconds = 10});
  ASSERT_TRUE(longer);
  EXPECT_EQ(take(*longer, 100), frames);
  EXPECT_NE(l->description().find("endless"), std::string::npos);

  // A taller person at another distance and rate.
  auto t = walk({.fps = 60, .height = 2.0, .distance = 4.0});
  ASSERT_TRUE(t);
  const auto tf = take(*t, 2);
  EXPECT_EQ(tf[1].capture_time_ns, 16'666'667);
  EXPECT_NEAR((at(tf[0], J::kLeftKnee) - at(tf[0], J::kLeftHip)).norm(), 0.245 * 2.0, 1e-5);
  EXPECT_NEAR(at(tf[0], J::kTorso).z(), 4.0f, 1e-5f);
}

TEST(SyntheticWalk, OptionsOutOfRangeAreNamed) {
  struct Case {
    SyntheticWalkOptions o;
    std::string field;
  };
  const std::vector<Case> cases = {
      {{.fps = 0}, "fps"},           {{.fps = std::nan("")}, "fps"},
      {{.seconds = 0}, "seconds"},   {{.seconds = -1}, "seconds"},
      {{.height = 0.2}, "height"},   {{.cycle_seconds = 0.1}, "cycle_seconds"},
      {{.distance = 0}, "distance"}, {{.sensor_height = -1}, "sensor_height"},
  };
  for (const Case& c : cases) {
    auto s = synthetic_walk_source(c.o);
    ASSERT_FALSE(s) << c.field;
    EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(s.error().field(), c.field);
    EXPECT_NE(s.error().message().find("synthetic walk"), std::string::npos) << s.error().message();
    EXPECT_NE(s.error().message().find("found"), std::string::npos) << s.error().message();
  }
  // With loop the length does not matter.
  EXPECT_TRUE(synthetic_walk_source({.seconds = 0, .loop = true}));
}

}  // namespace
}  // namespace avateer::avatar
