// avateer/avatar_runtime/openni.h — live skeletons from a depth sensor through OpenNI2 and
// PrimeSense/Occipital NiTE2, loaded at run time with dlopen().
//
// NiTE2 is proprietary and not in Debian, so avateer neither links it nor needs its headers: the
// loader dlopen()s libOpenNI2.so (Debian: libopenni2-0) and libNiTE2.so (installed by hand, e.g.
// from a NiTE-Linux-x64-2.2 archive, with its NiTE2/ data folder beside the library or on
// LD_LIBRARY_PATH) and resolves the C entry points it needs (oniInitialize, oniShutdown,
// niteInitialize, niteShutdown, niteInitializeUserTracker, niteShutdownUserTracker,
// niteStartSkeletonTracking, niteReadUserTrackerFrame, niteUserTrackerFrameRelease), with the
// struct layouts of NiTE 2.2's NiteCTypes.h copied in src/openni_dlopen.cpp. When a library or a
// symbol is missing, open_openni_source() and check_nite_available() fail with kUnsupported and
// the message "NiTE2 not installed (it is not in Debian)" plus what dlopen()/dlsym() said.
//
//   Result<std::unique_ptr<BodySource>> s = open_openni_source({});
//   if (!s) { std::cerr << s.error().message() << "\n"; return 1; }
//   // next() blocks for the sensor's next frame (30 fps) and yields the first tracked user.
//
// Joint map (NiTE2's 15 joints -> ours): torso <- TORSO (NiTE's torso is the mid-spine, higher
// than a Kinect HipCenter or a BVH Hips), neck <- NECK, head <- HEAD, shoulders <- *_SHOULDER,
// elbows <- *_ELBOW, wrists <- *_HAND (NiTE has no wrist: its hand joint is the palm), hips <-
// *_HIP, knees <- *_KNEE, feet <- *_FOOT; collars synthesised (skeleton.h).
// Units and axes: NiTE's real-world coordinates are millimetres, +Y up, +Z away from the sensor;
// the conversion is x, y, z / 1000. Whether +X is the sensor's left, as in Kinect SDK space,
// depends on the depth stream's mirroring (on by default for NiTE's own device, which makes +X
// the sensor's left and LEFT_* the person's left) and is NOT verified here (no sensor): if a rig
// shows left and right swapped, --mirror corrects it.
// Confidence: positionConfidence (NiTE gives 0, 0.5 or 1).
// Orientations: NiTE2's C API gives each joint's orientation as a quaternion (x, y, z, w);
// orientation_from_quaternion turns it into the 3x3 whose columns are the joint's axes. (OpenNI
// 1.x gave a 3x3 `XnMatrix3X3` of 9 floats, stored row by row, whose COLUMNS are the axes — so
// reading its buffer as if it held the rows of our matrix in column-major order, Eigen's default,
// transposes it; orientation_from_row_major reads it right.) An orientation whose confidence is
// 0 is left out.
//
// Thread safety: one source per process (NiTE has process-wide state); use it from one thread.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::avatar {

inline constexpr const char* kNiteMissing = "NiTE2 not installed (it is not in Debian)";

struct OpenNiOptions {
  std::string openni_library = "libOpenNI2.so";  // a name (searched as dlopen does) or a path
  std::string nite_library = "libNiTE2.so";
  int read_timeout_ms = 2000;  // next() fails (kIo) after this long without a frame
};

// NiTE2's joints, in NiteJointType order.
enum class NiteJoint : int {
  kHead,
  kNeck,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftHand,
  kRightHand,
  kTorso,
  kLeftHip,
  kRightHip,
  kLeftKnee,
  kRightKnee,
  kLeftFoot,
  kRightFoot,
};
inline constexpr int kNiteJointCount = 15;
// The NiTE joint that feeds each of our 17 joints (-1: a collar, synthesised).
inline constexpr std::array<int, schema::kSkeletonJointCount> kNiteToSkeleton = {8, 1, 0, -1, 2, 4, 6, -1, 3, 5, 7, 9, 11, 13, 10, 12, 14};
const char* nite_joint_name(int index);  // "TORSO", "LEFT_HAND", ...
JointMap nite_joint_map();

// One NiTE joint as the C API gives it.
struct NiteJointSample {
  Eigen::Vector3f position_mm = Eigen::Vector3f::Zero();
  float position_confidence = 0;
  Eigen::Vector4f orientation_xyzw = Eigen::Vector4f(0, 0, 0, 1);
  float orientation_confidence = 0;
};

// A unit quaternion (x, y, z, w; normalised here) as the rotation whose columns are the axes.
// Identity for a zero or non-finite quaternion.
Eigen::Matrix3f orientation_from_quaternion(const Eigen::Vector4f& xyzw);
// Nine floats stored row by row (OpenNI 1.x XnMatrix3X3: elements[3 * row + col]).
Eigen::Matrix3f orientation_from_row_major(const std::array<float, 9>& elements);

// 15 NiTE joints -> the 17 (mm -> m, collars synthesised, orientations when confident).
schema::SkeletonFrame nite_to_skeleton(const std::array<NiteJointSample, kNiteJointCount>& joints, std::int64_t capture_time_ns);

// Loads both libraries and resolves every entry point, then unloads them. Ok when a live source
// could be opened as far as the libraries go (a sensor may still be missing); otherwise
// kUnsupported with kNiteMissing and the loader's reason.
Status check_nite_available(const OpenNiOptions& options = {});

// Opens the first sensor OpenNI2 finds and starts NiTE's user tracker; next() yields the first
// user whose skeleton is tracked (users are asked for skeleton tracking as they appear), or waits.
// Fails: kUnsupported (libraries missing, as above), kIo (no sensor, NiTE failed to start).
Result<std::unique_ptr<BodySource>> open_openni_source(const OpenNiOptions& options = {});

}  // namespace avateer::avatar
