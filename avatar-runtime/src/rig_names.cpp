// Rule 3 of avatar.h: the 17 joints from the node names of common rigs.
//
// A name is split into lowercase tokens at separators (_ - . : space), at lower-to-upper case
// changes ("UpperArmL" -> upper arm l) and between letters and digits. Side tokens (l, left, r,
// right) give the side; filler tokens (mixamorig, j, bip, c, def, skeleton, joint, ..., numbers)
// are dropped; the rest, joined, is the key ("upperarm"). A node whose tokens include a helper
// word (end, nub, tip, twist, roll, pole, target, ik, ctrl) is never a joint. Keys per joint, in
// priority order:
//   torso: hips, pelvis, torso      neck: neck      head: head
//   collar: shoulder, clavicle, collar      shoulder: upperarm, arm
//   elbow: lowerarm, forearm, elbow         wrist: hand, wrist
//   hip: upperleg, upleg, thigh, hip, leg   knee: lowerleg, shin, calf, knee, leg
//   foot: foot, ankle
// "leg" is the hip unless a more specific key found the hip (then it is the knee: Mixamo's
// LeftUpLeg / LeftLeg); "arm" is the shoulder unless "upperarm" found it. Of several nodes with
// the best key for a joint, the shallowest wins (RobotExpressive's Head over Head_1); a node is
// used for one joint only. Only nodes that are some skin's joints are considered.
#include <algorithm>
#include <cctype>
#include <set>
#include <vector>

#include "avatar_internal.h"

namespace avateer::avatar::detail {
namespace {

enum class Side { kNone, kLeft, kRight, kBoth };

struct NodeKey {
  std::size_t node = 0;
  int depth = 0;
  Side side = Side::kNone;
  std::string key;
};

std::vector<std::string> tokens(const std::string& name) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const auto p = static_cast<unsigned char>(name[i - 1]);
      const bool case_change = std::isupper(c) && std::islower(p);
      const bool digit_change = (std::isdigit(c) != 0) != (std::isdigit(p) != 0);
      if (case_change || digit_change) flush();
    }
    cur += static_cast<char>(std::tolower(c));
  }
  flush();
  return out;
}

bool is_number(const std::string& t) {
  return std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::optional<NodeKey> key_of(const std::string& name) {
  static const std::set<std::string> kFiller = {"mixamorig", "mixamo",   "j",        "bip",   "bip01", "c",    "def", "org", "mch",
                                                "drv",       "armature", "skeleton", "joint", "jnt",   "bone", "b",   "sk"};
  static const std::set<std::string> kHelper = {"end", "nub", "tip", "twist", "roll", "pole", "target", "ik", "ctrl"};
  NodeKey k;
  for (const std::string& t : tokens(name)) {
    if (kHelper.count(t)) return std::nullopt;
    if (t == "l" || t == "left") {
      k.side = k.side == Side::kRight ? Side::kBoth : Side::kLeft;
    } else if (t == "r" || t == "right") {
      k.side = k.side == Side::kLeft ? Side::kBoth : Side::kRight;
    } else if (!kFiller.count(t) && !is_number(t)) {
      k.key += t;
    }
  }
  if (k.side == Side::kBoth || k.key.empty()) return std::nullopt;
  return k;
}

struct Rule {
  Joint joint;
  Side side;
  std::vector<std::string> keys;
};

}  // namespace

JointNodes joints_from_names(const gltf::Document& doc) {
  std::set<std::size_t> skin_joints;
  for (const gltf::Skin& s : doc.skins) skin_joints.insert(s.joints.begin(), s.joints.end());
  std::vector<NodeKey> nodes;
  for (std::size_t n : skin_joints) {
    if (n >= doc.nodes.size()) continue;
    auto k = key_of(doc.nodes[n].name);
    if (!k) continue;
    k->node = n;
    for (auto p = doc.nodes[n].parent; p && k->depth < static_cast<int>(doc.nodes.size()); p = doc.nodes[*p].parent) ++k->depth;
    nodes.push_back(*k);
  }
  JointNodes out{};
  std::set<std::size_t> used;
  // Finds the best node for one rule; returns the priority of the key that matched (or -1).
  auto assign = [&](const Rule& r) -> int {
    for (std::size_t p = 0; p < r.keys.size(); ++p) {
      const NodeKey* best = nullptr;
      for (const NodeKey& k : nodes) {
        if (k.side != r.side || k.key != r.keys[p] || used.count(k.node)) continue;
        if (!best || k.depth < best->depth) best = &k;
      }
      if (best) {
        out[static_cast<std::size_t>(r.joint)] = best->node;
        used.insert(best->node);
        return static_cast<int>(p);
      }
    }
    return -1;
  };
  using J = Joint;
  assign({J::kTorso, Side::kNone, {"hips", "pelvis", "torso"}});
  assign({J::kNeck, Side::kNone, {"neck"}});
  assign({J::kHead, Side::kNone, {"head"}});
  for (Side s : {Side::kLeft, Side::kRight}) {
    const bool left = s == Side::kLeft;
    assign({left ? J::kLeftCollar : J::kRightCollar, s, {"shoulder", "clavicle", "collar"}});
    assign({left ? J::kLeftShoulder : J::kRightShoulder, s, {"upperarm", "arm"}});
    assign({left ? J::kLeftElbow : J::kRightElbow, s, {"lowerarm", "forearm", "elbow"}});
    assign({left ? J::kLeftWrist : J::kRightWrist, s, {"hand", "wrist"}});
    // The hip first without "leg"; then "leg" is the knee when a specific key found the hip.
    const J hip = left ? J::kLeftHip : J::kRightHip;
    const J knee = left ? J::kLeftKnee : J::kRightKnee;
    const int h = assign({hip, s, {"upperleg", "upleg", "thigh", "hip"}});
    assign({knee, s,
            h >= 0 ? std::vector<std::string>{"lowerleg", "shin", "calf", "knee", "leg"}
                   : std::vector<std::string>{"lowerleg", "shin", "calf", "knee"}});
    if (h < 0) assign({hip, s, {"leg"}});
    assign({left ? J::kLeftFoot : J::kRightFoot, s, {"foot", "ankle"}});
  }
  return out;
}

}  // namespace avateer::avatar::detail
