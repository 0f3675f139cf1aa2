// Rule 2 of avatar.h: the VRM humanoid's bones as the 17 joints.
//   VRM 0.x: extensions.VRM.humanoid.humanBones = [{"bone": "hips", "node": 3}, ...]
//   VRM 1.0: extensions.VRMC_vrm.humanoid.humanBones = {"hips": {"node": 3}, ...}
// The extension text comes from gltf-io (Document::extensions, JSON in tinygltf's normal form).
#include <nlohmann/json.hpp>

#include "avatar_internal.h"

namespace avateer::avatar::detail {
namespace {

using nlohmann::json;

std::optional<Joint> joint_of_bone(const std::string& bone) {
  static const std::pair<const char*, Joint> kBones[] = {{"hips", Joint::kTorso},
                                                         {"neck", Joint::kNeck},
                                                         {"head", Joint::kHead},
                                                         {"leftShoulder", Joint::kLeftCollar},
                                                         {"leftUpperArm", Joint::kLeftShoulder},
                                                         {"leftLowerArm", Joint::kLeftElbow},
                                                         {"leftHand", Joint::kLeftWrist},
                                                         {"rightShoulder", Joint::kRightCollar},
                                                         {"rightUpperArm", Joint::kRightShoulder},
                                                         {"rightLowerArm", Joint::kRightElbow},
                                                         {"rightHand", Joint::kRightWrist},
                                                         {"leftUpperLeg", Joint::kLeftHip},
                                                         {"leftLowerLeg", Joint::kLeftKnee},
                                                         {"leftFoot", Joint::kLeftFoot},
                                                         {"rightUpperLeg", Joint::kRightHip},
                                                         {"rightLowerLeg", Joint::kRightKnee},
                                                         {"rightFoot", Joint::kRightFoot}};
  for (const auto& [name, joint] : kBones) {
    if (bone == name) return joint;
  }
  return std::nullopt;
}

Error invalid(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, source, field, what);
}

// Sets out[joint of bone] = node after checking it; bones the 17 joints do not use are skipped.
Status put(JointNodes& out, const std::string& bone, const json& node, const gltf::Document& doc, const std::string& source,
           const std::string& field) {
  const auto joint = joint_of_bone(bone);
  if (!joint) return Ok{};
  if (!node.is_number_integer() || node.get<std::int64_t>() < 0 || static_cast<std::uint64_t>(node.get<std::int64_t>()) >= doc.nodes.size()) {
    return invalid(source, field, "expected a node index below " + std::to_string(doc.nodes.size()) + ", found " + node.dump());
  }
  const auto n = static_cast<std::size_t>(node.get<std::int64_t>());
  for (int j = 0; j < kJointCount; ++j) {
    if (out[static_cast<std::size_t>(j)] == n && j != static_cast<int>(*joint)) {
      return invalid(source, field, "nodes[" + std::to_string(n) + "] is already the " + name_of(j));
    }
  }
  out[static_cast<std::size_t>(*joint)] = n;
  return Ok{};
}

Result<JointNodes> vrm0(const json& vrm, const gltf::Document& doc, const std::string& source) {
  const std::string base = "extensions.VRM.humanoid.humanBones";
  if (!vrm.contains("humanoid") || !vrm["humanoid"].is_object() || !vrm["humanoid"].contains("humanBones")) {
    return invalid(source, base, "is missing");
  }
  const json& bones = vrm["humanoid"]["humanBones"];
  if (!bones.is_array()) return invalid(source, base, "expected an array of {bone, node}");
  JointNodes out{};
  for (std::size_t k = 0; k < bones.size(); ++k) {
    const std::string field = base + "[" + std::to_string(k) + "]";
    const json& b = bones[k];
    if (!b.is_object() || !b.contains("bone") || !b["bone"].is_string()) return invalid(source, field + ".bone", "expected a bone name");
    if (!b.contains("node")) return invalid(source, field + ".node", "is missing");
    if (Status s = put(out, b["bone"].get<std::string>(), b["node"], doc, source, field + ".node"); !s) return s.error();
  }
  return out;
}

Result<JointNodes> vrm1(const json& vrm, const gltf::Document& doc, const std::string& source) {
  const std::string base = "extensions.VRMC_vrm.humanoid.humanBones";
  if (!vrm.contains("humanoid") || !vrm["humanoid"].is_object() || !vrm["humanoid"].contains("humanBones")) {
    return invalid(source, base, "is missing");
  }
  const json& bones = vrm["humanoid"]["humanBones"];
  if (!bones.is_object()) return invalid(source, base, "expected an object from bone names to {node}");
  JointNodes out{};
  for (auto it = bones.begin(); it != bones.end(); ++it) {
    const std::string field = base + "." + it.key() + ".node";
    if (!it.value().is_object() || !it.value().contains("node")) return invalid(source, field, "is missing");
    if (Status s = put(out, it.key(), it.value()["node"], doc, source, field); !s) return s.error();
  }
  return out;
}

}  // namespace

VrmVersion vrm_version(const gltf::Document& doc) {
  if (doc.extensions.count("VRMC_vrm")) return VrmVersion::k1;
  if (doc.extensions.count("VRM")) return VrmVersion::k0;
  return VrmVersion::kNone;
}

Result<JointNodes> joints_from_vrm(const gltf::Document& doc, const std::string& source) {
  const VrmVersion v = vrm_version(doc);
  const char* name = v == VrmVersion::k1 ? "VRMC_vrm" : "VRM";
  const auto it = doc.extensions.find(name);
  if (it == doc.extensions.end()) return invalid(source, "extensions", "has no VRM humanoid");
  try {
    const json vrm = json::parse(it->second, nullptr, /*allow_exceptions=*/false);
    if (!vrm.is_object()) return invalid(source, std::string("extensions.") + name, "expected a JSON object");
    return v == VrmVersion::k1 ? vrm1(vrm, doc, source) : vrm0(vrm, doc, source);
  } catch (const std::exception& e) {
    return Error(ErrorKind::kParse, source, std::string("extensions.") + name, std::string("unexpected failure: ") + e.what());
  }
}

}  // namespace avateer::avatar::detail
