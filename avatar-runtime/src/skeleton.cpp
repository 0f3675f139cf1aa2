// The 17-joint skeleton's helpers (skeleton.h): mirror, collars, checks, joint maps.
#include "avateer/avatar_runtime/skeleton.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "avateer/data_schema/files.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonFrame;
using schema::SkeletonJoint;
constexpr int kCount = schema::kSkeletonJointCount;

constexpr int kMirror[kCount] = {0, 1, 2, 7, 8, 9, 10, 3, 4, 5, 6, 14, 15, 16, 11, 12, 13};

std::string joint_list() {
  std::string s;
  for (int i = 0; i < kCount; ++i) s += (i ? ", " : "") + std::string(schema::joint_name(static_cast<SkeletonJoint>(i)));
  return s;
}

bool is_collar(SkeletonJoint j) { return j == SkeletonJoint::kLeftCollar || j == SkeletonJoint::kRightCollar; }

}  // namespace

SkeletonJoint mirror_joint(SkeletonJoint j) { return static_cast<SkeletonJoint>(kMirror[static_cast<int>(j)]); }

std::optional<SkeletonJoint> joint_from_name(std::string_view name) {
  for (int i = 0; i < kCount; ++i) {
    if (name == schema::joint_name(static_cast<SkeletonJoint>(i))) return static_cast<SkeletonJoint>(i);
  }
  return std::nullopt;
}

SkeletonFrame synthesise_collars(const SkeletonFrame& frame) {
  SkeletonFrame out = frame;
  const schema::JointSample& neck = frame.joints[static_cast<int>(SkeletonJoint::kNeck)];
  const std::pair<SkeletonJoint, SkeletonJoint> sides[] = {{SkeletonJoint::kLeftCollar, SkeletonJoint::kLeftShoulder},
                                                           {SkeletonJoint::kRightCollar, SkeletonJoint::kRightShoulder}};
  for (const auto& [collar, shoulder] : sides) {
    const schema::JointSample& s = frame.joints[static_cast<int>(shoulder)];
    schema::JointSample& c = out.joints[static_cast<int>(collar)];
    const Eigen::Vector3d n = neck.position.cast<double>();
    c.position = (n + kCollarFraction * (s.position.cast<double>() - n)).cast<float>();
    c.orientation.reset();
    c.confidence = std::min(neck.confidence, s.confidence);
  }
  return out;
}

SkeletonFrame mirror_skeleton(const SkeletonFrame& frame) {
  SkeletonFrame out = frame;
  const Eigen::Matrix3f s = Eigen::Vector3f(-1, 1, 1).asDiagonal();
  for (int i = 0; i < kCount; ++i) {
    schema::JointSample j = frame.joints[i];
    j.position.x() = -j.position.x();
    if (j.orientation) j.orientation = (s * *j.orientation * s).eval();  // exact: only signs change
    out.joints[kMirror[i]] = j;
  }
  return out;
}

bool is_finite(const SkeletonFrame& frame) {
  for (const schema::JointSample& j : frame.joints) {
    if (!j.position.allFinite() || !std::isfinite(j.confidence) || j.confidence < 0 || j.confidence > 1) return false;
    if (j.orientation && !j.orientation->allFinite()) return false;
  }
  return true;
}

Status check_skeleton(const SkeletonFrame& frame, const std::string& source) {
  for (int i = 0; i < kCount; ++i) {
    const schema::JointSample& j = frame.joints[i];
    const std::string field = "joints[" + std::to_string(i) + "] (" + schema::joint_name(static_cast<SkeletonJoint>(i)) + ")";
    if (!j.position.allFinite()) return Error(ErrorKind::kInvalid, source, field + ".position", "not finite");
    if (j.position.cwiseAbs().maxCoeff() > 1e4f) return Error(ErrorKind::kInvalid, source, field + ".position", "beyond 10 km");
    if (!std::isfinite(j.confidence) || j.confidence < 0 || j.confidence > 1) {
      return Error(ErrorKind::kInvalid, source, field + ".confidence", "expected 0..1, found " + std::to_string(j.confidence));
    }
    if (j.orientation) {
      if (!j.orientation->allFinite()) return Error(ErrorKind::kInvalid, source, field + ".orientation", "not finite");
      const float off = (j.orientation->transpose() * *j.orientation - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff();
      if (off > 1e-2f || j.orientation->determinant() < 0) {
        return Error(ErrorKind::kInvalid, source, field + ".orientation", "not a rotation (columns not orthonormal within 1e-2, or det < 0)");
      }
    }
  }
  return Ok{};
}

std::string describe(const JointMap& map) {
  std::ostringstream s;
  for (int i = 0; i < kCount; ++i) {
    s << schema::joint_name(static_cast<SkeletonJoint>(i)) << " <- ";
    if (const auto& e = map.joints[i]) {
      s << e->name;
      if (e->index >= 0) s << " [" << e->index << "]";
    } else {
      s << "(synthesised)";
    }
    s << "\n";
  }
  return s.str();
}

Result<JointMap> parse_joint_map(std::string_view text, const std::string& source) {
  if (text.size() > kMaxJointMapBytes) {
    return Error(ErrorKind::kTooLarge, source, "",
                 "a joint map is at most " + std::to_string(kMaxJointMapBytes) + " bytes, found " + std::to_string(text.size()));
  }
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    return Error(ErrorKind::kParse, source, "", std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object())
    return Error(ErrorKind::kInvalid, source, "", std::string("expected a JSON object {\"torso\": \"Hips\", ...}, found ") + doc.type_name());
  JointMap map;
  std::array<bool, kCount> seen{};
  for (const auto& [key, value] : doc.items()) {
    const auto joint = joint_from_name(key);
    if (!joint) return Error(ErrorKind::kInvalid, source, key, "not a joint (expected one of " + joint_list() + ")");
    const int i = static_cast<int>(*joint);
    seen[i] = true;
    if (value.is_string()) {
      const std::string name = value.get<std::string>();
      if (name.empty()) return Error(ErrorKind::kInvalid, source, key, "an empty joint name");
      map.joints[i] = JointMap::Entry{name, -1};
    } else if (value.is_number_integer() || value.is_number_unsigned()) {
      const auto index = value.get<long long>();
      if (index < 0 || index > 1'000'000) return Error(ErrorKind::kInvalid, source, key, "expected an index 0..1000000, found " + value.dump());
      map.joints[i] = JointMap::Entry{"", static_cast<int>(index)};
    } else if (value.is_null() && is_collar(*joint)) {
      map.joints[i].reset();
    } else {
      return Error(ErrorKind::kInvalid, source, key,
                   "expected a joint name (a string) or an index" + std::string(is_collar(*joint) ? " or null" : "") + ", found " + value.dump());
    }
  }
  for (int i = 0; i < kCount; ++i) {
    if (!seen[i] && !is_collar(static_cast<SkeletonJoint>(i))) {
      return Error(ErrorKind::kInvalid, source, schema::joint_name(static_cast<SkeletonJoint>(i)), "missing (only the collars may be left out)");
    }
  }
  return map;
}

Result<JointMap> read_joint_map(const std::filesystem::path& path) {
  auto text = schema::read_file(path, kMaxJointMapBytes);
  if (!text) return text.error();
  return parse_joint_map(*text, path.string());
}

}  // namespace avateer::avatar
