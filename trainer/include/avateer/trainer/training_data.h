// avateer/trainer/training_data.h — the faces a model is trained or evaluated on, from what users
// have: folders of images with iBUG .pts, our own .avateer.json annotations, dlib XML, or dataset
// manifests; and, for dense models, 68-point ground truth turned into dense annotations by the
// template's fit (blendshapes/fit_annotation.h).
//
// Inputs (each DATA argument of avateer-train / avateer-eval):
//   - a folder: searched recursively, in sorted path order, for images (.jpg .jpeg .png .bmp)
//     with `<stem>.avateer.json` beside them (preferred) or `<stem>.pts`, and for dlib XML files
//     (*.xml whose root is <dataset>);
//   - a `.xml` file: dlib's imglab XML (image paths relative to the XML's folder);
//   - a `.dataset.json` file: its items, annotation by annotation (.pts or .avateer.json).
// Each face found becomes one LabelledFace; an image with two faces gives two.
//
// Landmarks: every shape is N x 2, image pixels, x right, y down, 0-based pixel centres (.pts are
// 1-based on disk and converted by data-schema's reader).
//   - Without a template: the 68-point scheme. .pts and dlib faces are used as they are; an
//     .avateer.json face is used through its template's 68-point map only when options.template_
//     is given (otherwise refused: its vertices are not 68 points).
//   - With a template (dense): .avateer.json faces of that template (same id and vertex count) are
//     used as they are; 68-point faces (.pts, dlib) are fitted (fit_annotation) and their dense
//     landmarks used, with `densified` set and `truth68` the original points.
// truth68 is the 68 points to score against: the file's own for .pts and dlib faces, the landmarks
// at the template's ibug68 vertices for dense annotations.
//
// Groups (cross-validation, folds.h): a dataset item's `group`; otherwise fold_group_of(image),
// the image's folder and its file name up to the last underscore.
//
// Errors (kIo, kParse, kInvalid) name the file and the field; nothing is printed. A folder with
// no usable face is an error naming it.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/trainer/profile_training.h"

namespace avateer::trainer {

struct LabelledFace {
  std::filesystem::path image;         // the image file
  std::filesystem::path annotation;    // where the landmarks came from (.pts, .avateer.json, .xml)
  int face = 0;                        // the face's index within that file (dlib, .avateer.json)
  std::string group;                   // cross-validation group
  Eigen::MatrixX2d shape;              // N x 2, 0-based pixels (see the header comment)
  Eigen::MatrixX2d truth68;            // 68 x 2, 0-based pixels
  bool densified = false;              // shape was made by the template fit from truth68
  double densify_rms_px = 0;           // that fit's RMS before its landing (fit_annotation.h)
};

struct DataOptions {
  // The dense template, or none for the 68-point scheme.
  const face::FaceTemplate* template_ = nullptr;
  // Called per annotation file read (done, total is unknown until the end: -1).
  std::function<void(int done, int total)> progress;
};

Result<std::vector<LabelledFace>> load_labelled_faces(const std::vector<std::filesystem::path>& inputs, const DataOptions& options = {});

// The images of `faces` read (OpenCV, colour as stored), paired with their shapes. Fails (kIo)
// naming the image that cannot be read or decoded.
Result<std::vector<TrainingSample>> read_samples(const std::vector<LabelledFace>& faces);

}  // namespace avateer::trainer
