// avateer/blendshapes/auto_blendshapes.h — blendshapes for a face mesh that has none: the
// anthropometric, FACS action unit, MPEG-4 FAP and caricature shapes, generated from the
// template's semantic groups (semantic_groups.h) by smooth region deformations. A user's own
// avatar face, once its groups are drawn, becomes a full template.
//
// How a shape is made
// - Anchors come from the mesh: the eye and mouth openings are found as boundary loops of the
//   mesh inside the lid / lip groups (their margins are the loop vertices of each lid or lip
//   group); corners and points come from manifest.ibug68 when present (eye corners 36/39/42/45,
//   brows 17/21/22/26, nose 27/30/31/33/35, mouth corners 48/54, chin 8), otherwise from the
//   groups (extremes of the openings, group centroids and extents) and chin_anchor.
// - Sizes are relative to the face: L = the distance between the two eye centres (the midpoints
//   of each eye's corners; 0.062 m on the default template), so a template in cm or in unknown
//   units gets the same shapes, scaled. "0.1 L" below is 6.2 mm on an average adult face.
// - Each displacement field is smooth and vanishes EXACTLY outside the shape's region (the union
//   of the groups its manifest entry lists): fields are products of compact radial falloffs
//   (1 - (r/R)^2)^3 around anchors, or of profiles along the lid / lip margins extended over their
//   group by w = smoothstep(d_out / (d_out + d_margin)) (d: graph distances over mesh edges,
//   d_out to the nearest vertex outside the group), with a taper smoothstep(d_out / width)
//   toward the region's edge. Anything left outside the region is set to zero.
// - One-sided shapes: X_L acts on the face's LEFT (+X), X_R on its right. With a complete
//   symmetry map, X_R is the exact mirror of X_L: delta_R[i] = S delta_L[sym(i)], S = diag(-1, 1, 1)
//   (masked to X_R's region, which is X_L's with left_ and right_ swapped); symmetric shapes are
//   symmetrised, delta[i] = (delta[i] + S delta[sym(i)]) / 2. Without one, each side is built
//   from its own groups and anchors with x mirrored about the face's mid-plane.
// - The template is taken as it stands in template space (+X the face's left, +Y up, +Z toward the
//   viewer); its pose is not estimated.
//
// The shapes (weight 1 = the full action; anthropometric shapes also make sense at -1)
//   anthropometric (symmetric): face_width (cheeks and jaw outward, 8% wider at the ears),
//     face_height (vertical stretch about the eye line, 7%), eye_size (eyes 15% larger about
//     their centres), eye_spacing (eyes 0.06 L further apart each), eye_height (eyes 0.05 L up),
//     nose_width (wings 0.06 L outward each), nose_length (tip and base 0.06 L down), nose_bridge
//     (bridge 0.06 L forward), mouth_width (corners 0.07 L outward each), mouth_height (mouth 0.05 L
//     up), lip_thickness (lips 0.035 L fuller up / down and forward), jaw_width (jaw angles 0.06 L
//     outward), brow_height (brows 0.05 L up), chin_length (chin 0.05 L down).
//   expression, FACS action units, one-sided (_L/_R pairs): AU1 inner brow raiser, AU2 outer brow
//     raiser, AU4 brow lowerer (each about 0.08 L, fading out across the midline), AU5 upper lid
//     raiser (0.3 x the lid gap), AU6 cheek raiser, AU7 lid tightener (lower lid up 0.3 x the gap),
//     AU12 lip corner puller (corner up 0.12 L, out 0.1 L), AU14 dimpler, AU15 lip corner
//     depressor, AU20 lip stretcher (these four move one outer lip corner; the other stays
//     exactly still), AU45 blink: the lids close and meet a quarter of the way up from the lower
//     lid (half way near the corners), so the upper lid does most of the travel;
//     symmetric: AU9 nose wrinkler, AU10 upper lip raiser, AU17 chin raiser, AU23 lip tightener,
//     AU25 lips part (about 0.09 L), AU26 jaw drop (0.10 rad: the chin comes down about 0.17 L
//     and the lips part by about 0.2 L), AU27 mouth stretch (0.22 rad: chin down about 0.35 L,
//     corners drawn in), AU43 eyes closed (both eyes; the lids meet a fifth of the way up).
//     The jaw rotates about the left-right axis through a point 0.45 L below the eyes and 2 L
//     behind the chin (just behind the jaw joints, which stands in for their forward glide as the
//     mouth opens), weighted by a harmonic field over the
//     jaw group (0 outside it, 1 in its core); edges across a closed mouth are cut, so a mesh without
//     a mouth opening still opens (its triangles across the mouth stretch).
//     On a mesh closed over the eyes (no hole), closed lids stay a tenth of the gap apart, so the
//     triangles across the eye keep their orientation.
//   fap (MPEG-4 facial animation parameters, as `combination`s of the AU shapes; the MPEG-4 side
//     letter becomes our _L/_R suffix; weights are in units of the full action, not FAPUs):
//       open_jaw (FAP 3)                                   = AU26 + 0.5 AU25
//       stretch_cornerlip_L / _R (FAP 6 / 7, stretch_l_cornerlip)  = AU20_L / AU20_R
//       raise_cornerlip_L / _R (FAP 12 / 13, raise_l_cornerlip)    = AU12_L - 0.3 AU20_L
//       depress_chin (FAP 18)                              = AU17
//       close_t_eyelid_L / _R (FAP 19 / 20, close_t_l_eyelid)      = AU45_L
//       close_b_eyelid_L / _R (FAP 21 / 22, close_b_l_eyelid)      = AU7_L
//       raise_i_eyebrow_L / _R (FAP 31 / 32, raise_l_i_eyebrow)    = AU1_L
//       raise_m_eyebrow_L / _R (FAP 33 / 34, raise_l_m_eyebrow)    = 0.5 AU1_L + 0.5 AU2_L
//       raise_o_eyebrow_L / _R (FAP 35 / 36, raise_l_o_eyebrow)    = AU2_L
//       squeeze_eyebrow_L / _R (FAP 37 / 38, squeeze_l_eyebrow)    = AU4_L
//       lift_cheek_L / _R (FAP 41 / 42, lift_l_cheek)              = AU6_L
//       raise_nose (FAP 63)                                = AU9
//     (each _R control combines the _R shapes).
//   caricature: exaggeration of the deviation from the mean face. An arbitrary template has no
//     population mean, so its mean face is its own low-frequency version: the neutral after
//     Taubin smoothing (uniform Laplacian, lambda 0.5 / mu -0.53, `caricature_smoothing` passes;
//     boundary vertices smoothed along their boundary only), which keeps the head's overall shape
//     and removes the features. delta = neutral - mean: weight 1 doubles every feature's
//     deviation, weight -1 gives the mean face.
// Every shape's region is written in its manifest entry; a combination's region is the union of
// its parts'.
//
//   FaceTemplate mine = read_template("me.glb").value();          // with its groups drawn
//   Result<FaceTemplate> full = generate_blendshapes(mine);
//   if (!full) return full.error();                                // e.g. a required group is missing
//   Eigen::MatrixX3d v = evaluate_shape(*full, {{"AU26", 1}}).value();
//
// Deterministic: the same input gives the same output, bit for bit.
// Thread safety: a pure function.
#pragma once

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::face {

struct BlendshapeOptions {
  bool anthropometric = true;
  bool expressions = true;
  bool faps = true;  // needs expressions
  bool caricature = true;
  // Taubin smoothing passes that make the caricature's mean face, in [1, 1000].
  int caricature_smoothing = 30;
  // true: the template's own morphs and manifest blendshapes stay, and a generated shape whose
  // name is already taken is left out; false: they are all replaced by the generated set.
  bool keep_existing = true;
};

// The template with the generated shapes added (morph targets, manifest entries with group,
// region and, for the FAPs, combination). Everything else is kept as it is.
// requires: validate(base) passes; base has triangles; every group of groups::kRequired is present
// and non-empty; the left eye lies on +X of the right eye (template space).
// Fails (kInvalid, source "generate_blendshapes") naming the field: "groups.<name>" for a missing
// or empty group, "triangles" when there are none, "groups.left_eye" when the eyes are swapped or
// coincide, "options.<name>" for an option out of range, or validate()'s own error.
Result<FaceTemplate> generate_blendshapes(const FaceTemplate& base, const BlendshapeOptions& options = {});

}  // namespace avateer::face
