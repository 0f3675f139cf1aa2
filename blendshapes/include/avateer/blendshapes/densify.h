// avateer/blendshapes/densify.h — a dense annotation of one face from its 68 iBUG points: the one
// function that both the annotator (`avateer-annotate auto`, every sparse source: a .pts, dlib,
// an avateer model) and the trainer (68-point ground truth for dense models, training_data.h)
// call, so that a face densified by either gives the same landmarks.
//
// It is ibug68_points (fit_sparse.h: the points as observations of the template's manifest.ibug68
// vertices, all weights 1) followed by fit_annotation (fit_annotation.h) with its default options
// on an image of `width` x `height` pixels: the template's pose and shapes fitted to the points,
// then landed on them exactly. `fit_rms_px` of the result is the fit's RMS against the 68 points
// before that landing, the figure both callers report.
//
//   auto d = densify_68(tmpl, read_pts("face.pts").value(), image.cols, image.rows);
//   if (d) annotation.faces.push_back(d->face);    // d->fit_rms_px: before the landing
//
// Thread safety: pure. Nothing is printed.
// Tests: tests/annotator/auto_fit_test.cpp (the annotator's pts source and the trainer's
// densification give the same landmarks).
#pragma once

#include <Eigen/Core>

#include "avateer/blendshapes/face_template.h"
#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/data_schema/result.h"

namespace avateer::face {

// points68: 68 x 2, 0-based image pixels, 300-W order. Fails (kInvalid) as ibug68_points does (a
// template without a 68-point map, another count, a non-finite value: field "points68...") and as
// fit_annotation does (field "fit: ...").
Result<FittedAnnotation> densify_68(const FaceTemplate& t, const Eigen::MatrixX2d& points68, int width, int height);

}  // namespace avateer::face
