// OpenNI2 + NiTE2 through dlopen (openni.h). NiTE2 is not in Debian, so nothing here includes
// its headers: the few C types and entry points used are declared below, copied from NiTE 2.2's
// NiteCTypes.h / NiteCAPI.h (plain C structs: their layout is the same in C++), and resolved
// with dlsym() at run time.
#include "avateer/avatar_runtime/openni.h"

#include <dlfcn.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <type_traits>

namespace avateer::avatar {
namespace {

// --- NiTE 2.2 C types (NiteCTypes.h, NiteCEnums.h).
using NiteUserId = short;
struct NitePoint3f {
  float x, y, z;
};
struct NiteQuaternion {
  float x, y, z, w;
};
struct NiteSkeletonJoint {
  int jointType;  // NiteJointType
  NitePoint3f position;
  float positionConfidence;
  NiteQuaternion orientation;
  float orientationConfidence;
};
struct NiteBoundingBox {
  NitePoint3f min, max;
};
struct NitePoseData {
  int type;
  int state;
};
struct NiteSkeleton {
  NiteSkeletonJoint joints[kNiteJointCount];
  int state;  // NiteSkeletonState
};
struct NiteUserData {
  NiteUserId id;
  NiteBoundingBox boundingBox;
  NitePoint3f centerOfMass;
  int state;
  NiteSkeleton skeleton;
  NitePoseData poses[2];
};
struct NiteUserMap {
  NiteUserId* pixels;
  int width, height, stride;
};
struct NitePlane {
  NitePoint3f point, normal;
};
struct NiteUserTrackerFrame {
  int userCount;
  NiteUserData* pUser;
  NiteUserMap userMap;
  void* pDepthFrame;
  unsigned long long timestamp;  // microseconds
  int frameIndex;
  float floorConfidence;
  NitePlane floor;
};
using NiteUserTrackerHandle = void*;
constexpr int kNiteStatusOk = 0;
constexpr int kSkeletonNone = 0;              // NITE_SKELETON_NONE: tracking not requested
constexpr int kSkeletonTracked = 2;           // NITE_SKELETON_TRACKED
constexpr int kOniApiVersion = 2 * 1000 + 2;  // ONI_API_VERSION of OpenNI 2.2

constexpr const char* kNiteNames[kNiteJointCount] = {"HEAD",        "NECK",      "LEFT_SHOULDER", "RIGHT_SHOULDER", "LEFT_ELBOW",
                                                     "RIGHT_ELBOW", "LEFT_HAND", "RIGHT_HAND",    "TORSO",          "LEFT_HIP",
                                                     "RIGHT_HIP",   "LEFT_KNEE", "RIGHT_KNEE",    "LEFT_FOOT",      "RIGHT_FOOT"};

Error missing(const std::string& what) { return Error(ErrorKind::kUnsupported, "openni", "", std::string(kNiteMissing) + ": " + what); }

// Both libraries and the entry points used. Not copyable; unloads what it loaded unless `keep`.
class NiteLibrary {
 public:
  using OniInitialize = int (*)(int);
  using OniShutdown = void (*)();
  using NiteInitialize = int (*)();
  using NiteShutdown = void (*)();
  using NiteInitializeUserTracker = int (*)(NiteUserTrackerHandle*);
  using NiteShutdownUserTracker = int (*)(NiteUserTrackerHandle);
  using NiteStartSkeletonTracking = int (*)(NiteUserTrackerHandle, NiteUserId);
  using NiteReadUserTrackerFrame = int (*)(NiteUserTrackerHandle, NiteUserTrackerFrame**);
  using NiteUserTrackerFrameRelease = int (*)(NiteUserTrackerHandle, NiteUserTrackerFrame*);

  OniInitialize oni_initialize = nullptr;
  OniShutdown oni_shutdown = nullptr;
  NiteInitialize nite_initialize = nullptr;
  NiteShutdown nite_shutdown = nullptr;
  NiteInitializeUserTracker initialize_user_tracker = nullptr;
  NiteShutdownUserTracker shutdown_user_tracker = nullptr;
  NiteStartSkeletonTracking start_skeleton_tracking = nullptr;
  NiteReadUserTrackerFrame read_user_tracker_frame = nullptr;
  NiteUserTrackerFrameRelease release_user_tracker_frame = nullptr;

