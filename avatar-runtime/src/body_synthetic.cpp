// The generated walk (body_source.h: synthetic_walk_source): a treadmill walk built by forward
// kinematics from fixed segment lengths, so that the bones keep their lengths exactly.
//
// Body axes, in camera space: up u = +Y, forward f = -Z (toward the sensor), left l = u x f = -X.
// The pelvis turns about u by pelvis_yaw, the shoulder girdle by shoulder_yaw (the other way);
// each limb swings in the sagittal plane of its girdle: a direction at angle a from straight down
// is down(a) = -u cos(a) + f' sin(a) (f' the girdle's forward), positive a forward.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/avatar_runtime/skeleton.h"

namespace avateer::avatar {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr const char* kSource = "synthetic walk";

// Segment lengths and offsets as fractions of the height (Winter, "Biomechanics and Motor Control
// of Human Movement", segment lengths as fractions of height H, rounded; the joint spacings are
// joint centres, a little inside Winter's outer widths).
constexpr double kThigh = 0.245;               // hip joint to knee (0.530 H - 0.285 H)
constexpr double kShank = 0.245;               // knee to ankle (0.285 H - 0.039 H)
constexpr double kHipHalfSpacing = 0.055;      // hip centre to each hip joint, sideways
constexpr double kHipDrop = 0.03;              // hip centre above the hip joints
constexpr double kSpine = 0.258;               // hip centre to the shoulder centre (neck): 0.818 H - 0.56 H
constexpr double kNeckToHead = 0.10;           // shoulder centre to the head joint (the head's centre)
constexpr double kShoulderHalfSpacing = 0.10;  // shoulder centre to each shoulder joint
constexpr double kUpperArm = 0.186;
constexpr double kForearm = 0.146;

// The gait (angles in degrees; phase p of a leg is 0 at mid-swing's start of flexion, the leg
// swings forward while cos(p) > 0).
constexpr double kHipMean = 7.5, kHipAmplitude = 17.5;  // hip flexion -10 .. +25
constexpr double kKneeStance = 5, kKneeSwing = 55;      // knee flexion 5 .. 60
constexpr double kKneeLead = 0.35;                      // the knee's peak leads mid-swing (radians)
constexpr double kArmMean = 3, kArmAmplitude = 18;      // shoulder flexion -15 .. +21
constexpr double kElbowMin = 12, kElbowSwing = 18;      // elbow flexion 12 .. 30
constexpr double kArmAbduction = 6;                     // the arms hang a little out
constexpr double kPelvisYaw = 4, kShoulderYaw = 6;      // counter-rotation amplitudes
constexpr double kSpineLean = 3, kHeadLean = 5;         // forward leans from vertical
constexpr double kSwayFraction = 0.012;                 // pelvis sway over the stance leg, / H

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

Status check_range(const char* field, double v, double lo, double hi, bool lo_open = false) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (ok) return Ok{};
  return Error(ErrorKind::kInvalid, kSource, field,
               std::string("expected ") + (lo_open ? "more than " + fixed(lo, 0) + " and up to " : fixed(lo, 1) + "..") + fixed(hi, 1) + ", found " +
                   fixed(v, 3));
}

