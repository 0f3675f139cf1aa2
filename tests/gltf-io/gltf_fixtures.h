// Documents and hand-written glTF assets for the gltf-io tests and the fuzzer's seed corpus.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "avateer/gltf_io/document.h"

namespace avateer::gltf::fixtures {

// A unit quad (4 vertices, 2 triangles) with normals, UVs, JOINTS_0/WEIGHTS_0, two named morph
// targets ("Smile" with normal deltas, "Blink" without), a two-joint skin (hip → spine) whose
// inverse bind matrices are the inverses of the joints' world matrices, a root node with a
// matrix, one animation (LINEAR rotation, LINEAR weights, CUBICSPLINE translation, STEP scale),
// and one scene. Parents are linked; validate() accepts it.
Document skinned_quad();

// The quad's triangles, for tests that hand-write them in other encodings.
inline const std::vector<std::uint32_t> kQuadIndices = {0, 1, 2, 0, 2, 3};
inline const std::vector<float> kQuadPositions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

std::string base64(const std::vector<std::uint8_t>& bytes);

// The JSON chunk of a GLB, parsed.
nlohmann::json glb_json(const std::string& glb);

// A glTF asset written by hand: JSON plus one binary buffer, to be emitted as .gltf (buffer as a
// base64 data URI, or an external file name) or as GLB.
class JsonAsset {
 public:
  JsonAsset();

  // Appends raw bytes as a buffer view aligned to 4 bytes; returns the view index.
  int view_bytes(const std::vector<std::uint8_t>& bytes, std::size_t stride = 0);
  template <class T>
  int view(const std::vector<T>& values, std::size_t stride = 0) {
    std::vector<std::uint8_t> bytes(values.size() * sizeof(T));
    if (!bytes.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
    return view_bytes(bytes, stride);
  }
  // Adds an accessor; view < 0 leaves out "bufferView". Returns the accessor index.
  int accessor(int view, int component_type, const std::string& type, std::size_t count, std::size_t byte_offset = 0, bool normalized = false);
  // A float accessor over its own new view.
  int floats(const std::vector<float>& values, const std::string& type);

  // Adds meshes[0] = one primitive over the quad's positions with the given extra JSON, and
  // nodes[0] = {mesh 0}, scenes[0] = {nodes [0]}. Returns the POSITION accessor.
  int quad_mesh();

  std::string gltf() const;                                      // buffer as a data URI
  std::string gltf_with_external(const std::string& uri) const;  // buffer named by uri
  std::string glb() const;

  nlohmann::json json;
  std::vector<std::uint8_t> bin;
};

}  // namespace avateer::gltf::fixtures
