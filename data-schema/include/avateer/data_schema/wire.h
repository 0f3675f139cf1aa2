// avateer/data_schema/wire.h — the messages that cross the network, as our own value types.
//
// On the wire each is a FlatBuffers buffer (schemas: data-schema/schemas/wire/*.fbs; prose:
// data-schema/docs/wire.md) with its own file identifier. decode_*() runs the FlatBuffers verifier
// first, then checks the identifier, schema_version and every field; a hostile or damaged packet
// gives an Error (naming `source`, e.g. the subject, and the field), never a crash.
// encode_*() validates too, and refuses to send what a receiver would refuse. Input may sit at any
// address (transports hand payloads over unaligned); a buffer not aligned to 8 bytes is copied
// before FlatBuffers reads it in place.
//
//   FaceFrame f; f.user = "alice"; f.landmarks = points; ...
//   Result<std::vector<std::uint8_t>> bytes = encode_face_frame(f);
//   Result<FaceFrame> back = decode_face_frame(*bytes, "avateer.lab.alice.face");
//
// Conventions: positions in metres; image landmarks in pixels (x right, y down, 0-based);
// capture_time_ns on the capturer's monotonic clock (ChannelAnnounce gives the wall-clock offset).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::uint16_t kWireVersion = 1;
// A FaceFrame whose landmarks use a delta-Rice coding (landmark_packing.h) says schema_version 2,
// so that a version-1 reader, which would take the code for fixed-width q's, refuses it.
inline constexpr std::uint16_t kFaceFrameCodedVersion = 2;
inline constexpr std::size_t kMaxMessageBytes = std::size_t{8} << 20;  // below NATS's largest max_payload
inline constexpr int kSkeletonJointCount = 17;

// The 17 joints of the paper's Fig. 3, in traversal order. "Left" is the tracked person's left.
enum class SkeletonJoint : int {
  kTorso,
  kNeck,
  kHead,
  kLeftCollar,
  kLeftShoulder,
  kLeftElbow,
  kLeftWrist,
  kRightCollar,
  kRightShoulder,
  kRightElbow,
  kRightWrist,
  kLeftHip,
  kLeftKnee,
  kLeftFoot,
  kRightHip,
  kRightKnee,
  kRightFoot,
};
const char* joint_name(SkeletonJoint j);  // "torso", "neck", ..., "right_foot"
// The parent of each joint in the hierarchy (torso is the root: nullopt).
std::optional<SkeletonJoint> joint_parent(SkeletonJoint j);

struct JointSample {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // metres, camera space, +Y up
  std::optional<Eigen::Matrix3f> orientation;          // columns are the joint's axes
  float confidence = 0;                                // 0..1
  bool operator==(const JointSample& o) const {
    return position == o.position && orientation.has_value() == o.orientation.has_value() && (!orientation || *orientation == *o.orientation) &&
           confidence == o.confidence;
  }
};

struct SkeletonFrame {
  std::string user;
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;
  std::array<JointSample, kSkeletonJointCount> joints{};
  std::optional<std::int64_t> media_time_ns;  // a file source's own time (>= 0); see wire.md
  bool operator==(const SkeletonFrame&) const = default;
};

struct HeadPose {
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();  // unit, template space
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();         // metres, template space
  bool operator==(const HeadPose& o) const { return rotation.coeffs() == o.rotation.coeffs() && translation == o.translation; }
};

struct NamedWeight {
  std::string name;
  float value = 0;
  bool operator==(const NamedWeight&) const = default;
};

struct FaceFrame {
  std::string user;
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;
  int image_width = 0, image_height = 0;
  std::string template_id;
  Eigen::MatrixX2d landmarks;  // N x 2 pixels; after decoding, the quantised values. 0 rows:
                               // the capturer found no face in this frame (then no head
                               // pose, no weights, fit_quality 0; see wire.md)
  std::vector<bool> visible;   // empty (all visible) or N entries
  std::optional<HeadPose> head_pose;
  std::vector<NamedWeight> weights;
  std::optional<float> fit_quality;           // 0..1
  std::optional<std::int64_t> media_time_ns;  // a file source's own time (>= 0); see wire.md
  bool operator==(const FaceFrame& o) const;
};

struct TextureFrame {
  std::string user;
  std::uint64_t face_sequence = 0;
  std::vector<std::uint8_t> jpeg;
  bool operator==(const TextureFrame&) const = default;
};

enum class StreamKind : std::uint8_t { kBody = 0, kFace = 1, kTexture = 2 };
const char* to_string(StreamKind s);  // "body", "face", "texture" (the subject's last token)

struct AssetInfo {
  std::string id;
  std::string kind;
  std::string sha256;
  std::uint64_t size = 0;
  bool operator==(const AssetInfo&) const = default;
};

struct ChannelAnnounce {
  std::string user, room;
  std::vector<StreamKind> streams;
  std::string template_id;  // empty when none
  std::string avatar_id;    // empty when none
  std::vector<AssetInfo> assets;
  std::int64_t wall_clock_offset_ns = 0;
  std::uint32_t announce_period_ms = 1000;
  std::uint64_t sequence = 0;
  bool operator==(const ChannelAnnounce&) const = default;
};

struct FaceEncodeOptions {
  double max_rms_px = 0.05;  // landmark quantisation target per coordinate
};

Result<std::vector<std::uint8_t>> encode_skeleton_frame(const SkeletonFrame& f);
Result<SkeletonFrame> decode_skeleton_frame(std::span<const std::uint8_t> bytes, const std::string& source);

Result<std::vector<std::uint8_t>> encode_face_frame(const FaceFrame& f, const FaceEncodeOptions& options = {});
Result<FaceFrame> decode_face_frame(std::span<const std::uint8_t> bytes, const std::string& source);

Result<std::vector<std::uint8_t>> encode_texture_frame(const TextureFrame& f);
Result<TextureFrame> decode_texture_frame(std::span<const std::uint8_t> bytes, const std::string& source);

Result<std::vector<std::uint8_t>> encode_channel_announce(const ChannelAnnounce& a);
Result<ChannelAnnounce> decode_channel_announce(std::span<const std::uint8_t> bytes, const std::string& source);

// Which message a buffer holds, from its file identifier (no verification).
enum class MessageKind { kUnknown, kSkeletonFrame, kFaceFrame, kTextureFrame, kChannelAnnounce };
MessageKind identify_message(std::span<const std::uint8_t> bytes);

}  // namespace avateer::schema