  static Result<std::unique_ptr<NiteLibrary>> load(const OpenNiOptions& options) {
    auto lib = std::unique_ptr<NiteLibrary>(new NiteLibrary());
    // OpenNI2 first and global, so that NiTE's own dependency on it resolves to this copy.
    lib->oni_ = ::dlopen(options.openni_library.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (!lib->oni_) return missing("cannot load " + options.openni_library + " (" + last_error() + ")");
    lib->nite_ = ::dlopen(options.nite_library.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib->nite_) return missing("cannot load " + options.nite_library + " (" + last_error() + ")");
    Status s = Ok{};
    auto sym = [&](void* handle, const char* name, const std::string& library, auto& out) {
      if (!s) return;
      void* p = ::dlsym(handle, name);
      if (!p) {
        s = missing(library + " has no entry point " + name);
        return;
      }
      out = reinterpret_cast<std::remove_reference_t<decltype(out)>>(p);
    };
    sym(lib->oni_, "oniInitialize", options.openni_library, lib->oni_initialize);
    sym(lib->oni_, "oniShutdown", options.openni_library, lib->oni_shutdown);
    sym(lib->nite_, "niteInitialize", options.nite_library, lib->nite_initialize);
    sym(lib->nite_, "niteShutdown", options.nite_library, lib->nite_shutdown);
    sym(lib->nite_, "niteInitializeUserTracker", options.nite_library, lib->initialize_user_tracker);
    sym(lib->nite_, "niteShutdownUserTracker", options.nite_library, lib->shutdown_user_tracker);
    sym(lib->nite_, "niteStartSkeletonTracking", options.nite_library, lib->start_skeleton_tracking);
    sym(lib->nite_, "niteReadUserTrackerFrame", options.nite_library, lib->read_user_tracker_frame);
    sym(lib->nite_, "niteUserTrackerFrameRelease", options.nite_library, lib->release_user_tracker_frame);
    if (!s) return s.error();
    return lib;
  }

  // After NiTE has run, its threads may outlive a shutdown: then the libraries stay loaded.
  void keep_loaded() { keep_ = true; }

  NiteLibrary(const NiteLibrary&) = delete;
  NiteLibrary& operator=(const NiteLibrary&) = delete;
  ~NiteLibrary() {
    if (keep_) return;
    if (nite_) ::dlclose(nite_);
    if (oni_) ::dlclose(oni_);
  }

 private:
  NiteLibrary() = default;
  static std::string last_error() {
    const char* e = ::dlerror();
    return e ? e : "unknown dlopen error";
  }
  void* oni_ = nullptr;
  void* nite_ = nullptr;
  bool keep_ = false;
};

class OpenNiSource final : public BodySource {
 public:
  OpenNiSource(std::unique_ptr<NiteLibrary> lib, NiteUserTrackerHandle tracker, const OpenNiOptions& options)
      : lib_(std::move(lib)), tracker_(tracker), options_(options) {}
  ~OpenNiSource() override {
    lib_->shutdown_user_tracker(tracker_);
    lib_->nite_shutdown();
    lib_->oni_shutdown();
  }

  Result<std::optional<schema::SkeletonFrame>> next() override {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(options_.read_timeout_ms);
    std::optional<std::int64_t> last_time;
    while (true) {
      NiteUserTrackerFrame* frame = nullptr;
      if (lib_->read_user_tracker_frame(tracker_, &frame) != kNiteStatusOk || !frame) {
        return Error(ErrorKind::kIo, "openni", "niteReadUserTrackerFrame", "the sensor stopped delivering frames");
      }
      const auto us = static_cast<std::int64_t>(frame->timestamp);
      if (!first_us_) first_us_ = us;
      last_time = (us - *first_us_) * 1000;
      std::optional<schema::SkeletonFrame> out;
      for (int u = 0; u < frame->userCount && frame->pUser; ++u) {
        const NiteUserData& user = frame->pUser[u];
        if (user.skeleton.state == kSkeletonNone && !requested_.count(user.id)) {
          lib_->start_skeleton_tracking(tracker_, user.id);
          requested_.insert(user.id);
        }
        if (!out && user.skeleton.state == kSkeletonTracked) {
          std::array<NiteJointSample, kNiteJointCount> joints;
          for (int j = 0; j < kNiteJointCount; ++j) {
            const NiteSkeletonJoint& k = user.skeleton.joints[j];
            joints[j].position_mm = {k.position.x, k.position.y, k.position.z};
            joints[j].position_confidence = k.positionConfidence;
            joints[j].orientation_xyzw = {k.orientation.x, k.orientation.y, k.orientation.z, k.orientation.w};
            joints[j].orientation_confidence = k.orientationConfidence;
          }
          out = nite_to_skeleton(joints, *last_time);
        }
      }
      lib_->release_user_tracker_frame(tracker_, frame);
      if (out) return advance(std::move(*out));
      if (std::chrono::steady_clock::now() >= deadline) {
        schema::SkeletonFrame nobody;  // every confidence 0: no one tracked
        nobody.capture_time_ns = *last_time;
        return advance(std::move(nobody));
      }
    }
  }
  double fps() const override { return 30.0; }
  std::string description() const override { return "OpenNI2/NiTE2 live sensor (" + options_.nite_library + ")"; }
  bool live() const override { return true; }
  JointMap joint_map() const override { return nite_joint_map(); }

