// avateer/blendshapes/obj_io.h — Wavefront OBJ face meshes: reading, writing, and a template made
// of one neutral OBJ plus one OBJ per blendshape.
//
// An ObjMesh is the geometry of one OBJ file as plain values. What the reader accepts:
// - `v x y z [w]` and `v x y z r g b [a]` (a w or vertex colours after xyz are read and dropped);
// - `vt u [v [w]]` (v defaults to 0; w is dropped), `vn x y z`;
// - `f` with corners in any one of the forms  v,  v/vt,  v//vn,  v/vt/vn  (the same form for every
//   corner of a face, and for every face of the file: texture and normal indices are either on all
//   faces or on none). Polygons with k > 3 corners are triangulated as FANS around their first
//   corner: (c0, c1, c2), (c0, c2, c3), ..., (c0, c[k-2], c[k-1]) — right for the convex quads
//   and pentagons that face meshes use, not for concave polygons;
// - indices 1-based on disk (0-based in memory) or negative, relative to the elements defined so
//   far (-1 is the last `v` above the face). Positive indices may refer to elements defined later
//   in the file;
// - `#` comments (whole lines or the end of a line), blank lines, LF or CRLF line endings, spaces
//   and tabs between fields;
// - `o`, `g`, `s`, `usemtl`, `mtllib` are read and ignored. Other OBJ statements (`l`, `p`, `vp`,
//   curves, surfaces) are refused (kUnsupported); anything else is refused as garbage (kParse).
//   Line continuations (a trailing backslash) are not supported.
//
// VERTEX ORDER IS KEPT EXACTLY: the i-th `v` line of the file is row i of `positions`, and
// triangles index it as written. Texture indices may differ from vertex indices (MediaPipe's
// canonical face numbers its 468 `vt` in another order than its `v`); they are kept, corner for
// corner, in `uv_triangles`. OBJ texture coordinates are v UP, as the FaceTemplate's are: nothing
// is flipped.
//
// Failures name the file, the 1-based line and the field, e.g.
//   "face.obj: line 12: f[2].vt: index 0 is invalid (OBJ indices start at 1, or count back from -1)"
// kParse: a malformed line (too few or non-numeric fields, a truncated face, a mixed corner form);
// kInvalid: NaN or infinity, an index 0 or out of range, faces disagreeing on texture or normal
// indices, a file without vertices; kTooLarge: over a limit of ObjReadOptions (checked before any
// allocation); kUnsupported: see above; kIo: the file cannot be read.
//
// Round trip: for every ObjMesh m that parse_obj returns, parse_obj(format_obj(m)) == m exactly
// (the writer prints each double as the shortest decimal that reads back to the same double).
//
//   Result<ObjMesh> m = read_obj("canonical_face_model.obj");
//   if (!m) return m.error();
//   Status s = write_obj("copy.obj", *m);
//
//   // A template from a neutral mesh and its blendshapes, all in the same vertex order:
//   Result<FaceTemplate> t = load_obj_template("neutral.obj", {{"AU26", "jaw_open.obj"}});
//
// Thread safety: values and free functions without shared state.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/template_manifest.h"

namespace avateer::face {

// Limits on untrusted input, each checked before anything is allocated for it.
struct ObjReadOptions {
  std::size_t max_bytes = std::size_t{256} << 20;        // the whole file
  int max_vertices = schema::kMaxTemplateVertices;       // `v` lines (a template's limit)
  int max_uvs = 4 * schema::kMaxTemplateVertices;        // `vt` lines
  int max_normals = 4 * schema::kMaxTemplateVertices;    // `vn` lines
  int max_triangles = 8 * schema::kMaxTemplateVertices;  // after fan triangulation
};

// The geometry of one OBJ file.
struct ObjMesh {
  Eigen::MatrixX3d positions;         // N x 3, the `v` lines in file order, N >= 1
  Eigen::MatrixX2d uvs;               // U x 2, the `vt` lines (u right, v UP)
  Eigen::MatrixX3d normals;           // K x 3, the `vn` lines as written (not renormalised)
  Eigen::MatrixX3i triangles;         // F x 3, 0-based indices into positions
  Eigen::MatrixX3i uv_triangles;      // F x 3 into uvs, corner for corner; 0 x 3 when faces have no vt
  Eigen::MatrixX3i normal_triangles;  // F x 3 into normals; 0 x 3 when faces have no vn

  bool operator==(const ObjMesh& o) const;  // exact (doubles compared with ==), sizes first
};

// Parses OBJ text. `source` names it in errors (a path, or "<memory>").
Result<ObjMesh> parse_obj(std::string_view text, const std::string& source, const ObjReadOptions& options = {});

// Reads an OBJ file (refused before reading when larger than options.max_bytes).
Result<ObjMesh> read_obj(const std::filesystem::path& path, const ObjReadOptions& options = {});

// OBJ text: a comment line, then `v`, `vt`, `vn` and `f` lines (1-based, the v/vt/vn form the
// mesh has), LF endings. Fails (kInvalid, naming the field) on what the reader would refuse: no
// vertices, a non-finite number, an index out of range, uv_triangles / normal_triangles with
// neither 0 nor F rows.
Result<std::string> format_obj(const ObjMesh& mesh);

// format_obj, then avateer::schema::write_file_atomic.
Status write_obj(const std::filesystem::path& path, const ObjMesh& mesh);

// The template geometry of an OBJ mesh, without a manifest (manifest left default, no morphs):
// neutral = positions, triangles as they are; uvs and uv_triangles from the faces' texture
// indices, or both empty when the faces have none. Normals are dropped.
FaceTemplate template_geometry(const ObjMesh& mesh);

// A template from one neutral OBJ and one OBJ per blendshape (name -> file), every file with the
// same vertices in the same order and the same faces (texture coordinates are taken from the
// neutral file; those of the shape files are not compared). Morph k = blendshape k's positions -
// the neutral positions.
// - With `manifest`: it is the template's manifest; morphs are ordered as its blendshapes list,
//   then validate() must accept the result (every morph named by the manifest, every manifest
//   shape without a combination given a file, vertex_count equal to the neutral's).
// - Without: a manifest is derived (with_derived_manifest in template_io.h; id from the neutral
//   file's stem, one `face` group, morphs in name order as "expression" shapes over `face`).
// Fails as read_obj does, and (kInvalid, the shape file as source) when a shape file has another
// vertex count (field "v") or other faces (field "f").
Result<FaceTemplate> load_obj_template(const std::filesystem::path& neutral_obj,
                                       const std::map<std::string, std::filesystem::path>& blendshape_objs = {},
                                       const std::optional<schema::TemplateManifest>& manifest = std::nullopt, const ObjReadOptions& options = {});

}  // namespace avateer::face
