// The options beyond the paper (retarget.h): twist from sensor orientations, cones, the One Euro
// rotation filter; and that Retargeter::retarget allocates nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "avateer/avatar_runtime/retarget.h"
#include "retarget_fixtures.h"

// Counts every allocation of this test binary, for the no-allocation test.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocations;
  const std::size_t align = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace avateer::avatar {
namespace {

using namespace retarget_fixtures;
using Eigen::AngleAxisf;
using Eigen::Quaternionf;
using Eigen::Vector3f;

constexpr float kDeg = std::numbers::pi_v<float> / 180.0f;

RetargetModel model_of(const RetargetRig& rig) {
  Result<RetargetModel> m = prepare_retarget(rig);
  EXPECT_TRUE(m.ok()) << m.error().message();
  return m.ok() ? m.value() : RetargetModel{};
}

// The axis and angle (degrees) of a rotation, the angle in [0, 180].
std::pair<Vector3f, float> axis_angle(const Quaternionf& q) {
  const AngleAxisf aa(q);
  return {aa.axis(), aa.angle() / kDeg};
}

// Sensor orientations for every joint (arbitrary: each sensor picks its own axes), camera space.
schema::SkeletonFrame with_orientations(schema::SkeletonFrame f, const std::array<Quaternionf, kJointCount>& avatar_space) {
  for (int j = 0; j < kJointCount; ++j) f.joints[j].orientation = flip(Eigen::Matrix3f(avatar_space[j].toRotationMatrix()));
  return f;
}

TEST(RetargetTwist, ChangesOnlyTheRotationAboutTheBone) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  std::mt19937 rng(2);
  std::array<Quaternionf, kJointCount> rest;
  for (auto& q : rest) q = Quaternionf::UnitRandom();
  const int le = at(Joint::kLeftElbow), lw = at(Joint::kLeftWrist);
  const Vector3f d = m.rest_direction[le];

  Retargeter plain(m), twisting(m, {.twist = true});
  (void)plain.retarget(with_orientations(frame_from_avatar(b), rest), 0.0);
  const RetargetedPose first = twisting.retarget(with_orientations(frame_from_avatar(b), rest), 0.0);
  EXPECT_LT(angle_degrees(first.global[le], Quaternionf::Identity()), 1e-3f);  // the first frame: no twist yet

  // The forearm really turns by Q (a swing and a 40-degree twist); its sensor turns with it.
  const Quaternionf swing(AngleAxisf(50 * kDeg, Vector3f(0.2f, 1, 0.4f).normalized()));
  const Quaternionf q = swing * Quaternionf(AngleAxisf(40 * kDeg, d));
  Positions p = b;
  p[lw] = p[le] + q * (b[lw] - b[le]);
  std::array<Quaternionf, kJointCount> now = rest;
  now[le] = q * rest[le];
  const schema::SkeletonFrame f = with_orientations(frame_from_avatar(p), now);
  const RetargetedPose without = plain.retarget(f, 0.1);
  const RetargetedPose with = twisting.retarget(f, 0.1);
  ASSERT_TRUE(all_finite(with));
  // Same direction; the difference is a rotation about the bone, by the twist; with it, the bone's
  // rotation is the true one.
  EXPECT_LT(angle_degrees(with.global[le] * d, without.global[le] * d), 1e-3f);
  const auto [axis, angle] = axis_angle(with.global[le] * without.global[le].conjugate());
  EXPECT_GT(std::abs(axis.dot(without.global[le] * d)), 0.9999f);
  EXPECT_GT(angle, 1.0f);
  EXPECT_LT(angle_degrees(with.global[le], q), 1e-2f);
  EXPECT_GT(angle_degrees(without.global[le], q), 1.0f);
  // The hand (a tip) follows its twisted forearm; the other bones are untouched.
  EXPECT_LT(angle_degrees(with.global[lw], with.global[le]), 1e-3f);
  for (int j = 0; j < kJointCount; ++j) {
    if (j != le && j != lw) {
      EXPECT_LT(angle_degrees(with.global[j], without.global[j]), 1e-3f) << schema::joint_name(static_cast<Joint>(j));
    }
  }
  // Positions as without the twist: the bone lengths and directions do not move.
  for (int j = 0; j < kJointCount; ++j) EXPECT_LT((with.positions[j] - without.positions[j]).norm(), 1e-5f);

  // A pure twist of the sensor, the positions still: only the rotation about the bone changes.
  now = rest;
  now[le] = Quaternionf(AngleAxisf(-30 * kDeg, d)) * rest[le];
  const RetargetedPose pure = twisting.retarget(with_orientations(frame_from_avatar(b), now), 0.2);
  EXPECT_LT(angle_degrees(pure.global[le], Quaternionf(AngleAxisf(-30 * kDeg, d))), 1e-2f);
  EXPECT_LT(angle_degrees(pure.global[le] * d, d), 1e-3f);
  // A frame without the orientation keeps the last twist.
  const RetargetedPose kept = twisting.retarget(frame_from_avatar(b), 0.3);
  EXPECT_LT(angle_degrees(kept.global[le], pure.global[le]), 1e-3f);
  EXPECT_FALSE(kept.held[le]);
}

TEST(RetargetCones, ClampAnExtremePose) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  const int ls = at(Joint::kLeftShoulder), le = at(Joint::kLeftElbow), lw = at(Joint::kLeftWrist);
  const float forearm = (b[lw] - b[le]).norm();
  const Vector3f upper = m.rest_direction[ls];
  const Vector3f bend_axis = upper.cross(Vector3f::UnitY()).normalized();
  auto bent = [&](float degrees) {  // the forearm bent by `degrees` from the upper arm's line
    Positions p = b;
    p[lw] = p[le] + forearm * (AngleAxisf(degrees * kDeg, bend_axis) * upper);
    return p;
  };
  Retargeter coned(m, {.cones = true, .cone_degrees = 150.0f});
  for (float degrees : {100.0f, 149.0f, 170.0f, 179.0f, 180.0f}) {
    const Positions p = bent(degrees);
    const RetargetedPose pose = coned.retarget(frame_from_avatar(p), 0.0);
    ASSERT_TRUE(all_finite(pose)) << degrees;
    const Vector3f forearm_dir = pose.global[le] * m.rest_direction[le];
    const Vector3f upper_dir = pose.global[ls] * m.rest_direction[ls];
    const float bend = angle_degrees(upper_dir, forearm_dir);
    if (degrees <= 150.0f) {
      EXPECT_LT(angle_degrees(forearm_dir, p[lw] - p[le]), 1e-3f) << degrees;  // inside: untouched
    } else {
      EXPECT_NEAR(bend, 150.0f, 1e-2f) << degrees;
      if (degrees < 180.0f) {  // turned back in the plane of the bend
        EXPECT_GT(upper_dir.cross(forearm_dir).normalized().dot(bend_axis), 0.9999f) << degrees;
      }
    }
    EXPECT_NEAR((pose.positions[lw] - pose.positions[le]).norm(), m.bone_length[le], 1e-5f);
  }
  // A thigh pointing up through the body (180 degrees from its rest, down): clamped around its
  // rest direction turned by the root.
  Positions p = b;
  const int lh = at(Joint::kLeftHip), lk = at(Joint::kLeftKnee);
  p[lk] = p[lh] - (b[lk] - b[lh]);
  const RetargetedPose pose = coned.retarget(frame_from_avatar(p), 0.0);
  EXPECT_NEAR(angle_degrees(pose.global[lh] * m.rest_direction[lh], pose.global[0] * m.rest_direction[lh]), 150.0f, 1e-2f);
  // Off: the extreme pose is followed exactly.
  Retargeter free(m);
  const RetargetedPose loose = free.retarget(frame_from_avatar(bent(179.0f)), 0.0);
  EXPECT_NEAR(angle_degrees(loose.global[ls] * m.rest_direction[ls], loose.global[le] * m.rest_direction[le]), 179.0f, 1e-2f);
}

