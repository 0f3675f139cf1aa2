// libFuzzer target "obj": the OBJ reader (obj_io.h) on untrusted bytes, then the writer on
// whatever it accepted. A mesh the reader accepts must format, and read back identical (exact
// doubles, same triangles and texture / normal indices); anything else is a bug, reported by abort().
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/blendshapes/obj_io.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  avateer::face::ObjReadOptions options;
  options.max_bytes = std::size_t{1} << 20;
  options.max_vertices = 1 << 16;  // keeps each run small and fast
  options.max_uvs = 1 << 16;
  options.max_normals = 1 << 16;
  options.max_triangles = 1 << 18;
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  auto mesh = avateer::face::parse_obj(text, "fuzz", options);
  if (!mesh) return mesh.error();
  auto written = avateer::face::format_obj(*mesh);
  if (!written) std::abort();  // the reader accepted it, so the writer must too
  auto back = avateer::face::parse_obj(*written, "fuzz-again");
  if (!back || !(*back == *mesh)) std::abort();
  return avateer::Ok{};
}
