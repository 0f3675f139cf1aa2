// Joint naming: BVH joint names matched to the 17 joints (bvh_skeleton.h), joint maps resolved
// against a BVH file.
#include <algorithm>
#include <cctype>
#include <set>
#include <vector>

#include "avateer/avatar_runtime/bvh_skeleton.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonJoint;

enum class Side { kNone, kLeft, kRight };

struct Rule {
  SkeletonJoint joint;
  Side side;
  std::vector<std::string> bases;  // normalised, in priority order
};

// The order of this table is the order joints choose in (see bvh_skeleton.h): the shoulders
// before the collars, so that "shoulder" is a collar only where an upper-arm joint exists.
const std::vector<Rule>& rules() {
  static const std::vector<Rule> kRules = [] {
    std::vector<Rule> r = {
        {SkeletonJoint::kTorso, Side::kNone, {"hips", "pelvis", "hip"}},
        {SkeletonJoint::kNeck, Side::kNone, {"lowerneck", "neck", "neck1"}},
        {SkeletonJoint::kHead, Side::kNone, {"head"}},
    };
    const std::pair<Side, std::array<SkeletonJoint, 7>> sides[] = {
        {Side::kLeft,
         {SkeletonJoint::kLeftShoulder, SkeletonJoint::kLeftCollar, SkeletonJoint::kLeftElbow, SkeletonJoint::kLeftWrist, SkeletonJoint::kLeftHip,
          SkeletonJoint::kLeftKnee, SkeletonJoint::kLeftFoot}},
        {Side::kRight,
         {SkeletonJoint::kRightShoulder, SkeletonJoint::kRightCollar, SkeletonJoint::kRightElbow, SkeletonJoint::kRightWrist,
          SkeletonJoint::kRightHip, SkeletonJoint::kRightKnee, SkeletonJoint::kRightFoot}},
    };
    const std::vector<std::string> bases[7] = {
        {"upperarm", "arm", "humerus", "shoulder"},
        {"collar", "clavicle", "shoulder"},
        {"elbow", "forearm", "lowerarm", "radius"},
        {"wrist", "hand"},
        {"upleg", "upperleg", "thigh", "femur", "hip"},
        {"knee", "lowerleg", "shin", "calf", "tibia", "leg"},
        {"ankle", "foot"},
    };
    for (const auto& [side, joints] : sides) {
      for (int k = 0; k < 7; ++k) r.push_back({joints[k], side, bases[k]});
    }
    return r;
  }();
  return kRules;
}

// The normalised names a base may take on a side, in priority order.
std::vector<std::string> forms(const std::string& base, Side side) {
  if (side == Side::kNone) return {base};
  const std::string word = side == Side::kLeft ? "left" : "right";
  const std::string letter = side == Side::kLeft ? "l" : "r";
  return {word + base, letter + base, base + letter, base + word};
}

bool is_collar(SkeletonJoint j) { return j == SkeletonJoint::kLeftCollar || j == SkeletonJoint::kRightCollar; }

std::string side_text(Side s) { return s == Side::kLeft ? " with a left side" : s == Side::kRight ? " with a right side" : ""; }

}  // namespace

std::string normalise_joint_name(std::string_view name) {
  const auto colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  std::string out;
  out.reserve(name.size());
  for (char c : name) {
    if (c == ' ' || c == '_' || c == '-' || c == '.' || c == '\t') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

Result<JointMap> match_bvh_joints(const BvhMotion& motion, const std::string& source) {
  // Normalised name -> first joint with it (a rig could repeat a name after normalising).
  std::vector<std::pair<std::string, int>> names;
  for (int j = 0; j < static_cast<int>(motion.joints.size()); ++j) names.emplace_back(normalise_joint_name(motion.joints[j].name), j);
  auto find = [&](const std::string& n) -> std::optional<int> {
    for (const auto& [name, j] : names) {
      if (name == n) return j;
    }
    return std::nullopt;
  };
  JointMap map;
  std::set<int> used;
  for (const Rule& rule : rules()) {
    std::optional<int> hit;
    for (const std::string& base : rule.bases) {
      for (const std::string& form : forms(base, rule.side)) {
        const auto j = find(form);
        if (j && !used.count(*j)) {
          hit = j;
          break;
        }
      }
      if (hit) break;
    }
    if (!hit && rule.joint == SkeletonJoint::kTorso && !motion.joints.empty()) hit = 0;  // the first ROOT
    if (!hit) {
      if (is_collar(rule.joint)) continue;  // synthesised
      std::string tried;
      for (const std::string& b : rule.bases) tried += (tried.empty() ? "" : ", ") + b;
      return Error(ErrorKind::kInvalid, source, std::string("joint \"") + schema::joint_name(rule.joint) + "\"",
                   "no BVH joint matches (tried " + tried + side_text(rule.side) +
                       ", compared in lower case without separators); name it in a joint map (--joint-map)");
    }
    used.insert(*hit);
    map[rule.joint] = JointMap::Entry{motion.joints[*hit].name, *hit};
  }
  return map;
}

Result<JointMap> resolve_joint_map(const JointMap& map, const BvhMotion& motion, const std::string& source) {
  JointMap out;
  const int n = static_cast<int>(motion.joints.size());
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    const auto& e = map.joints[i];
    const std::string key = schema::joint_name(static_cast<SkeletonJoint>(i));
    if (!e) {
      if (!is_collar(static_cast<SkeletonJoint>(i))) return Error(ErrorKind::kInvalid, source, key, "the joint map names no BVH joint for it");
      continue;
    }
    if (!e->name.empty()) {
      const auto j = motion.find_joint(e->name);
      if (!j) {
        std::string similar;
        for (const BvhJoint& b : motion.joints) {
          if (normalise_joint_name(b.name) == normalise_joint_name(e->name)) similar = " (did you mean \"" + b.name + "\"?)";
        }
        return Error(ErrorKind::kInvalid, source, key, "no BVH joint \"" + e->name + "\" in the file" + similar);
      }
      out.joints[i] = JointMap::Entry{e->name, *j};
    } else {
      if (e->index < 0 || e->index >= n) {
        return Error(ErrorKind::kInvalid, source, key,
                     "joint index " + std::to_string(e->index) + " out of range (the file has " + std::to_string(n) + " joints)");
      }
      out.joints[i] = JointMap::Entry{motion.joints[e->index].name, e->index};
    }
  }
  return out;
}

}  // namespace avateer::avatar