// A forearm held still, then turning slowly, its wrist seen with 5 mm of noise at 30 Hz: the
// filter cuts the error to the truth while still (when moving, it trades some lag: not measured
// here) and the frame-to-frame jitter while moving; after a step it converges on the new pose.
TEST(RetargetFilter, ReducesJitterAndConvergesOnAStep) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  const int le = at(Joint::kLeftElbow), lw = at(Joint::kLeftWrist);
  const float forearm = (b[lw] - b[le]).norm();
  const Vector3f d = m.rest_direction[le];
  std::mt19937 rng(17);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  constexpr double kStill = 4.0;  // seconds still, then 10 degrees/s
  auto truth = [&](double t) {
    const float degrees = t < kStill ? 0.0f : static_cast<float>(10.0 * (t - kStill));
    return Vector3f(AngleAxisf(degrees * kDeg, Vector3f::UnitZ()) * d);
  };

  Retargeter raw(m), smooth(m, {.filter = true});
  double raw_error = 0, smooth_error = 0, raw_jitter = 0, smooth_jitter = 0;
  int still_frames = 0, moving_frames = 0;
  Vector3f raw_last = d, smooth_last = d;
  for (int k = 0; k < 300; ++k) {
    const double t = k / 30.0;
    Positions p = b;
    p[lw] = p[le] + forearm * truth(t) + Vector3f(noise(rng), noise(rng), noise(rng));
    const RetargetedPose a = raw.retarget(frame_from_avatar(p), t);
    const RetargetedPose s = smooth.retarget(frame_from_avatar(p), t);
    ASSERT_TRUE(all_finite(s));
    EXPECT_NEAR((s.positions[lw] - s.positions[le]).norm(), m.bone_length[le], 1e-5f);  // lengths stay exact
    const Vector3f ad = a.global[le] * d, sd = s.global[le] * d;
    if (t >= 1.0 && t < kStill) {  // still, the filter settled
      raw_error += std::pow(angle_degrees(ad, truth(t)), 2);
      smooth_error += std::pow(angle_degrees(sd, truth(t)), 2);
      ++still_frames;
    } else if (t >= kStill + 1.0) {  // moving
      raw_jitter += std::pow(angle_degrees(ad, raw_last), 2);
      smooth_jitter += std::pow(angle_degrees(sd, smooth_last), 2);
      ++moving_frames;
    }
    raw_last = ad;
    smooth_last = sd;
  }
  raw_error = std::sqrt(raw_error / still_frames);
  smooth_error = std::sqrt(smooth_error / still_frames);
  raw_jitter = std::sqrt(raw_jitter / moving_frames);
  smooth_jitter = std::sqrt(smooth_jitter / moving_frames);
  std::cout << "forearm direction still: RMS error " << raw_error << " -> " << smooth_error << " degrees; moving: RMS frame-to-frame change "
            << raw_jitter << " -> " << smooth_jitter << " degrees (the true motion: 0.33 degrees/frame)\n";
  EXPECT_LT(smooth_error, 0.5 * raw_error);
  EXPECT_LT(smooth_jitter, 0.5 * raw_jitter);

  // A step: the forearm jumps from the rest pose to straight up and stays there.
  Retargeter step(m, {.filter = true});
  Positions up = b;
  up[lw] = up[le] + forearm * Vector3f::UnitY();
  for (int k = 0; k < 30; ++k) (void)step.retarget(frame_from_avatar(b), k / 30.0);
  float first_after = 0, last = 0;
  for (int k = 30; k < 120; ++k) {
    const RetargetedPose s = step.retarget(frame_from_avatar(up), k / 30.0);
    const float error = angle_degrees(s.global[le] * d, Vector3f::UnitY());
    if (k == 30) first_after = error;
    EXPECT_LE(error, k == 30 ? 90.0f : last + 1e-3f) << "monotone convergence, frame " << k;
    last = error;
  }
  EXPECT_GT(first_after, 5.0f);  // it does filter
  EXPECT_LT(last, 0.1f);         // and arrives, within 3 s
}

