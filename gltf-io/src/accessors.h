// Accessor decoding with every bound checked: the only code that reads buffer bytes. It knows
// nothing of tinygltf; read_gltf.cpp describes each accessor with these plain structs.
// Internal to gltf-io.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::gltf::detail {

// glTF componentType values.
inline constexpr int kByte = 5120;
inline constexpr int kUnsignedByte = 5121;
inline constexpr int kShort = 5122;
inline constexpr int kUnsignedShort = 5123;
inline constexpr int kUnsignedInt = 5125;
inline constexpr int kFloat = 5126;

// Bytes of one component, or 0 for an unknown component type.
std::size_t component_size(int component_type);
// "FLOAT", "UNSIGNED_SHORT", ..., or the number for an unknown one.
std::string component_name(int component_type);

// A buffer view whose bytes are already known to lie inside their buffer.
struct View {
  std::span<const std::uint8_t> bytes;
  std::size_t stride = 0;  // byteStride; 0 = tightly packed
  std::string name;        // "bufferViews[3]", for messages
};

struct SparseDesc {
  std::size_t count = 0;
  int indices_component_type = 0;
  View indices;
  std::size_t indices_offset = 0;
  View values;
  std::size_t values_offset = 0;
};

struct AccessorDesc {
  std::string name;  // "accessors[7]", for messages
  int component_type = 0;
  std::size_t components = 0;  // 1 (SCALAR), 2, 3, 4 (VECn), 4, 9, 16 (MATn)
  std::string type_name;       // "VEC3", ...
  std::size_t count = 0;
  bool normalized = false;
  std::optional<View> view;  // absent: all zeros (then usually sparse)
  std::size_t byte_offset = 0;
  std::optional<SparseDesc> sparse;
};

// How many numbers may still be decoded (ReadOptions::max_decoded_values).
struct Budget {
  std::size_t remaining = 0;
};

// Everything an error needs: the source, the field that uses the accessor (e.g.
// "meshes[0].primitives[0].attributes.POSITION").
struct Use {
  const std::string& source;
  const std::string& field;
};

// Checks the accessor's shape against what its use allows: `components` per element and one of
// `component_types`; `normalized_ok` says whether normalized integers are allowed (they are never
// allowed for FLOAT or UNSIGNED_INT). kInvalid on mismatch.
Status check_format(const AccessorDesc& a, const Use& use, std::size_t components, std::initializer_list<int> component_types, bool normalized_ok);

// Decodes count * components numbers as float (normalized integers by the glTF rule, other
// integers by value), sparse substitution applied. Fails (kInvalid) when an element, the sparse
// indices or values lie outside their view, the stride is smaller than an element, sparse indices
// are not increasing or not below count, or (kTooLarge) the budget is exhausted.
Result<std::vector<float>> decode_floats(const AccessorDesc& a, const Use& use, Budget& budget);

// The same for unsigned integer accessors (indices, joints), as uint32.
Result<std::vector<std::uint32_t>> decode_uints(const AccessorDesc& a, const Use& use, Budget& budget);

// glTF primitive modes 4 (TRIANGLES), 5 (TRIANGLE_STRIP), 6 (TRIANGLE_FAN) → a triangle list
// (glTF 2.0 §3.7.2.1): strip triangle i = (p[i], p[i+1+i%2], p[i+2-i%2]); fan triangle i =
// (p[i+1], p[i+2], p[0]). Fewer than 3 indices give no triangle.
std::vector<std::uint32_t> to_triangle_list(const std::vector<std::uint32_t>& p, int mode);

// double → float without undefined behaviour: out of range becomes ±infinity (validate() then
// refuses it), NaN stays NaN.
float to_float(double v);

}  // namespace avateer::gltf::detail