 private:
  // Times rise strictly (a repeated sensor time is moved on by 1 ns); sequence counts frames.
  Result<std::optional<schema::SkeletonFrame>> advance(schema::SkeletonFrame f) {
    if (last_ns_ && f.capture_time_ns <= *last_ns_) f.capture_time_ns = *last_ns_ + 1;
    last_ns_ = f.capture_time_ns;
    f.sequence = sequence_++;
    return std::optional<schema::SkeletonFrame>(std::move(f));
  }

  std::unique_ptr<NiteLibrary> lib_;
  NiteUserTrackerHandle tracker_;
  OpenNiOptions options_;
  std::set<NiteUserId> requested_;
  std::optional<std::int64_t> first_us_, last_ns_;
  std::uint64_t sequence_ = 0;
};

}  // namespace

const char* nite_joint_name(int index) { return index >= 0 && index < kNiteJointCount ? kNiteNames[index] : "?"; }

JointMap nite_joint_map() {
  JointMap m;
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    if (kNiteToSkeleton[i] >= 0) m.joints[i] = JointMap::Entry{kNiteNames[kNiteToSkeleton[i]], kNiteToSkeleton[i]};
  }
  return m;
}

Eigen::Matrix3f orientation_from_quaternion(const Eigen::Vector4f& xyzw) {
  const float n = xyzw.norm();
  if (!(n > 1e-6f) || !xyzw.allFinite()) return Eigen::Matrix3f::Identity();
  const Eigen::Quaternionf q(xyzw.w() / n, xyzw.x() / n, xyzw.y() / n, xyzw.z() / n);
  return q.toRotationMatrix();
}

Eigen::Matrix3f orientation_from_row_major(const std::array<float, 9>& e) {
  Eigen::Matrix3f m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = e[3 * r + c];
  }
  return m;
}

schema::SkeletonFrame nite_to_skeleton(const std::array<NiteJointSample, kNiteJointCount>& joints, std::int64_t capture_time_ns) {
  schema::SkeletonFrame f;
  f.capture_time_ns = capture_time_ns;
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    const int k = kNiteToSkeleton[i];
    if (k < 0) continue;
    const NiteJointSample& s = joints[k];
    schema::JointSample& out = f.joints[i];
    out.position = s.position_mm.allFinite() ? Eigen::Vector3f(s.position_mm / 1000.0f) : Eigen::Vector3f::Zero();
    out.confidence = std::isfinite(s.position_confidence) ? std::clamp(s.position_confidence, 0.0f, 1.0f) : 0.0f;
    if (!s.position_mm.allFinite()) out.confidence = 0;
    if (s.orientation_confidence > 0 && s.orientation_xyzw.allFinite() && s.orientation_xyzw.norm() > 1e-6f) {
      out.orientation = orientation_from_quaternion(s.orientation_xyzw);
    }
  }
  return synthesise_collars(f);
}

Status check_nite_available(const OpenNiOptions& options) {
  auto lib = NiteLibrary::load(options);
  if (!lib) return lib.error();
  return Ok{};
}

Result<std::unique_ptr<BodySource>> open_openni_source(const OpenNiOptions& options) {
  if (options.read_timeout_ms < 1) return Error(ErrorKind::kInvalid, "openni", "options.read_timeout_ms", "expected >= 1");
  auto lib = NiteLibrary::load(options);
  if (!lib) return lib.error();
  (*lib)->keep_loaded();
  if ((*lib)->oni_initialize(kOniApiVersion) != 0) return Error(ErrorKind::kIo, "openni", "oniInitialize", "OpenNI2 failed to initialise");
  if ((*lib)->nite_initialize() != kNiteStatusOk) {
    (*lib)->oni_shutdown();
    return Error(ErrorKind::kIo, "openni", "niteInitialize", "NiTE2 failed to initialise (is its NiTE2/ data folder beside the library?)");
  }
  NiteUserTrackerHandle tracker = nullptr;
  if ((*lib)->initialize_user_tracker(&tracker) != kNiteStatusOk || !tracker) {
    (*lib)->nite_shutdown();
    (*lib)->oni_shutdown();
    return Error(ErrorKind::kIo, "openni", "niteInitializeUserTracker", "no depth sensor found, or NiTE could not open it");
  }
  return std::unique_ptr<BodySource>(std::make_unique<OpenNiSource>(std::move(lib).value(), tracker, options));
}

}  // namespace avateer::avatar
