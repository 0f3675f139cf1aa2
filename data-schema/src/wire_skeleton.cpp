// SkeletonFrame <-> skeleton_frame.fbs
#include "skeleton_frame_generated.h"
#include "wire_common.h"

namespace avateer::schema {
namespace {

using namespace detail;

constexpr const char* kJointNames[kSkeletonJointCount] = {
    "torso",       "neck",        "head",     "left_collar", "left_shoulder", "left_elbow", "left_wrist", "right_collar", "right_shoulder",
    "right_elbow", "right_wrist", "left_hip", "left_knee",   "left_foot",     "right_hip",  "right_knee", "right_foot"};
constexpr int kParents[kSkeletonJointCount] = {-1, 0, 1, 1, 3, 4, 5, 1, 7, 8, 9, 0, 11, 12, 0, 14, 15};

Status check_joint(const JointSample& j, const std::string& source, const std::string& field) {
  if (!j.position.allFinite() || j.position.cwiseAbs().maxCoeff() > 1e4f)
    return wire_invalid(source, field + ".position", "not finite or beyond 10 km");
  if (!std::isfinite(j.confidence) || j.confidence < 0 || j.confidence > 1) return wire_invalid(source, field + ".confidence", "expected 0..1");
  if (j.orientation) {
    if (!j.orientation->allFinite()) return wire_invalid(source, field + ".orientation", "not finite");
    // A rotation: orthonormal columns (a generous tolerance for float capture data).
    if ((j.orientation->transpose() * *j.orientation - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff() > 1e-2f) {
      return wire_invalid(source, field + ".orientation", "not a rotation (columns not orthonormal within 1e-2)");
    }
  }
  return Ok{};
}

}  // namespace

const char* joint_name(SkeletonJoint j) { return kJointNames[static_cast<int>(j)]; }

std::optional<SkeletonJoint> joint_parent(SkeletonJoint j) {
  const int p = kParents[static_cast<int>(j)];
  if (p < 0) return std::nullopt;
  return static_cast<SkeletonJoint>(p);
}

Result<std::vector<std::uint8_t>> encode_skeleton_frame(const SkeletonFrame& f) {
  if (Status s = check_user(f.user); !s) return s.error();
  if (f.media_time_ns && *f.media_time_ns < 0) return wire_invalid("", "media_time_ns", "expected >= 0, found " + std::to_string(*f.media_time_ns));
  std::vector<wire::Joint> joints;
  joints.reserve(kSkeletonJointCount);
  for (int i = 0; i < kSkeletonJointCount; ++i) {
    const JointSample& j = f.joints[i];
    if (Status s = check_joint(j, "", std::string("joints[") + std::to_string(i) + "] (" + kJointNames[i] + ")"); !s) return s.error();
    std::array<float, 9> m{};
    if (j.orientation) Eigen::Map<Eigen::Matrix3f>(m.data()) = *j.orientation;  // column-major
    wire::Mat3 mat(flatbuffers::span<const float, 9>(m.data(), 9));
    joints.emplace_back(wire::Vec3(j.position.x(), j.position.y(), j.position.z()), mat, j.orientation.has_value(), j.confidence);
  }
  flatbuffers::FlatBufferBuilder fbb(1024);
  const auto user = fbb.CreateString(f.user);
  const auto jv = fbb.CreateVectorOfStructs(joints);
  wire::SkeletonFrameBuilder b(fbb);
  b.add_schema_version(kWireVersion);
  b.add_user(user);
  b.add_sequence(f.sequence);
  b.add_capture_time_ns(f.capture_time_ns);
  b.add_joints(jv);
  if (f.media_time_ns) b.add_media_time_ns(*f.media_time_ns);
  fbb.Finish(b.Finish(), wire::SkeletonFrameIdentifier());
  return release(fbb);
}

Result<SkeletonFrame> decode_skeleton_frame(std::span<const std::uint8_t> input, const std::string& source) {
  std::vector<std::uint64_t> storage;
  const std::span<const std::uint8_t> bytes = aligned(input, storage);
  auto root = verify_message<wire::SkeletonFrame>(bytes, source, wire::SkeletonFrameIdentifier(), "SkeletonFrame");
  if (!root) return root.error();
  const wire::SkeletonFrame* m = *root;
  if (Status s = check_version(m->schema_version(), source); !s) return s.error();
  if (Status s = check_user(m->user(), source); !s) return s.error();
  SkeletonFrame f;
  f.user = m->user()->str();
  f.sequence = m->sequence();
  f.capture_time_ns = m->capture_time_ns();
  if (m->media_time_ns()) {
    if (*m->media_time_ns() < 0) return wire_invalid(source, "media_time_ns", "expected >= 0, found " + std::to_string(*m->media_time_ns()));
    f.media_time_ns = *m->media_time_ns();
  }
  if (!m->joints() || m->joints()->size() != kSkeletonJointCount) {
    return wire_invalid(source, "joints", "expected 17 joints, found " + std::to_string(m->joints() ? m->joints()->size() : 0));
  }
  for (int i = 0; i < kSkeletonJointCount; ++i) {
    const wire::Joint* j = m->joints()->Get(i);
    JointSample& out = f.joints[i];
    out.position = {j->position().x(), j->position().y(), j->position().z()};
    out.confidence = j->confidence();
    if (j->has_orientation()) {
      Eigen::Matrix3f r;
      for (int k = 0; k < 9; ++k) r.data()[k] = j->orientation().m()->Get(k);
      out.orientation = r;
    }
    if (Status s = check_joint(out, source, std::string("joints[") + std::to_string(i) + "] (" + kJointNames[i] + ")"); !s) return s.error();
  }
  return f;
}

}  // namespace avateer::schema
