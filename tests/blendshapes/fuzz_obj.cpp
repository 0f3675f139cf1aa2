// libFuzzer target "obj": the OBJ reader (obj_io.h) on untrusted bytes, then the writer on
// whatever it accepted. A mesh the reader accepts must format, and read back identical (exact
// doubles, same triangles and texture / normal indices); anything else is a bug, reported by abort().
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/blendshapes/obj_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  avateer::face::ObjReadOptions options;
  options.max_bytes = std::size_t{1} << 20;
  options.max_vertices = 1 << 16;  // keeps each run small and fast
  options.max_uvs = 1 << 16;
  options.max_normals = 1 << 16;
  options.max_triangles = 1 << 18;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto mesh = avateer::face::parse_obj(text, "fuzz", options);
  if (!mesh) return 0;
  auto written = avateer::face::format_obj(*mesh);
  if (!written) std::abort();  // the reader accepted it, so the writer must too
  auto back = avateer::face::parse_obj(*written, "fuzz-again");
  if (!back || !(*back == *mesh)) std::abort();
  return 0;
}
