// Bone-map files (docs/avatar/bone-map.md): parsing and validation, and resolving their node names
// in a document (rule 1 of avatar.h).
#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

#include "avatar_internal.h"
#include "avateer/data_schema/files.h"

namespace avateer::avatar {
namespace {

using detail::name_of;
using nlohmann::json;

constexpr std::size_t kMaxBoneMapBytes = std::size_t{1} << 20;
constexpr int kBoneMapVersion = 1;

Error invalid(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, source, field, what);
}

std::optional<int> joint_index(const std::string& name) {
  for (int j = 0; j < kJointCount; ++j) {
    if (name == name_of(j)) return j;
  }
  return std::nullopt;
}

std::string joint_list() {
  std::string s;
  for (int j = 0; j < kJointCount; ++j) s += (j ? ", " : "") + std::string(name_of(j));
  return s;
}

Status read_joints(const json& joints, const std::string& source, BoneMap& map) {
  if (!joints.is_object()) return invalid(source, "joints", "expected an object from joint names to node names");
  std::set<std::string> used;
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    const std::string field = "joints." + it.key();
    const auto j = joint_index(it.key());
    if (!j) return invalid(source, field, "unknown joint; the joints are " + joint_list());
    if (it.value().is_null()) continue;  // explicitly unmapped
    if (!it.value().is_string() || it.value().get_ref<const std::string&>().empty()) {
      return invalid(source, field, "expected a node name (a non-empty string) or null");
    }
    const std::string& node = it.value().get_ref<const std::string&>();
    if (!used.insert(node).second) return invalid(source, field, "node '" + node + "' is already another joint's");
    map.nodes[static_cast<std::size_t>(*j)] = node;
  }
  return Ok{};
}

Status read_expressions(const json& list, const std::string& source, BoneMap& map) {
  if (!list.is_array()) return invalid(source, "expressions", "expected an array of {weight, target, gain}");
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::string field = "expressions[" + std::to_string(k) + "]";
    const json& e = list[k];
    if (!e.is_object()) return invalid(source, field, "expected an object {weight, target, gain}");
    BoneMap::Expression x;
    for (auto it = e.begin(); it != e.end(); ++it) {
      const std::string f = field + "." + it.key();
      if (it.key() == "weight" || it.key() == "target") {
        if (!it.value().is_string() || it.value().get_ref<const std::string&>().empty()) {
          return invalid(source, f, "expected a non-empty string");
        }
        (it.key() == "weight" ? x.weight : x.target) = it.value().get<std::string>();
      } else if (it.key() == "gain") {
        if (!it.value().is_number() || !std::isfinite(it.value().get<double>()) || std::abs(it.value().get<double>()) > 1e6) {
          return invalid(source, f, "expected a finite number (|gain| <= 1e6)");
        }
        x.gain = it.value().get<float>();
      } else {
        return invalid(source, f, "unknown key; expected weight, target, gain");
      }
    }
    if (x.weight.empty()) return invalid(source, field + ".weight", "is missing");
    if (x.target.empty()) return invalid(source, field + ".target", "is missing");
    map.expressions.push_back(std::move(x));
  }
  return Ok{};
}

Result<BoneMap> parse(std::string_view text, const std::string& source) {
  const json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Error(ErrorKind::kParse, source, "", "not JSON text");
  if (!doc.is_object()) return invalid(source, "", "expected a JSON object");
  const auto version = doc.find("version");
  if (version == doc.end()) return invalid(source, "version", "is missing (expected 1)");
  if (!version->is_number_integer() || version->get<std::int64_t>() != kBoneMapVersion) {
    return Error(ErrorKind::kVersion, source, "version", "this reader knows version 1, found " + version->dump());
  }
  BoneMap map;
  bool has_joints = false;
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string& key = it.key();
    if (key == "version") continue;
    if (key == "comment") {
      if (!it.value().is_string()) return invalid(source, key, "expected a string");
    } else if (key == "joints") {
      has_joints = true;
      if (Status s = read_joints(it.value(), source, map); !s) return s.error();
    } else if (key == "chin_offset") {
      const json& c = it.value();
      if (!c.is_array() || c.size() != 3) return invalid(source, key, "expected [x, y, z] (metres)");
      Eigen::Vector3f v;
      for (int k = 0; k < 3; ++k) {
        if (!c[k].is_number() || !std::isfinite(c[k].get<double>()) || std::abs(c[k].get<double>()) > 1e4) {
          return invalid(source, key + "[" + std::to_string(k) + "]", "expected a finite number of metres (|x| <= 1e4)");
        }
        v[k] = c[k].get<float>();
      }
      map.chin_offset = v;
    } else if (key == "expressions") {
      if (Status s = read_expressions(it.value(), source, map); !s) return s.error();
    } else {
      return invalid(source, key, "unknown key; expected version, joints, chin_offset, expressions, comment");
    }
  }
  if (!has_joints) return invalid(source, "joints", "is missing");
  return map;
}

}  // namespace

Result<BoneMap> parse_bone_map(std::string_view json_text, const std::string& source) {
  try {
    return parse(json_text, source);
  } catch (const std::bad_alloc&) {
    return Error(ErrorKind::kTooLarge, source, "", "out of memory while reading");
  } catch (const std::exception& e) {  // nlohmann's type errors would be a bug here; report, never throw
    return Error(ErrorKind::kParse, source, "", std::string("unexpected failure: ") + e.what());
  }
}

Result<BoneMap> read_bone_map(const std::filesystem::path& path) {
  auto text = schema::read_file(path, kMaxBoneMapBytes);
  if (!text) return text.error();
  return parse_bone_map(*text, path.string());
}

namespace detail {

Result<JointNodes> joints_from_bone_map(const BoneMap& map, const gltf::Document& doc, const std::string& map_source,
                                        const std::string& avatar_source) {
  std::set<std::size_t> joints;
  for (const gltf::Skin& s : doc.skins) joints.insert(s.joints.begin(), s.joints.end());
  JointNodes out{};
  for (int j = 0; j < kJointCount; ++j) {
    const auto& name = map.nodes[static_cast<std::size_t>(j)];
    if (!name) continue;
    std::vector<std::size_t> found, found_joints;
    for (std::size_t n = 0; n < doc.nodes.size(); ++n) {
      if (doc.nodes[n].name != *name) continue;
      found.push_back(n);
      if (joints.count(n)) found_joints.push_back(n);
    }
    const std::string field = std::string("joints.") + name_of(j);
    if (found.empty()) return invalid(map_source, field, "no node of " + avatar_source + " is named '" + *name + "'");
    if (found.size() == 1) {
      out[static_cast<std::size_t>(j)] = found[0];
    } else if (found_joints.size() == 1) {
      out[static_cast<std::size_t>(j)] = found_joints[0];
    } else {
      return invalid(
          map_source, field,
          std::to_string(found.size()) + " nodes of " + avatar_source + " are named '" + *name + "', and not exactly one of them is a skin joint");
    }
  }
  for (std::size_t k = 0; k < map.expressions.size(); ++k) {
    bool found = false;
    for (const gltf::Mesh& m : doc.meshes) {
      for (const std::string& t : m.target_names) found = found || t == map.expressions[k].target;
    }
    if (!found) {
      return invalid(map_source, "expressions[" + std::to_string(k) + "].target",
                     "no mesh of " + avatar_source + " has a morph target named '" + map.expressions[k].target + "'");
    }
  }
  return out;
}

}  // namespace detail
}  // namespace avateer::avatar
