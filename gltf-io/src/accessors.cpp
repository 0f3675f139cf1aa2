#include "accessors.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace avateer::gltf::detail {
namespace {

static_assert(std::endian::native == std::endian::little, "glTF buffers are little-endian; add byte swapping");

template <class T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// One component as float: normalized integers by the glTF rule, other integers by value.
float component_float(const std::uint8_t* p, int type, bool normalized) {
  switch (type) {
    case kFloat: return load<float>(p);
    case kUnsignedByte: return normalized ? load<std::uint8_t>(p) / 255.0f : static_cast<float>(load<std::uint8_t>(p));
    case kUnsignedShort: return normalized ? load<std::uint16_t>(p) / 65535.0f : static_cast<float>(load<std::uint16_t>(p));
    case kByte: return normalized ? std::max(load<std::int8_t>(p) / 127.0f, -1.0f) : static_cast<float>(load<std::int8_t>(p));
    case kShort: return normalized ? std::max(load<std::int16_t>(p) / 32767.0f, -1.0f) : static_cast<float>(load<std::int16_t>(p));
    case kUnsignedInt: return static_cast<float>(load<std::uint32_t>(p));
    default: return 0.0f;  // unreachable: decode() refuses unknown types first
  }
}

std::uint32_t component_uint(const std::uint8_t* p, int type) {
  switch (type) {
    case kUnsignedByte: return load<std::uint8_t>(p);
    case kUnsignedShort: return load<std::uint16_t>(p);
    case kUnsignedInt: return load<std::uint32_t>(p);
    default: return 0;  // unreachable: check_format / decode_uints refuse other types
  }
}

Error invalid(const Use& use, const std::string& what) { return Error(ErrorKind::kInvalid, use.source, use.field, what); }

// Checks that `count` elements of `elem` bytes, `stride` apart, starting at `offset`, lie inside
// `view`. All arithmetic is overflow-checked.
Status check_fits(const View& view, std::size_t offset, std::size_t count, std::size_t elem, std::size_t stride, const Use& use,
                  const std::string& what) {
  std::size_t span = 0;
  std::size_t end = 0;
  const bool ok = count == 0 || (!__builtin_mul_overflow(count - 1, stride, &span) && !__builtin_add_overflow(span, elem, &span) &&
                                 !__builtin_add_overflow(offset, span, &end) && end <= view.bytes.size());
  if (ok) return Ok{};
  return invalid(use, what + ": " + std::to_string(count) + " elements of " + std::to_string(elem) + " bytes, stride " + std::to_string(stride) +
                          ", from byte " + std::to_string(offset) + " reach outside " + view.name + " (" + std::to_string(view.bytes.size()) +
                          " bytes)");
}

template <class Out, class Convert>
Result<std::vector<Out>> decode(const AccessorDesc& a, const Use& use, Budget& budget, Convert convert) {
  const std::size_t csize = component_size(a.component_type);
  if (csize == 0) return invalid(use, a.name + " has an unknown componentType " + std::to_string(a.component_type));
  if (a.components == 0) return invalid(use, a.name + " has an unknown type");
  if (a.count == 0) return invalid(use, a.name + " has count 0, expected at least 1");
  std::size_t total = 0;
  if (__builtin_mul_overflow(a.count, a.components, &total) || total > budget.remaining) {
    return Error(ErrorKind::kTooLarge, use.source, use.field,
                 a.name + " holds " + std::to_string(a.count) + " x " + std::to_string(a.components) + " numbers, more than the " +
                     std::to_string(budget.remaining) + " left of ReadOptions::max_decoded_values");
  }
  budget.remaining -= total;
  std::vector<Out> out(total, Out{});
  const std::size_t elem = csize * a.components;

  if (a.view) {
    const View& v = *a.view;
    const std::size_t stride = v.stride ? v.stride : elem;
    if (stride < elem) {
      return invalid(use, v.name + " has byteStride " + std::to_string(stride) + ", smaller than one element of " + a.name + " (" +
                              std::to_string(elem) + " bytes)");
    }
    if (Status s = check_fits(v, a.byte_offset, a.count, elem, stride, use, a.name); !s) return s.error();
    const std::uint8_t* base = v.bytes.data() + a.byte_offset;
    for (std::size_t i = 0; i < a.count; ++i) {
      const std::uint8_t* p = base + i * stride;
      for (std::size_t c = 0; c < a.components; ++c) out[i * a.components + c] = convert(p + c * csize);
    }
  }

  if (a.sparse) {
    const SparseDesc& s = *a.sparse;
    const std::string what = a.name + ".sparse";
    if (s.count == 0 || s.count > a.count) {
      return invalid(use, what + ".count is " + std::to_string(s.count) + ", expected 1 to the accessor count " + std::to_string(a.count));
    }
    const std::size_t isize = component_size(s.indices_component_type);
    if (s.indices_component_type != kUnsignedByte && s.indices_component_type != kUnsignedShort && s.indices_component_type != kUnsignedInt) {
      return invalid(use, what + ".indices.componentType is " + component_name(s.indices_component_type) +
                              ", expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    }
    if (Status st = check_fits(s.indices, s.indices_offset, s.count, isize, isize, use, what + ".indices"); !st) {
      return st.error();
    }
    if (Status st = check_fits(s.values, s.values_offset, s.count, elem, elem, use, what + ".values"); !st) {
      return st.error();
    }
    const std::uint8_t* ip = s.indices.bytes.data() + s.indices_offset;
    const std::uint8_t* vp = s.values.bytes.data() + s.values_offset;
    std::uint64_t previous = 0;
    for (std::size_t k = 0; k < s.count; ++k) {
      const std::uint32_t index = component_uint(ip + k * isize, s.indices_component_type);
      if (k > 0 && index <= previous) {
        return invalid(use, what + ".indices[" + std::to_string(k) + "] is " + std::to_string(index) + ", not greater than the previous " +
                                std::to_string(previous) + " (must increase)");
      }
      if (index >= a.count) {
        return invalid(use, what + ".indices[" + std::to_string(k) + "] is " + std::to_string(index) + ", not below the accessor count " +
                                std::to_string(a.count));
      }
      previous = index;
      for (std::size_t c = 0; c < a.components; ++c) {
        out[index * a.components + c] = convert(vp + k * elem + c * csize);
      }
    }
  }
  return out;
}

}  // namespace

std::size_t component_size(int component_type) {
  switch (component_type) {
    case kByte:
    case kUnsignedByte: return 1;
    case kShort:
    case kUnsignedShort: return 2;
    case kUnsignedInt:
    case kFloat: return 4;
    default: return 0;
  }
}

std::string component_name(int component_type) {
  switch (component_type) {
    case kByte: return "BYTE";
    case kUnsignedByte: return "UNSIGNED_BYTE";
    case kShort: return "SHORT";
    case kUnsignedShort: return "UNSIGNED_SHORT";
    case kUnsignedInt: return "UNSIGNED_INT";
    case kFloat: return "FLOAT";
    default: return std::to_string(component_type);
  }
}

Status check_format(const AccessorDesc& a, const Use& use, std::size_t components, std::initializer_list<int> component_types, bool normalized_ok) {
  bool type_ok = false;
  std::string expected;
  for (int t : component_types) {
    type_ok = type_ok || t == a.component_type;
    expected += (expected.empty() ? "" : " or ") + component_name(t);
  }
  const std::string found = a.type_name + " of " + (a.normalized ? "normalized " : "") + component_name(a.component_type);
  if (a.components != components || !type_ok) {
    return invalid(use, a.name + " is " + found + ", expected " + std::to_string(components) + " components of " + expected);
  }
  if (a.normalized && (!normalized_ok || a.component_type == kFloat || a.component_type == kUnsignedInt)) {
    return invalid(use, a.name + " is " + found + ", which cannot be normalized here");
  }
  return Ok{};
}

Result<std::vector<float>> decode_floats(const AccessorDesc& a, const Use& use, Budget& budget) {
  const int type = a.component_type;
  const bool normalized = a.normalized;
  return decode<float>(a, use, budget, [type, normalized](const std::uint8_t* p) { return component_float(p, type, normalized); });
}

Result<std::vector<std::uint32_t>> decode_uints(const AccessorDesc& a, const Use& use, Budget& budget) {
  if (a.component_type != kUnsignedByte && a.component_type != kUnsignedShort && a.component_type != kUnsignedInt) {
    return invalid(use, a.name + " has componentType " + component_name(a.component_type) + ", expected an unsigned integer");
  }
  const int type = a.component_type;
  return decode<std::uint32_t>(a, use, budget, [type](const std::uint8_t* p) { return component_uint(p, type); });
}

std::vector<std::uint32_t> to_triangle_list(const std::vector<std::uint32_t>& p, int mode) {
  if (mode == 4) return p;
  std::vector<std::uint32_t> out;
  out.reserve(p.size() < 3 ? 0 : 3 * (p.size() - 2));
  for (std::size_t i = 0; i + 2 < p.size(); ++i) {
    if (mode == 5)
      out.insert(out.end(), {p[i], p[i + 1 + i % 2], p[i + 2 - i % 2]});
    else
      out.insert(out.end(), {p[i + 1], p[i + 2], p[0]});
  }
  return out;
}

float to_float(double v) {
  if (std::isnan(v)) return std::numeric_limits<float>::quiet_NaN();
  if (v > std::numeric_limits<float>::max()) return std::numeric_limits<float>::infinity();
  if (v < -std::numeric_limits<float>::max()) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);
}

}  // namespace avateer::gltf::detail
