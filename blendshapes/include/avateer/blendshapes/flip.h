// avateer/blendshapes/flip.h — the index-invariant flip: the annotation of a face in the mirrored
// image (the image flipped left to right), with every landmark keeping its template index.
//
// Mirroring the image swaps the face's left and right, so landmark i of the mirrored face is the
// mirror of landmark sym(i) of the original, where sym is the template's symmetry map (the
// manifest's `symmetry`, from compute_symmetry in symmetry.h). With S = diag(-1, 1, 1) the mirror
// of template / camera space about its x = 0 plane, and W the image width in pixels (0-based
// pixel centres, x right, y down):
//   landmarks:  x'[i] = W - 1 - x[sym(i)],  y'[i] = y[sym(i)],  visible'[i] = visible[sym(i)]
//   weights:    "AU12_L" <-> "AU12_R" (data-schema's mirror_blendshape_name), values unchanged
//   offsets:    offset'[i] = S offset[sym(i)]  (the x component negated), sorted by vertex again
//   pose:       R' = S R S, t' = S t, scale' = scale
//   camera:     cx' = W - 1 - cx; cy, focal length and model unchanged
// Why the pose and camera are right: the flipped state puts vertex i at c'_i = S c_sym(i) (the
// original camera-space scene mirrored), because s S R S (S v_sym(i)) + S t = S (s R v_sym(i) + t)
// for a template that is itself symmetric (S v_sym(i) = v_i, and likewise for each morph pair
// AU_L / AU_R). Projecting S c gives u' = cx' + f (-c.x) / (-c.z) = W - 1 - u and v' = v.
// As a quaternion, S R S = P R P^-1 with P = -S = diag(1, -1, -1), a half turn about x, so the
// rotation axis a becomes P a and the angle is kept: (w, x, y, z) -> (w, x, -y, -z).
//
// Exactness: flip(flip(f)) == f bit for bit in everything but the landmark x coordinates and cx,
// which pass through W - 1 - x twice. That is exact when x and W - 1 - x are both representable
// (e.g. any multiple of 2^-31 px within +-2^21 px, such as quarter pixels); otherwise each flip
// rounds once, and flip(flip(x)) differs from x by at most two units in the last place
// of max(|x|, W - 1) (about 2e-13 px for a 1000 px image). flipped_from toggles (see flip_face), so it
// round-trips exactly for faces that were not themselves flips.
//
//   const auto& sym = face_template.manifest.symmetry;
//   Result<schema::Annotation> m = flip_annotation(annotation, "photo.avateer.json", sym);
//   if (!m) return m.error();
//   m->image.sha256 = sha256_of(mirrored_image_bytes);     // the caller mirrors the image itself
//   write_annotation(schema::flipped_annotation_path("photo.avateer.json"), *m);
//
// Thread safety: pure functions; concurrent calls are safe.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"

namespace avateer::face {

struct FlipOptions {
  // A vertex without a mirror partner (nullopt in the map) is refused, because landmark i of the
  // mirrored face would have no source. Set this to map each such vertex to itself instead (as if
  // it lay on the midline) — an explicit choice, never a default.
  bool unmatched_to_self = false;
};

// Checks a symmetry map for flipping and returns it complete: N entries, each in 0..N-1, an
// involution (map[map[i]] == i), and no nullopt (or, with unmatched_to_self, nullopt -> i).
// Fails (kInvalid, source "flip", field "symmetry" or "symmetry[i]"): an empty map, an index out
// of range, a map that is not an involution (naming i, map[i] and map[map[i]]), or unmatched
// vertices (naming up to the first 10 and their count).
Result<std::vector<int>> flip_map(const std::vector<std::optional<int>>& symmetry, const FlipOptions& options = {});

// R' = S R S: the quaternion (w, x, y, z) -> (w, x, -y, -z); t' = (-t.x, t.y, t.z); scale kept.
schema::Pose flip_pose(const schema::Pose& pose);

// cx' = W - 1 - cx for an image `image_width` pixels wide; everything else kept.
schema::Camera flip_camera(const schema::Camera& camera, int image_width);

// Each name replaced by mirror_blendshape_name(name) (a bijection, so no two names collide).
std::map<std::string, double> flip_weights(const std::map<std::string, double>& weights);

// The face as it appears in the mirrored image (formulas above). `symmetry`: the template's map,
// N = face.landmarks.rows() entries. `image_width`: W >= 1. `source`: where the face came from
// (the annotation file as written, and the face's index in it), stored as flipped_from — unless
// the face already has flipped_from: then it is itself a flip, its mirror is the face it was made
// from, and flipped_from is cleared (so a flip of a flip gives the original face back).
// origin and edit_seconds are kept.
// Fails (kInvalid, source "flip"): as flip_map does; "image_width" below 1; "landmarks" or "visible"
// not N long; "offsets[k]" naming a vertex outside 0..N-1.
Result<schema::AnnotatedFace> flip_face(const schema::AnnotatedFace& face, const std::vector<std::optional<int>>& symmetry, int image_width,
                                        const schema::FlipSource& source, const FlipOptions& options = {});

// The annotation of the mirrored image: image.path = schema::flipped_image_path(path)
// ("<stem>_flip.<ext>"), the same width and height, image.sha256 = `flipped_image_sha256` (empty
// by default: the caller fills it once the mirrored image exists; write_annotation refuses an
// annotation without it), the same template, and every face flipped with flip_face (source:
// {annotation_file, its index}). Flipping twice gives the original faces and template exactly
// (see Exactness), but the image path "<stem>_flip_flip.<ext>": the caller names files.
// Fails as flip_face does, with the field prefixed "faces[k]."; and (field "template.vertex_count")
// when the template's N differs from the map's.
Result<schema::Annotation> flip_annotation(const schema::Annotation& annotation, const std::string& annotation_file,
                                           const std::vector<std::optional<int>>& symmetry, const std::string& flipped_image_sha256 = {},
                                           const FlipOptions& options = {});

}  // namespace avateer::face
