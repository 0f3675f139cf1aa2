// The paper's Algorithm 1 (retarget.h): the offline step (prepare_retarget: L_i, d_i) and the
// per-frame step (Retargeter::retarget: s_i, m_i, theta_i, q_lo, q_i, re-chaining).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "avateer/avatar_runtime/retarget.h"
#include "retarget_extras.h"

namespace avateer::avatar {
namespace {

// Each joint's designated child: the far end of the bone that starts at it (retarget.h), -1 for
// the root (its rotation comes from the torso frame) and the tips (head, wrists, feet).
constexpr std::array<int, kJointCount> kDesignatedChild = {-1, 2,  -1,      // torso, neck -> head, head
                                                           4,  5,  6,  -1,  // left collar -> shoulder -> elbow -> wrist
                                                           8,  9,  10, -1,  // right
                                                           12, 13, -1,      // left hip -> knee -> foot
                                                           15, 16, -1};     // right

// Where 1 + d_i . s_i falls below this (theta_i within about 0.08 degrees of 180), m_i is too
// short to give the axis: the half-turn about a stable axis is used instead.
constexpr float kAntiParallel = 1e-6f;
// An orientation whose columns are further than this from orthonormal is not a rotation: ignored.
constexpr float kOrientationTolerance = 1e-2f;

constexpr int at(Joint j) { return static_cast<int>(j); }

Error rig_error(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "retarget rig", field, what); }

std::string joint_field(const char* array, int j) { return std::string(array) + "[" + schema::joint_name(static_cast<Joint>(j)) + "]"; }

// Camera space -> avatar space (retarget.h, "Spaces"): T = diag(-1, 1, -1), exactly.
Eigen::Vector3f to_avatar(const Eigen::Vector3f& v, bool face_viewer) { return face_viewer ? Eigen::Vector3f(-v.x(), v.y(), -v.z()) : v; }
Eigen::Matrix3f to_avatar(const Eigen::Matrix3f& r, bool face_viewer) {
  if (!face_viewer) return r;
  Eigen::Matrix3f t = r;
  t.row(0) = -t.row(0);
  t.row(2) = -t.row(2);
  return t;
}

bool is_rotation(const Eigen::Matrix3f& r) {
  if (!r.allFinite()) return false;
  if ((r.transpose() * r - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff() > kOrientationTolerance) return false;
  return r.determinant() > 0;
}

Eigen::Quaternionf to_quaternion(const Eigen::Matrix3f& r) {
  Eigen::Quaternionf q(r);
  q.normalize();
  return q;
}

// The tracked hip -> knee -> foot length, averaged over the sides seen; 0 when neither is.
float tracked_leg_length(const std::array<std::optional<Eigen::Vector3f>, kJointCount>& p) {
  float sum = 0;
  int sides = 0;
  for (const auto [hip, knee, foot] : {std::array{at(Joint::kLeftHip), at(Joint::kLeftKnee), at(Joint::kLeftFoot)},
                                       std::array{at(Joint::kRightHip), at(Joint::kRightKnee), at(Joint::kRightFoot)}}) {
    if (p[hip] && p[knee] && p[foot]) {
      sum += (*p[knee] - *p[hip]).norm() + (*p[foot] - *p[knee]).norm();
      ++sides;
    }
  }
  return sides > 0 ? sum / static_cast<float>(sides) : 0.0f;
}

// q_lo: the rotation by theta_i = acos(d_i . s_i) about m_i / |m_i|, m_i = d_i x s_i, which takes
// d onto s. theta_i is not formed: (1 + cos theta_i, m_i) = 2 cos(theta_i / 2) (cos(theta_i / 2),
// sin(theta_i / 2) m_i / |m_i|), so normalising that 4-vector gives q_lo (and the identity for
// d = s). `last_axis` (io): the bone's last m_i (unnormalised, |m_i| > 1e-3), zero before one;
// its direction, else `stable_axis`, is the axis of the half-turn when d = -s.
Eigen::Quaternionf bone_rotation(const Eigen::Vector3f& d, const Eigen::Vector3f& s, const Eigen::Vector3f& stable_axis, Eigen::Vector3f& last_axis) {
  const Eigen::Vector3f m = d.cross(s);  // m_i
  const float cos_theta = d.dot(s);      // cos theta_i
  if (1.0f + cos_theta > kAntiParallel) {
    Eigen::Quaternionf q_lo(1.0f + cos_theta, m.x(), m.y(), m.z());
    q_lo.normalize();
    if (m.squaredNorm() > 1e-6f) last_axis = m;  // |m_i| = sin theta_i > 1e-3: kept unnormalised
    return q_lo;
  }
  // Anti-parallel: the half-turn about an axis perpendicular to d (the last axis is: m_i is), then
  // the small rotation from -d onto s, well conditioned, so that q_lo d = s still holds exactly.
  const Eigen::Vector3f axis = last_axis.squaredNorm() > 0 ? Eigen::Vector3f(last_axis.normalized()) : stable_axis;
  const Eigen::Quaternionf half_turn(0.0f, axis.x(), axis.y(), axis.z());
  const Eigen::Vector3f m2 = (-d).cross(s);
  Eigen::Quaternionf rest(1.0f - cos_theta, m2.x(), m2.y(), m2.z());
  rest.normalize();
  Eigen::Quaternionf q_lo = rest * half_turn;
  q_lo.normalize();
  return q_lo;
}

}  // namespace

Result<RetargetModel> prepare_retarget(const RetargetRig& rig) {
  for (int j = 0; j < kJointCount; ++j) {
    if (rig.bind_positions[j] && !rig.bind_positions[j]->allFinite()) return rig_error(joint_field("bind_positions", j), "not finite");
    if (rig.bind_tips[j] && !rig.bind_tips[j]->allFinite()) return rig_error(joint_field("bind_tips", j), "not finite");
  }
  for (Joint j : {Joint::kTorso, Joint::kLeftHip, Joint::kRightHip, Joint::kLeftShoulder, Joint::kRightShoulder}) {
    if (!rig.bind_positions[at(j)]) {
      return rig_error(joint_field("bind_positions", at(j)),
                       "missing (the torso frame needs the torso, the neck or the head, both hips and both shoulders)");
    }
  }
  const Joint up = rig.bind_positions[at(Joint::kNeck)] ? Joint::kNeck : Joint::kHead;
  if (!rig.bind_positions[at(up)]) {
    return rig_error(joint_field("bind_positions", at(Joint::kNeck)), "missing, and no head either (the torso frame's up axis needs one of them)");
  }
  const std::optional<Eigen::Matrix3f> frame = torso_frame(rig.bind_positions, up);
  if (!frame) {
    return rig_error("bind_positions",
                     "the bind pose's torso frame is degenerate (hips or shoulders coincident, or the neck "
                     "not above the torso)");
  }

  RetargetModel m;
  m.rig = rig;
  m.torso_up = up;
  m.bind_torso_frame = *frame;
  m.bone_child.fill(-1);
  m.tracked_child.fill(-1);
  m.bone_parent.fill(-1);
  m.rest_direction.fill(Eigen::Vector3f::Zero());
  m.stable_axis.fill(Eigen::Vector3f::Zero());
  const auto& b = rig.bind_positions;
  for (int i = 1; i < kJointCount; ++i) {
    if (!b[i]) continue;
    int c = kDesignatedChild[i];
    int last_absent = -1;  // the deepest joint of the chain the avatar lacks
    while (c >= 0 && !b[c]) {
      last_absent = c;
      c = kDesignatedChild[c];
    }
    Eigen::Vector3f bone = Eigen::Vector3f::Zero();
    if (c >= 0) {
      m.bone_child[i] = c;
      m.bone_parent[c] = i;
      bone = *b[c] - *b[i];
      m.tracked_child[i] = c;
    } else if (rig.bind_tips[i]) {
      bone = *rig.bind_tips[i] - *b[i];
      m.tracked_child[i] = last_absent;  // -1 for a real tip: a rest axis for the twist only
    }
    const float length = bone.norm();  // L_i
    if (length > kMinBindBone) {
      m.bone_length[i] = length;
      m.rest_direction[i] = bone / length;  // d_i
      m.stable_axis[i] = detail::any_perpendicular(m.rest_direction[i]);
    } else {
      m.tracked_child[i] = -1;  // coincident with its child: no direction
    }
  }
  // The avatar's leg (hip -> knee -> foot along the bones) and spine, for the root motion's scale.
  float legs = 0;
  int sides = 0;
  for (Joint hip : {Joint::kLeftHip, Joint::kRightHip}) {
    const int foot = at(hip) + 2;
    if (!b[foot]) continue;
    float length = 0;
    int j = at(hip);
    while (j != foot && m.bone_child[j] >= 0) {
      length += m.bone_length[j];
      j = m.bone_child[j];
    }
    if (j == foot) {
      legs += length;
      ++sides;
    }
  }
  m.leg_length = sides > 0 ? legs / static_cast<float>(sides) : 0.0f;
  m.spine_length = (*b[at(up)] - *b[at(Joint::kTorso)]).norm();
  return m;
}

Retargeter::Retargeter(RetargetModel model, RetargetOptions options) : model_(std::move(model)), options_(options) {
  for (int j = 0; j < kJointCount; ++j) {
    const auto p = schema::joint_parent(static_cast<Joint>(j));
    parent_[j] = p ? at(*p) : -1;
  }
  cos_cone_ = std::cos(options_.cone_degrees * (std::numbers::pi_v<float> / 180.0f));
  sin_cone_ = std::sin(options_.cone_degrees * (std::numbers::pi_v<float> / 180.0f));
  reset();
}

void Retargeter::reset() {
  last_local_.fill(Eigen::Quaternionf::Identity());
  last_axis_.fill(Eigen::Vector3f::Zero());
  twist_.fill(Twist{});
  filter_.fill(OneEuro{});
  first_torso_.reset();
  root_scale_ = 1;
  last_root_translation_.setZero();
  root_sensor_offset_.reset();
  last_seconds_ = 0;
  has_last_seconds_ = false;
}

// The frame's good joints: P_j in avatar space (nullopt where low-confidence or not finite), and
// the sensor orientations used (the root's; each bone's for the twist), left in the frame in
// camera space: sensor[j] points at a good one, or is null.
struct Retargeter::Tracked {
  std::array<std::optional<Eigen::Vector3f>, kJointCount> p;
  std::array<const Eigen::Matrix3f*, kJointCount> sensor{};
};

// Algorithm 1, per frame. The loop is the paper's, bone by bone, parents first (the DESIGN.md
// joint order is a topological order); each step marked "extra" is an option beyond the paper
// (retarget.h, RetargetOptions) or the root, which has no bone.
RetargetedPose Retargeter::retarget(const schema::SkeletonFrame& frame, double seconds) {
  const RetargetModel& m = model_;
  const RetargetOptions& o = options_;
  const numerics::OneEuroTimeStep<float> step = filter_step(seconds);  // extra: the filter's time step
  const Tracked t = tracked_joints(frame);                             // P, in avatar space
  RetargetedPose out;
  retarget_root(t, step, out);  // extra: G_root from the torso frame or its sensor; the root motion

  std::array<Eigen::Vector3f, kJointCount> u;  // u_i = q_lo d_i, the bone's retargeted direction
  for (int i = 1; i < kJointCount; ++i) {
    const Eigen::Quaternionf& q_pa = out.global[parent_[i]];  // the parent's global rotation
    if (!aims_a_bone(i)) {                                    // no tracked bone: follows its parent
      follow_parent(i, t, out);
      continue;
    }
    const std::optional<Eigen::Vector3f> s = tracked_direction(t, i);  // s_i = (P_c - P_i) / |P_c - P_i|
    if (!s) {                                                          // extra: not tracked: hold q_i
      hold_last_rotation(i, out, u[i]);
      continue;
    }
    const Eigen::Vector3f s_i = o.cones ? within_cone(i, *s, out, u) : *s;  // extra: the joint's cone
    // m_i = d_i x s_i, theta_i = acos(d_i . s_i), q_lo = the turn by theta_i about m_i: q_lo d_i = s_i.
    Eigen::Quaternionf q_lo = bone_rotation(m.rest_direction[i], s_i, m.stable_axis[i], last_axis_[i]);
    if (o.twist) q_lo = twisted(q_lo, i, t);                                                            // extra: the twist about s_i, from the sensor
    if (o.filter) q_lo = detail::one_euro(q_lo, step, o.filter_min_cutoff, o.filter_beta, filter_[i]);  // extra
    u[i] = o.filter ? Eigen::Vector3f(q_lo * m.rest_direction[i]) : s_i;
    out.global[i] = q_lo;
    const Eigen::Quaternionf q_i = q_pa.conjugate() * q_lo;  // q_i = (q_pa)^-1 q_lo (unit: both are)
    out.local[i] = q_i;
    last_local_[i] = q_i;
  }
  rechain_positions(u, out);  // X_c = X_i + L_i u_i, from the root
  return out;
}

// The One Euro filter's step: dt from the last call's `seconds` (1/30 s without), clamped to
// [1 us, 1 s].
numerics::OneEuroTimeStep<float> Retargeter::filter_step(double seconds) {
  float dt = 1.0f / 30.0f;
  if (std::isfinite(seconds)) {
    if (has_last_seconds_) dt = static_cast<float>(std::clamp(seconds - last_seconds_, 1e-6, 1.0));
    last_seconds_ = seconds;
    has_last_seconds_ = true;
  }
  return options_.filter ? numerics::one_euro_time_step(dt, kFilterDerivativeCutoff) : numerics::OneEuroTimeStep<float>{};
}

Retargeter::Tracked Retargeter::tracked_joints(const schema::SkeletonFrame& frame) const {
  const RetargetModel& m = model_;
  const RetargetOptions& o = options_;
  Tracked t;
  for (int j = 0; j < kJointCount; ++j) {
    const schema::JointSample& js = frame.joints[j];
    if (!(js.confidence >= o.min_confidence) || !js.position.allFinite()) continue;
    t.p[j] = to_avatar(js.position, o.face_viewer);
    if ((j == 0 || (o.twist && m.has_direction(j))) && js.orientation && is_rotation(*js.orientation)) {
      t.sensor[j] = &*js.orientation;
    }
  }
  return t;
}

// The root: G_root from the calibrated sensor orientation, else from the torso frame, else held;
// with root_motion, the torso's translation since the first frame, scaled to the avatar.
void Retargeter::retarget_root(const Tracked& t, const numerics::OneEuroTimeStep<float>& step, RetargetedPose& out) {
  const RetargetModel& m = model_;
  const RetargetOptions& o = options_;
  const auto& p = t.p;
  const std::optional<Eigen::Matrix3f> f = torso_frame(p, m.torso_up);
  std::optional<Eigen::Quaternionf> g_root;
  if (t.sensor[0]) {
    const Eigen::Matrix3f r = to_avatar(*t.sensor[0], o.face_viewer);
    if (!root_sensor_offset_ && f) root_sensor_offset_ = f->transpose() * r;  // C = F(P_1)^T R_1
    if (root_sensor_offset_) g_root = to_quaternion(r * root_sensor_offset_->transpose() * m.bind_torso_frame.transpose());
  }
  if (!g_root && f) g_root = to_quaternion(*f * m.bind_torso_frame.transpose());  // F(P) F(B)^T
  Eigen::Quaternionf g;
  if (g_root) {
    g = o.filter ? detail::one_euro(*g_root, step, o.filter_min_cutoff, o.filter_beta, filter_[0]) : *g_root;
    last_local_[0] = g;
  } else {
    g = last_local_[0];
    out.held[0] = true;
    if (o.filter) detail::one_euro_follow(g, filter_[0]);
  }
  out.global[0] = g;
  out.local[0] = g;
  if (o.root_motion) {
    if (p[0]) {
      if (!first_torso_) {
        first_torso_ = p[0];
        const float tracked_legs = tracked_leg_length(p);
        const auto& up = p[at(m.torso_up)];
        const float tracked_spine = up ? (*up - *p[0]).norm() : 0.0f;
        if (m.leg_length > 0 && tracked_legs > 1e-3f) {
          root_scale_ = m.leg_length / tracked_legs;
        } else if (m.spine_length > 0 && tracked_spine > 1e-3f) {
          root_scale_ = m.spine_length / tracked_spine;
        } else {
          root_scale_ = 1;
        }
      }
      last_root_translation_ = root_scale_ * (*p[0] - *first_torso_);
    }
    out.root_translation = last_root_translation_;
  }
  out.positions[0] = *m.rig.bind_positions[0] + out.root_translation;
}

// Joint i has a bone the tracker can aim: the avatar has it, a rest direction d_i, and a tracked
// child c (the designated child, or the deepest joint of a chain the avatar lacks).
bool Retargeter::aims_a_bone(int i) const { return model_.has_joint(i) && model_.has_direction(i) && model_.tracked_child[i] >= 0; }

// A joint without a bone to aim: local identity (global = the parent's); with the twist, a tip's
// twist about its rest axis. A joint the avatar lacks just follows its parent.
void Retargeter::follow_parent(int i, const Tracked& t, RetargetedPose& out) {
  const Eigen::Quaternionf& q_pa = out.global[parent_[i]];
  if (model_.has_joint(i) && options_.twist && model_.has_direction(i)) {
    out.global[i] = twisted(q_pa, i, t);
    out.local[i] = twist_[i].rest_twist;  // q_pa^-1 (q_pa t) = t
  } else {
    out.global[i] = q_pa;
  }
}

// s_i, the tracked bone's unit direction; nullopt when the joint or its tracked child is not
// good, or the tracked bone is shorter than kMinTrackedBone.
std::optional<Eigen::Vector3f> Retargeter::tracked_direction(const Tracked& t, int i) const {
  const int c = model_.tracked_child[i];
  if (!(t.p[i] && t.p[c])) return std::nullopt;
  const Eigen::Vector3f bone = *t.p[c] - *t.p[i];
  const float tracked_length = bone.norm();
  if (!(tracked_length > kMinTrackedBone)) return std::nullopt;
  return Eigen::Vector3f(bone / tracked_length);
}

// The last good local rotation, under the parent's rotation of this frame.
void Retargeter::hold_last_rotation(int i, RetargetedPose& out, Eigen::Vector3f& u_i) {
  const Eigen::Quaternionf& q_pa = out.global[parent_[i]];
  out.local[i] = last_local_[i];
  out.global[i] = (q_pa * last_local_[i]).normalized();
  u_i = out.global[i] * model_.rest_direction[i];
  out.held[i] = true;
  if (options_.filter) detail::one_euro_follow(out.global[i], filter_[i]);
}

// s_i clamped to the cone around the parent bone's retargeted direction (the root's: its rotated
// rest direction).
Eigen::Vector3f Retargeter::within_cone(int i, const Eigen::Vector3f& s_i, const RetargetedPose& out,
                                        const std::array<Eigen::Vector3f, kJointCount>& u) const {
  const int a = model_.bone_parent[i];
  const Eigen::Vector3f reference = (a >= 0 && model_.has_direction(a)) ? u[a] : Eigen::Vector3f(out.global[0] * model_.rest_direction[i]);
  return detail::clamp_to_cone(s_i, reference, cos_cone_, sin_cone_);
}

// The twist of joint i from its sensor (in avatar space), or its last twist.
Eigen::Quaternionf Retargeter::twisted(const Eigen::Quaternionf& base, int i, const Tracked& t) {
  if (!t.sensor[i]) return detail::apply_twist(base, model_.rest_direction[i], nullptr, twist_[i]);
  const Eigen::Matrix3f r = to_avatar(*t.sensor[i], options_.face_viewer);
  return detail::apply_twist(base, model_.rest_direction[i], &r, twist_[i]);
}

// Re-chaining from the root: X_c = X_i + L_i q_lo d_i (= u_i) along the bones; the joints hanging
// off the root rigidly: X_j = X_torso + G_root (B_j - B_torso); absent joints on their parent.
void Retargeter::rechain_positions(const std::array<Eigen::Vector3f, kJointCount>& u, RetargetedPose& out) const {
  const RetargetModel& m = model_;
  const Eigen::Vector3f& bind_torso = *m.rig.bind_positions[0];
  for (int j = 1; j < kJointCount; ++j) {
    if (!m.has_joint(j)) {
      out.positions[j] = out.positions[parent_[j]];
      continue;
    }
    const int a = m.bone_parent[j];
    if (a >= 0) {
      out.positions[j] = out.positions[a];
      if (m.has_direction(a)) out.positions[j] += m.bone_length[a] * u[a];
    } else {
      out.positions[j] = out.positions[0] + out.global[0] * (*m.rig.bind_positions[j] - bind_torso);
    }
  }
}

}  // namespace avateer::avatar
