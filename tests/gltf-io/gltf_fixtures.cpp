#include "gltf_fixtures.h"

#include <cmath>

#include "avateer/gltf_io/geometry.h"

namespace avateer::gltf::fixtures {

Document skinned_quad() {
  Document d;
  Primitive p;
  p.positions = Eigen::Map<const Vectors3>(kQuadPositions.data(), 4, 3);
  p.normals = Vectors3(4, 3);
  p.normals->rowwise() = Eigen::RowVector3f(0, 0, 1);
  p.uv0 = Vectors2(4, 2);
  *p.uv0 << 0, 1, 1, 1, 1, 0, 0, 0;
  p.joints0 = Joints4(4, 4);
  *p.joints0 << 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0;
  p.weights0 = Vectors4(4, 4);
  *p.weights0 << 1, 0, 0, 0, 1, 0, 0, 0, 0.25f, 0.75f, 0, 0, 0.25f, 0.75f, 0, 0;
  p.indices = kQuadIndices;
  MorphTarget smile;
  smile.position_deltas = Vectors3::Zero(4, 3);
  smile.position_deltas.row(2) << 0, 0, 0.1f;
  smile.position_deltas.row(3) << 0, 0, 0.1f;
  smile.normal_deltas = Vectors3::Zero(4, 3);
  smile.normal_deltas->row(2) << 0, -0.5f, 0;
  MorphTarget blink;
  blink.position_deltas = Vectors3::Zero(4, 3);
  blink.position_deltas.row(3) << 0, -0.2f, 0;
  p.targets = {smile, blink};
  Mesh mesh;
  mesh.name = "quad";
  mesh.primitives = {p};
  mesh.weights = {0.0f, 0.25f};
  mesh.target_names = {"Smile", "Blink"};
  d.meshes = {mesh};

  Node root;
  root.name = "root";
  root.matrix = Eigen::Matrix4f::Identity();
  (*root.matrix)(2, 3) = 0.5f;
  root.children = {1, 3};
  Node hip;
  hip.name = "hip";
  hip.children = {2};
  Node spine;
  spine.name = "spine";
  spine.translation = {0, 0.5f, 0};
  spine.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.5f, Eigen::Vector3f::UnitZ()));
  Node quad;
  quad.name = "quad";
  quad.translation = {3, 0, 0};  // ignored for rendering: the node is skinned
  quad.mesh = 0;
  quad.skin = 0;
  d.nodes = {root, hip, spine, quad};

  Skin skin;
  skin.name = "rig";
  skin.joints = {1, 2};
  skin.skeleton = 1;
  d.skins = {skin};
  d = link_parents(std::move(d));
  const auto world = world_matrices(d).value();
  d.skins[0].inverse_bind_matrices = {world[1].inverse(), world[2].inverse()};

  Animation anim;
  anim.name = "wave";
  AnimationSampler rot;
  rot.times = {0.0f, 0.5f, 1.0f};
  for (float angle : {0.0f, 0.5f, 1.0f}) {
    const Eigen::Quaternionf q(Eigen::AngleAxisf(angle, Eigen::Vector3f::UnitZ()));
    rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
  }
  AnimationSampler weights;
  weights.times = {0.0f, 1.0f};
  weights.values = {0.0f, 0.0f, 1.0f, 0.5f};
  AnimationSampler cubic;
  cubic.interpolation = Interpolation::kCubicSpline;
  cubic.times = {0.0f, 2.0f};
  for (int k = 0; k < 18; ++k) cubic.values.push_back(0.125f * static_cast<float>(k));
  AnimationSampler step;
  step.interpolation = Interpolation::kStep;
  step.times = {0.25f};
  step.values = {1.0f, 2.0f, 1.0f};
  anim.samplers = {rot, weights, cubic, step};
  anim.channels = {
      {0, 2, AnimationPath::kRotation}, {1, 3, AnimationPath::kWeights}, {2, 1, AnimationPath::kTranslation}, {3, 1, AnimationPath::kScale}};
  d.animations = {anim};
  d.scenes = {Scene{"Scene", {0}}};
  d.scene = 0;
  return d;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

nlohmann::json glb_json(const std::string& glb) {
  std::uint32_t length = 0;
  std::memcpy(&length, glb.data() + 12, 4);
  return nlohmann::json::parse(glb.substr(20, length));
}

JsonAsset::JsonAsset() { json = {{"asset", {{"version", "2.0"}}}, {"bufferViews", nlohmann::json::array()}, {"accessors", nlohmann::json::array()}}; }

int JsonAsset::view_bytes(const std::vector<std::uint8_t>& bytes, std::size_t stride) {
  while (bin.size() % 4 != 0) bin.push_back(0);
  nlohmann::json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}};
  if (stride) v["byteStride"] = stride;
  bin.insert(bin.end(), bytes.begin(), bytes.end());
  json["bufferViews"].push_back(v);
  return static_cast<int>(json["bufferViews"].size()) - 1;
}

int JsonAsset::accessor(int view, int component_type, const std::string& type, std::size_t count, std::size_t byte_offset, bool normalized) {
  nlohmann::json a = {{"componentType", component_type}, {"type", type}, {"count", count}};
  if (view >= 0) a["bufferView"] = view;
  if (byte_offset) a["byteOffset"] = byte_offset;
  if (normalized) a["normalized"] = true;
  json["accessors"].push_back(a);
  return static_cast<int>(json["accessors"].size()) - 1;
}

int JsonAsset::floats(const std::vector<float>& values, const std::string& type) {
  const std::size_t components = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : type == "VEC4" ? 4 : 16;
  return accessor(view(values), 5126, type, values.size() / components);
}

int JsonAsset::quad_mesh() {
  const int pos = floats(kQuadPositions, "VEC3");
  json["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", pos}}}}}}}};
  json["nodes"] = {{{"mesh", 0}}};
  json["scenes"] = {{{"nodes", {0}}}};
  json["scene"] = 0;
  return pos;
}

std::string JsonAsset::gltf() const {
  nlohmann::json j = json;
  if (bin.empty()) return j.dump();
  j["buffers"] = {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
  return j.dump();
}

std::string JsonAsset::gltf_with_external(const std::string& uri) const {
  nlohmann::json j = json;
  j["buffers"] = {{{"byteLength", bin.size()}, {"uri", uri}}};
  return j.dump();
}

std::string JsonAsset::glb() const {
  nlohmann::json j = json;
  if (!bin.empty()) j["buffers"] = {{{"byteLength", bin.size()}}};
  std::string text = j.dump();
  while (text.size() % 4 != 0) text += ' ';
  std::vector<std::uint8_t> data = bin;
  while (data.size() % 4 != 0) data.push_back(0);
  auto u32 = [](std::string& out, std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  std::string out = "glTF";
  u32(out, 2);
  u32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + (data.empty() ? 0 : 8 + data.size())));
  u32(out, static_cast<std::uint32_t>(text.size()));
  u32(out, 0x4E4F534A);
  out += text;
  if (!data.empty()) {
    u32(out, static_cast<std::uint32_t>(data.size()));
    u32(out, 0x004E4942);
    out.append(reinterpret_cast<const char*>(data.data()), data.size());
  }
  return out;
}

}  // namespace avateer::gltf::fixtures
