// avateer/trainer/training_data.h — the faces a model is trained or evaluated on, from what users
// have: folders of images with iBUG .pts, our own .avateer.json annotations, dlib XML, or dataset
// manifests; and, for dense models, 68-point ground truth turned into dense annotations by the
// template's fit (blendshapes/fit_annotation.h).
//
// Inputs (each DATA argument of avateer-train / avateer-eval):
//   - a folder: searched recursively, in sorted path order, for
//       * `*.avateer.json` annotations: each face of it, on the image its `image.path` names
//         (resolved from the annotation's folder, so annotations written elsewhere with
//         `avateer-annotate auto --out DIR` are read in DIR);
//       * images (.jpg .jpeg .png .bmp) with a `<stem>.pts` beside them and no
//         `<stem>.avateer.json` (the annotation is preferred);
//       * dlib XML files (*.xml whose root is <dataset>);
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
//     used as they are; 68-point faces (.pts, dlib) are densified by face::densify_68
//     (blendshapes/densify.h, the same function as `avateer-annotate auto --source pts`) and their
//     dense landmarks used, with `densified` set and `truth68` the original points.
// truth68 is the 68 points to score against: the file's own for .pts and dlib faces, the landmarks
// at the template's ibug68 vertices for dense annotations.
//
// Groups (cross-validation, folds.h): a dataset item's `group`; otherwise fold_group_of(name), the
// image's path relative to its input: its folder and its file name up to the last underscore. For
// the one fold assignment of a dataset (crops.csv source photos), call assign_face_folds.
//
// Bad input does not stop a load: a file that cannot be read or parsed, a .pts without 68 points,
// an image that cannot be read or decoded (every image is decoded once while loading), an
// annotation of another template, a face the fit refuses: each is one entry of `problems` (its
// message names the file and the field) and its faces are left out. Errors (kIo, kParse,
// kInvalid), naming the input: no input, an input that does not exist, an input that gives no
// usable face (the message counts its problems and quotes the first ones). Nothing is printed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/trainer/folds.h"
#include "avateer/trainer/profile_training.h"

namespace avateer::trainer {

struct LabelledFace {
  std::filesystem::path image;       // the image file
  std::filesystem::path annotation;  // where the landmarks came from (.pts, .avateer.json, .xml)
  int face = 0;                      // the face's index within that file (dlib, .avateer.json)
  std::string group;                 // cross-validation group
  Eigen::MatrixX2d shape;            // N x 2, 0-based pixels (see the header comment)
  Eigen::MatrixX2d truth68;          // 68 x 2, 0-based pixels
  bool densified = false;            // shape was made by the template fit from truth68
  double densify_rms_px = 0;         // that fit's RMS before its landing (fit_annotation.h)
  std::string name;                  // the image's path relative to its input (generic '/'), e.g. "afw/1_1.jpg"
  std::filesystem::path
      mirror_of;  // a mirrored copy (faces[].flipped_from, or <stem>_flip.avateer.json beside <stem>.avateer.json): the original's image
};

struct LabelledData {
  std::vector<LabelledFace> faces;  // in input order, then sorted path order within a folder
  std::vector<Error> problems;      // one per file or face left out (header comment), in the order met
};

struct DataOptions {
  // The dense template, or none for the 68-point scheme.
  const face::FaceTemplate* template_ = nullptr;
  // Called per annotation file read (done, total is unknown until the end: -1).
  std::function<void(int done, int total)> progress;
};

// Every usable face of `inputs`, and the problems met (header comment).
Result<LabelledData> load_labelled_data(const std::vector<std::filesystem::path>& inputs, const DataOptions& options = {});

// load_labelled_data for callers that want every file good: the first problem, when there is one,
// is the error (its message adds how many there were).
Result<std::vector<LabelledFace>> load_labelled_faces(const std::vector<std::filesystem::path>& inputs, const DataOptions& options = {});

// The one cross-validation assignment of the faces (folds.h, assign_dataset_folds): each face's
// image (or the image it mirrors), its name and group as loaded.
Result<FoldPlan> assign_face_folds(const std::vector<LabelledFace>& faces, int k, std::uint64_t seed);

// The images of `faces` read (OpenCV, colour as stored), paired with their shapes. Fails (kIo)
// naming the image that cannot be read or decoded.
Result<std::vector<TrainingSample>> read_samples(const std::vector<LabelledFace>& faces);

}  // namespace avateer::trainer
