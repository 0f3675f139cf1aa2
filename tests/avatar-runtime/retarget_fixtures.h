// Synthetic rigs and skeletons for the Algorithm 1 tests and bench (retarget.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "avateer/avatar_runtime/retarget.h"

namespace avateer::avatar::retarget_fixtures {

using Positions = std::array<Eigen::Vector3f, kJointCount>;

constexpr int at(Joint j) { return static_cast<int>(j); }

// A humanoid in T-pose, avatar space (metres, +Y up, facing +Z, its left at +X), with small
// offsets in z so that no bone is exactly axis-aligned.
inline Positions tpose_positions() {
  Positions p;
  p[at(Joint::kTorso)] = {0.0f, 1.00f, 0.0f};
  p[at(Joint::kNeck)] = {0.0f, 1.45f, -0.01f};
  p[at(Joint::kHead)] = {0.0f, 1.62f, 0.02f};
  p[at(Joint::kLeftCollar)] = {0.03f, 1.42f, 0.0f};
  p[at(Joint::kLeftShoulder)] = {0.18f, 1.42f, -0.01f};
  p[at(Joint::kLeftElbow)] = {0.45f, 1.42f, -0.02f};
  p[at(Joint::kLeftWrist)] = {0.70f, 1.42f, 0.0f};
  p[at(Joint::kLeftHip)] = {0.09f, 0.95f, 0.0f};
  p[at(Joint::kLeftKnee)] = {0.10f, 0.52f, 0.01f};
  p[at(Joint::kLeftFoot)] = {0.10f, 0.08f, -0.02f};
  // The right side: the left mirrored in x.
  for (auto [l, r] : {std::pair{Joint::kLeftCollar, Joint::kRightCollar}, std::pair{Joint::kLeftShoulder, Joint::kRightShoulder},
                      std::pair{Joint::kLeftElbow, Joint::kRightElbow}, std::pair{Joint::kLeftWrist, Joint::kRightWrist},
                      std::pair{Joint::kLeftHip, Joint::kRightHip}, std::pair{Joint::kLeftKnee, Joint::kRightKnee},
                      std::pair{Joint::kLeftFoot, Joint::kRightFoot}}) {
    p[at(r)] = p[at(l)];
    p[at(r)].x() = -p[at(r)].x();
  }
  return p;
}

inline RetargetRig rig_from(const Positions& p) {
  RetargetRig rig;
  for (int j = 0; j < kJointCount; ++j) rig.bind_positions[j] = p[j];
  return rig;
}

inline RetargetRig tpose_rig() { return rig_from(tpose_positions()); }

// Camera space <-> avatar space under face_viewer: the half-turn about +Y (its own inverse).
inline Eigen::Vector3f flip(const Eigen::Vector3f& v) { return {-v.x(), v.y(), -v.z()}; }
inline Eigen::Matrix3f flip(const Eigen::Matrix3f& r) {
  Eigen::Matrix3f t = r;
  t.row(0) = -t.row(0);
  t.row(2) = -t.row(2);
  return t;
}

// A SkeletonFrame (camera space) whose positions are `avatar` (avatar space) seen by the sensor.
inline schema::SkeletonFrame frame_from_avatar(const Positions& avatar, float confidence = 1.0f) {
  schema::SkeletonFrame f;
  f.user = "test";
  for (int j = 0; j < kJointCount; ++j) {
    f.joints[j].position = flip(avatar[j]);
    f.joints[j].confidence = confidence;
  }
  return f;
}

inline int parent(int j) {
  const auto p = schema::joint_parent(static_cast<Joint>(j));
  return p ? at(*p) : -1;
}

// A random tracked skeleton (avatar space): the torso somewhere near the origin, every other joint
// at a random direction and a random length (0.05 to 0.5 m) from its parent. Not humanly
// plausible on purpose: Algorithm 1 must follow any directions.
inline Positions random_skeleton(std::mt19937& rng) {
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<float> length(0.05f, 0.5f);
  Positions p;
  p[0] = Eigen::Vector3f(gauss(rng), 1.0f + gauss(rng), gauss(rng)) * 0.5f;
  for (int j = 1; j < kJointCount; ++j) {
    Eigen::Vector3f d(gauss(rng), gauss(rng), gauss(rng));
    p[j] = p[parent(j)] + length(rng) * d.normalized();
  }
  return p;
}

// A plausible random pose: the bind pose with each bone turned by a random rotation of up to
// `max_degrees` in its parent's frame (forward kinematics on the rig), the whole turned and moved.
inline Positions random_pose(const Positions& bind, std::mt19937& rng, float max_degrees) {
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto random_rotation = [&](float degrees) {
    const Eigen::Vector3f axis = Eigen::Vector3f(gauss(rng), gauss(rng), gauss(rng)).normalized();
    return Eigen::Quaternionf(Eigen::AngleAxisf(unit(rng) * degrees * std::numbers::pi_v<float> / 180.0f, axis));
  };
  std::array<Eigen::Quaternionf, kJointCount> g;
  Positions p;
  g[0] = random_rotation(180.0f);
  p[0] = bind[0] + Eigen::Vector3f(gauss(rng), 0.1f * gauss(rng), gauss(rng));
  for (int j = 1; j < kJointCount; ++j) {
    const int pa = parent(j);
    g[j] = g[pa] * random_rotation(max_degrees);
    p[j] = p[pa] + g[pa] * (bind[j] - bind[pa]);
  }
  return p;
}

inline float angle_degrees(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float c = std::clamp(a.normalized().dot(b.normalized()), -1.0f, 1.0f);
  const float s = a.normalized().cross(b.normalized()).norm();
  return std::atan2(s, c) * 180.0f / std::numbers::pi_v<float>;
}

// The angle of the rotation a^-1 b, in degrees.
inline float angle_degrees(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b) {
  return a.angularDistance(b) * 180.0f / std::numbers::pi_v<float>;
}

inline bool all_finite(const RetargetedPose& pose) {
  for (int j = 0; j < kJointCount; ++j) {
    if (!pose.global[j].coeffs().allFinite() || !pose.local[j].coeffs().allFinite() || !pose.positions[j].allFinite()) return false;
  }
  return pose.root_translation.allFinite();
}

}  // namespace avateer::avatar::retarget_fixtures
