// avateer/gltf_io/io.h — reading glTF 2.0 (.glb and .gltf) into a Document, writing GLB.
//
// Reading accepts:
// - GLB (binary glTF, version 2) and .gltf JSON, told apart by content (the "glTF" magic), not
//   by the file name;
// - buffers embedded as base64 data URIs, the GLB BIN chunk, or (from a file only) external files
//   inside the .gltf's folder or below it; absolute paths, "..", and any external file when
//   reading from memory are refused;
// - sparse accessors (with or without a bufferView), interleaved buffer views (byteStride);
// - 8-, 16- and 32-bit unsigned indices, read as 0-based uint32; a primitive without indices gets
//   0, 1, ..., N-1; TRIANGLE_STRIP and TRIANGLE_FAN become triangle lists;
// - normalized integer TEXCOORD_0 / WEIGHTS_0 / animation outputs, converted to float by the glTF
//   rule (c / 255, c / 65535, max(c / 127, -1), max(c / 32767, -1)); integer POSITION, NORMAL and
//   morph deltas as KHR_mesh_quantization allows (normalized by the same rule, or by value);
//   required extensions that would change geometry (Draco, meshopt, ...) are refused;
// - unsigned byte or unsigned short JOINTS_0;
// - each material's name and base colour factor, each primitive's material index, and the root
//   `extensions` object as JSON text (document.h; e.g. VRM's "VRM" and "VRMC_vrm").
// Images are never decoded (the image loader is a no-op), so no image decoder ever sees
// untrusted bytes. (tinygltf still reads an external image file that lies inside the folder, and
// the bytes are dropped; a missing image is not an error.)
//
// Every accessor is checked by this module before it is read (tinygltf does not check them): its
// buffer view must lie inside its buffer, its elements inside its view, its type and component
// type must suit its use, sparse indices must be increasing and below the count; then the whole
// Document goes through validate() (document.h). Errors name the source and the field path, e.g.
//   "face.glb: meshes[0].primitives[0].targets[2].POSITION: accessors[9] has count 4, expected
//    the primitive's vertex count 6".
//
//   Result<Document> doc = read_gltf("avatars/RobotExpressive.glb");
//   if (!doc) return doc.error();
//   Status s = write_glb("copy.glb", *doc);          // atomic: a crash never leaves half a file
//
// Round trip: for any Document d that validate() accepts, parse_gltf(encode_glb(d)) == d.
//
// Thread safety: free functions without shared state; concurrent calls are safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "avateer/data_schema/result.h"
#include "avateer/gltf_io/document.h"

namespace avateer::gltf {

// Limits on untrusted input. Zeroes are not "unlimited": every field is a limit.
struct ReadOptions {
  // Largest input (GLB, .gltf, or one external buffer file). Checked before reading; at most 2 GiB
  // - 1 whatever is set here (tinygltf takes 32-bit sizes).
  std::size_t max_input_bytes = std::size_t{512} << 20;
  // Most numbers decoded from accessors over the whole document (each float or index counts
  // one). Bounds memory for hostile files whose accessors have no buffer view, or reuse one view
  // many times. The default (2^28) is about 1 GiB of floats.
  std::size_t max_decoded_values = std::size_t{1} << 28;
  // Deepest JSON nesting accepted (glTF itself needs under 10; extras may nest more).
  int max_json_depth = 64;
};

// Parses a GLB or glTF JSON held in memory. `source` names it in errors (e.g. a path, or
// "<upload>"). External buffer files are refused (kUnsupported): only data URIs and the GLB BIN
// chunk can hold buffers here.
// Fails with kTooLarge (over a limit), kParse (truncated or malformed GLB, bad magic, not JSON,
// or tinygltf refusing the JSON), kVersion (GLB version other than 2), kInvalid (an accessor,
// index, count or value that is wrong; the field path says which), kUnsupported (points or lines,
// quantized matrices, an external file from memory).
Result<Document> parse_gltf(std::span<const std::uint8_t> bytes, const std::string& source, const ReadOptions& options = {});
Result<Document> parse_gltf(std::string_view bytes, const std::string& source, const ReadOptions& options = {});

// Reads a .glb or .gltf file; external buffers are looked up beside it (see above). Fails as
// parse_gltf does, plus kIo when a file cannot be read. Errors name `path`.
Result<Document> read_gltf(const std::filesystem::path& path, const ReadOptions& options = {});

// Encodes doc as GLB 2.0 bytes: one buffer in the BIN chunk, every view 4-byte aligned;
// positions, normals, UVs, weights, morph deltas, inverse bind matrices and keyframes as float
// (POSITION, morph POSITION and keyframe times with min/max); joints as unsigned short; indices
// as unsigned short when N <= 65535, else unsigned int; mesh.extras.targetNames when the mesh has
// target names; asset.generator "avateer gltf-io". Fails (kInvalid) when validate() refuses doc,
// or (kTooLarge) when the result would exceed what the reader accepts (2 GiB - 1).
Result<std::string> encode_glb(const Document& doc);

// encode_glb, then avateer::schema::write_file_atomic. Fails as encode_glb does, or with kIo.
Status write_glb(const std::filesystem::path& path, const Document& doc);

}  // namespace avateer::gltf