class SyntheticWalk final : public BodySource {
 public:
  explicit SyntheticWalk(const SyntheticWalkOptions& o) : o_(o) {
    frames_ = o.loop ? 0 : std::max<long long>(1, std::llround(o.seconds * o.fps));
    for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
      const auto j = static_cast<schema::SkeletonJoint>(i);
      if (j == schema::SkeletonJoint::kLeftCollar || j == schema::SkeletonJoint::kRightCollar) continue;  // synthesised
      map_.joints[i] = JointMap::Entry{std::string("synthetic ") + schema::joint_name(j), i};
    }
  }

  Result<std::optional<schema::SkeletonFrame>> next() override {
    if (!o_.loop && index_ >= frames_) return std::optional<schema::SkeletonFrame>();
    schema::SkeletonFrame f = frame(index_);
    ++index_;
    return std::optional<schema::SkeletonFrame>(std::move(f));
  }
  double fps() const override { return o_.fps; }
  std::string description() const override {
    std::string d = "synthetic walk: ";
    d += o_.loop ? "endless" : fixed(static_cast<double>(frames_) / o_.fps, 1) + " s (" + std::to_string(frames_) + " frames)";
    d += " at " + fixed(o_.fps, 1) + " fps, " + fixed(o_.height, 2) + " m tall, a gait cycle of " + fixed(o_.cycle_seconds, 2) + " s, " +
         fixed(o_.distance, 2) + " m from the sensor, facing it";
    return d;
  }
  JointMap joint_map() const override { return map_; }

 private:
  schema::SkeletonFrame frame(long long i) const {
    using J = schema::SkeletonJoint;
    const double h = o_.height;
    const double t = static_cast<double>(i) / o_.fps;
    const double phase = 2 * kPi * std::fmod(t / o_.cycle_seconds, 1.0);  // the left leg's
    const Eigen::Vector3d up = Eigen::Vector3d::UnitY(), forward = -Eigen::Vector3d::UnitZ(), left = up.cross(forward);

    // Legs: hip and knee flexion per side (0 left, 1 right, half a cycle apart).
    double hip[2], knee[2], drop[2];
    for (int s = 0; s < 2; ++s) {
      const double p = phase + s * kPi;
      hip[s] = (kHipMean + kHipAmplitude * std::sin(p)) * kDeg;
      const double c = std::max(0.0, std::cos(p + kKneeLead));
      knee[s] = (kKneeStance + kKneeSwing * c * c) * kDeg;
      drop[s] = h * (kThigh * std::cos(hip[s]) + kShank * std::cos(hip[s] - knee[s]));  // hip joint above the ankle
    }
    // The lower ankle stays at its height above the floor: the body rises and falls with the legs.
    const double floor = -o_.sensor_height;
    const double torso_y = floor + kSyntheticAnkleHeight * h + std::max(drop[0], drop[1]) + kHipDrop * h;
    // The pelvis sways over the stance leg (the left leg stands while cos(phase) < 0).
    const double sway = -kSwayFraction * h * std::cos(phase);
    const Eigen::Vector3d torso(0, torso_y, o_.distance);
    const Eigen::Vector3d pelvis_centre = torso + sway * left;

    // The pelvis turns so that the forward-swinging leg's hip leads; the shoulders turn against it.
    // (A turn by +a about +Y takes the left side, -X, backward to +Z.)
    const double pelvis_yaw = -kPelvisYaw * kDeg * std::sin(phase);
    const double shoulder_yaw = kShoulderYaw * kDeg * std::sin(phase);
    const Eigen::Matrix3d rp = Eigen::AngleAxisd(pelvis_yaw, up).toRotationMatrix();
    const Eigen::Matrix3d rs = Eigen::AngleAxisd(shoulder_yaw, up).toRotationMatrix();
    const Eigen::Vector3d pelvis_forward = rp * forward, pelvis_left = rp * left;
    const Eigen::Vector3d girdle_forward = rs * forward, girdle_left = rs * left;
    auto down = [&](double a, const Eigen::Vector3d& fwd) -> Eigen::Vector3d { return -up * std::cos(a) + fwd * std::sin(a); };

    std::array<Eigen::Vector3d, schema::kSkeletonJointCount> p;
    for (auto& v : p) v.setZero();
    auto at = [&](J j) -> Eigen::Vector3d& { return p[static_cast<int>(j)]; };
    // The hip centre is the pelvis centre (the sway moves the whole upper body with it).
    at(J::kTorso) = pelvis_centre;
    const J hips[2] = {J::kLeftHip, J::kRightHip}, knees[2] = {J::kLeftKnee, J::kRightKnee}, feet[2] = {J::kLeftFoot, J::kRightFoot};
    for (int s = 0; s < 2; ++s) {
      const double side = s == 0 ? 1.0 : -1.0;  // +1: along the left axis
      at(hips[s]) = pelvis_centre + side * kHipHalfSpacing * h * pelvis_left - kHipDrop * h * up;
      at(knees[s]) = at(hips[s]) + kThigh * h * down(hip[s], pelvis_forward);
      at(feet[s]) = at(knees[s]) + kShank * h * down(hip[s] - knee[s], pelvis_forward);
    }
    // Spine, head, shoulders.
    auto lean = [&](double a) -> Eigen::Vector3d { return up * std::cos(a) + forward * std::sin(a); };  // up, tilted forward
    at(J::kNeck) = pelvis_centre + kSpine * h * lean(kSpineLean * kDeg);
    at(J::kHead) = at(J::kNeck) + kNeckToHead * h * lean(kHeadLean * kDeg);
    const J shoulders[2] = {J::kLeftShoulder, J::kRightShoulder}, elbows[2] = {J::kLeftElbow, J::kRightElbow};
    const J wrists[2] = {J::kLeftWrist, J::kRightWrist};
    for (int s = 0; s < 2; ++s) {
      const double side = s == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d outward = side * girdle_left;
      at(shoulders[s]) = at(J::kNeck) + kShoulderHalfSpacing * h * outward;
      // Each arm swings with the opposite leg.
      const double opposite = std::sin(phase + (1 - s) * kPi);
      const double arm = (kArmMean + kArmAmplitude * opposite) * kDeg;
      const double elbow = (kElbowMin + kElbowSwing * std::max(0.0, opposite)) * kDeg;
      const double ab = kArmAbduction * kDeg;
      const Eigen::Vector3d upper = std::cos(ab) * down(arm, girdle_forward) + std::sin(ab) * outward;
      const Eigen::Vector3d lower = std::cos(ab) * down(arm + elbow, girdle_forward) + std::sin(ab) * outward;
      at(elbows[s]) = at(shoulders[s]) + kUpperArm * h * upper;
      at(wrists[s]) = at(elbows[s]) + kForearm * h * lower;
    }

    schema::SkeletonFrame f;
    f.sequence = static_cast<std::uint64_t>(i);
    f.capture_time_ns = std::llround(static_cast<double>(i) * 1e9 / o_.fps);
    for (int k = 0; k < schema::kSkeletonJointCount; ++k) {
      f.joints[k].position = p[k].cast<float>();
      f.joints[k].confidence = 1.0f;
    }
    return synthesise_collars(f);
  }

  SyntheticWalkOptions o_;
  long long frames_ = 0;
  long long index_ = 0;
  JointMap map_;
};

}  // namespace

Result<std::unique_ptr<BodySource>> synthetic_walk_source(const SyntheticWalkOptions& o) {
  if (Status s = check_range("fps", o.fps, 1, 240); !s) return s.error();
  if (!o.loop) {
    if (Status s = check_range("seconds", o.seconds, 0, 86400, true); !s) return s.error();
  }
  if (Status s = check_range("height", o.height, 1, 2.5); !s) return s.error();
  if (Status s = check_range("cycle_seconds", o.cycle_seconds, 0.4, 4); !s) return s.error();
  if (Status s = check_range("distance", o.distance, 0.5, 10); !s) return s.error();
  if (Status s = check_range("sensor_height", o.sensor_height, 0, 3); !s) return s.error();
  return std::unique_ptr<BodySource>(std::make_unique<SyntheticWalk>(o));
}

}  // namespace avateer::avatar