TEST(Retargeter, RetargetAllocatesNothing) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  std::mt19937 rng(9);
  std::array<Quaternionf, kJointCount> rest;
  for (auto& q : rest) q = Quaternionf::UnitRandom();
  std::vector<schema::SkeletonFrame> frames;
  for (int k = 0; k < 200; ++k) frames.push_back(with_orientations(frame_from_avatar(random_pose(b, rng, 90.0f)), rest));
  frames[50].joints[3].position.setConstant(std::numeric_limits<float>::quiet_NaN());
  {  // the counter counts
    const long before = g_allocations.load();
    std::vector<schema::SkeletonFrame> copy = frames;
    EXPECT_GT(g_allocations.load(), before);
    EXPECT_EQ(copy.size(), frames.size());
  }
  for (const RetargetOptions& o : {RetargetOptions{}, RetargetOptions{.twist = true, .cones = true, .filter = true}}) {
    Retargeter r(m, o);
    float sink = 0;
    const long before = g_allocations.load();
    for (std::size_t k = 0; k < frames.size(); ++k) sink += r.retarget(frames[k], k / 30.0).global[5].w();
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0) << "allocations in " << frames.size() << " calls";
    EXPECT_TRUE(std::isfinite(sink));
  }
}

}  // namespace
}  // namespace avateer::avatar
