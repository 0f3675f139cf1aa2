// avateer/avatar_runtime/kinect.h — readers for three public Kinect v1 skeleton recordings, as
// 17-joint SkeletonFrames (skeleton.h). Formats and quirks: ../shared/data/body-notes.md §2.
//
//   Result<KinectClip> c = read_kinect("P1_1_1_p06.csv", KinectFormat::kMsrc12);
//   if (!c) return c.error();            // "P1_1_1_p06.csv: line 61: column 14 (ElbowLeft y): expected a number, found \"x\""
//   for (const schema::SkeletonFrame& f : c->frames) use(f);
//
// The formats (one frame per line unless said; numbers separated by spaces, tabs or commas; LF
// or CRLF; blank lines skipped):
//   kMsrc12      MSRC-12 gestures (.csv): timestamp_usec, then 20 joints x (x, y, z, w) = 81
//                columns, SDK joint order. w (0..1) is the joint's confidence. Rows whose 60
//                coordinates are all zero (no skeleton tracked: the first 20-56 rows, and 36 rows
//                mid-file in P1_1_7) are skipped. Time: timestamp - the first kept timestamp.
//   kUtKinect    UTKinect-Action3D: frameNo, then 20 joints x (x, y, z) = 61 columns, SDK order.
//                Frame numbers are RGB frame indices: sparse (gaps of 4-6) and sometimes repeated.
//                A repeated number is a second skeleton for the same index (on the shared files
//                none of the 25 repeats is an exact copy; they differ by centimetres, up to 12 cm
//                in those checked): the LATER row wins, the earlier is dropped (counted in
//                duplicates_dropped), so time rises strictly. Time: (frameNo - first frameNo) / fps, fps = options.fps or 30.
//                Confidence 1 (the format has none).
//   kMsrAction3d MSR Action3D world coordinates (*_skeleton3D.txt): 20 lines per frame, each
//                `x y z c`, in the dataset's own joint order (kMsrAction3dOrder, NOT the SDK's).
//                c is 0 in every frame for the derived joints (hip centre, spine, shoulder
//                centre, feet) and 0..1 for the measured ones, so it is not "seen or not": the
//                confidence is 0.5 + 0.5 c (0.5 = Kinect's "inferred"). Time: frame / fps, fps =
//                options.fps or 15 (the dataset paper's rate; the files do not say).
//
// Axes and units: all three are Kinect v1 skeleton space in metres — +Y up, +Z away from the
// sensor (depth 1.1-3.2 m), +X toward the sensor's left — which is our camera space
// (skeleton.h), so positions are copied as they are. Checked on every shared file
// (tests/avatar-runtime/kinect_data_test.cpp): the head is above the torso, and the person, who
// faces the sensor, has the left shoulder at the smaller x (on the person's left). MSR Action3D's
// columns are (horizontal, vertical = up, depth), the same axes.
//
// Joint map (Kinect SDK v1 NUI_SKELETON_POSITION_INDEX -> ours):
//   torso <- HipCenter (0)   neck <- ShoulderCenter (2)   head <- Head (3)
//   left_shoulder/elbow/wrist <- ShoulderLeft/ElbowLeft/WristLeft (4, 5, 6)
//   right_shoulder/elbow/wrist <- ShoulderRight/ElbowRight/WristRight (8, 9, 10)
//   left_hip/knee/foot <- HipLeft/KneeLeft/AnkleLeft (12, 13, 14)
//   right_hip/knee/foot <- HipRight/KneeRight/AnkleRight (16, 17, 18)
//   collars: synthesised (skeleton.h); Spine (1), the hands (7, 11) and the foot tips (15, 19)
//   are dropped. The torso is HipCenter, not Spine: it is where the hips hang from, as a BVH
//   root (Hips) is, so both kinds of source give the same tree. No orientations.
//
// Failure (never thrown): kIo (the file cannot be read), kTooLarge (over max_file_bytes, checked
// before reading), kParse (a non-number, a row with the wrong number of columns, an MSR Action3D
// file that ends inside a frame), kInvalid (a coordinate beyond kMaxKinectCoordinate, a
// confidence outside 0..1, time that runs backwards, no tracked frame at all, bad options). The
// error's source is the path (or the label given) and its field names the 1-based line and
// column and the joint: "line 61: column 14 (ElbowLeft y)".
// Thread safety: pure functions.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/avatar_runtime/skeleton.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::avatar {

