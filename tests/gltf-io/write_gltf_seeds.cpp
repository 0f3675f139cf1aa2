// Writes the seed corpus of the "gltf" fuzzer from this module's own writer and hand-written
// fixtures (nothing from ../shared/data). Run by hand after the format code changes:
//   cmake --build build --target gltf_io_write_seeds && build/bin/gltf_io_write_seeds fuzz/corpus/gltf
#include <cstdio>
#include <filesystem>
#include <string>

#include "avateer/data_schema/files.h"
#include "avateer/gltf_io/io.h"
#include "gltf_fixtures.h"

namespace fs = std::filesystem;
using namespace avateer::gltf;

namespace {

int failures = 0;

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  if (!avateer::schema::write_file_atomic(dir / name, bytes)) {
    std::fprintf(stderr, "cannot write %s\n", (dir / name).c_str());
    ++failures;
  }
}

fixtures::JsonAsset quad_with_indices(int component_type, const std::vector<std::uint8_t>& index_bytes) {
  fixtures::JsonAsset a;
  a.quad_mesh();
  a.json["meshes"][0]["primitives"][0]["indices"] = a.accessor(a.view_bytes(index_bytes), component_type, "SCALAR", 6);
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: gltf_io_write_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path dir(argv[1]);
  fs::create_directories(dir);

  const Document quad = fixtures::skinned_quad();
  const std::string glb = encode_glb(quad).value();
  put(dir, "skinned_quad.glb", glb);
  Document still = quad;
  still.animations.clear();
  still.meshes[0].primitives[0].uv0.reset();
  put(dir, "skinned_quad_no_animation.glb", encode_glb(still).value());
  put(dir, "truncated.glb", glb.substr(0, glb.size() / 2));

  // Hand-written .gltf JSON with base64 buffers: 8-bit indices, a sparse morph target, a strip.
  put(dir, "indices8.gltf", quad_with_indices(5121, {0, 1, 2, 0, 2, 3}).gltf());
  put(dir, "indices16.glb", quad_with_indices(5123, {0, 0, 1, 0, 2, 0, 0, 0, 2, 0, 3, 0}).glb());
  fixtures::JsonAsset sparse = quad_with_indices(5121, {0, 1, 2, 0, 2, 3});
  const int target = sparse.accessor(-1, 5126, "VEC3", 4);
  sparse.json["accessors"][target]["sparse"] = {{"count", 2},
                                                {"indices", {{"bufferView", sparse.view(std::vector<std::uint8_t>{1, 3})}, {"componentType", 5121}}},
                                                {"values", {{"bufferView", sparse.view(std::vector<float>{0, 0, 1, 0, 0, 2})}}}};
  sparse.json["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", target}}};
  sparse.json["meshes"][0]["extras"] = {{"targetNames", {"Open"}}};
  put(dir, "sparse_target.gltf", sparse.gltf());
  fixtures::JsonAsset strip = quad_with_indices(5121, {0, 1, 3, 2, 0, 0});
  strip.json["meshes"][0]["primitives"][0]["mode"] = 5;
  strip.json["accessors"][1]["count"] = 4;
  put(dir, "strip.gltf", strip.gltf());

  std::printf("wrote the gltf seed corpus to %s (%d failures)\n", dir.c_str(), failures);
  return failures == 0 ? 0 : 1;
}