enum class KinectFormat { kMsrc12, kUtKinect, kMsrAction3d };

// "msrc12", "utkinect", "msr3d".
const char* to_string(KinectFormat format);
// The inverse of to_string; fails (kInvalid, field "--kinect-format").
Result<KinectFormat> parse_kinect_format(std::string_view name);

inline constexpr int kKinectJointCount = 20;
// The Kinect SDK v1 joint names, in NUI_SKELETON_POSITION_INDEX order (HipCenter ... FootRight).
const char* kinect_joint_name(int sdk_index);
// MSR Action3D's joint k (0-based, file order) is SDK joint kMsrAction3dOrder[k]
// (from the dataset's drawskt.m bone list, body-notes.md §2b).
inline constexpr std::array<int, kKinectJointCount> kMsrAction3dOrder = {4, 8, 2, 1, 12, 16, 0, 5, 9, 6, 10, 7, 11, 13, 17, 14, 18, 15, 19, 3};
// The SDK joint that feeds each of our 17 joints (-1: a collar, synthesised).
inline constexpr std::array<int, schema::kSkeletonJointCount> kKinectToSkeleton = {0, 2, 3, -1, 4, 5, 6, -1, 8, 9, 10, 12, 13, 14, 16, 17, 18};
// The joint map above, as a JointMap (SDK names and indices).
JointMap kinect_joint_map();

// 20 joints in SDK order -> the 17 (collars synthesised); positions are copied, in metres.
schema::SkeletonFrame kinect_to_skeleton(const std::array<Eigen::Vector3f, kKinectJointCount>& positions,
                                         const std::array<float, kKinectJointCount>& confidence, std::int64_t capture_time_ns);

// Default limit on the file size: 64 MiB (the largest shared file is 1.9 MB; a row is ~750 bytes).
inline constexpr std::size_t kMaxKinectFileBytes = std::size_t{64} << 20;
// The largest coordinate accepted, metres (a Kinect v1 sees to about 8 m).
inline constexpr double kMaxKinectCoordinate = 100.0;

struct KinectReadOptions {
  // Frames per second of the frame numbers (utkinect; default 30) or of the frames (msr3d;
  // default 15). 0: the default. Not used by msrc12, which has timestamps. Finite, 0..1000.
  double fps = 0;
  std::size_t max_file_bytes = kMaxKinectFileBytes;
};

struct KinectClip {
  std::string source;
  KinectFormat format = KinectFormat::kMsrc12;
  std::vector<schema::SkeletonFrame> frames;  // times from 0, strictly rising; user empty, sequence = index
  double fps = 0;                             // the frames' mean rate: (frames - 1) / duration (0 for one frame)
  double time_base_fps = 0;                   // the rate the times are counted in (utkinect, msr3d), 0 for msrc12
  std::size_t rows = 0;                       // frames in the file (rows, or 20-line groups)
  std::size_t untracked_skipped = 0;          // all-zero frames skipped
  std::size_t duplicates_dropped = 0;         // rows replaced by a later row with the same time
  JointMap joint_map = kinect_joint_map();
};

// Parses a recording held in memory. `source` names it in errors.
Result<KinectClip> parse_kinect(std::string_view text, KinectFormat format, const std::string& source, const KinectReadOptions& options = {});
// Reads and parses a file (size checked first); errors name the path.
Result<KinectClip> read_kinect(const std::filesystem::path& path, KinectFormat format, const KinectReadOptions& options = {});

}  // namespace avateer::avatar
