// avateer/annotator/flip_folder.h — the mirrored image and its index-invariant annotation
// (blendshapes/flip.h), for one photo or a whole folder.
//
// For a photo <stem>.<ext> with <stem>.avateer.json beside it: <stem>_flip.<ext> is the image
// flipped left to right (cv::flip, encoded in the same format), and <stem>_flip.avateer.json its
// annotation: landmark i = (W - 1 - x[sym(i)], y[sym(i)]), the pose reflected, _L and _R weights
// swapped, offsets through sym, the image's SHA-256 that of the bytes written. Photos that are
// themselves flips are skipped. Existing outputs are kept unless `force`.
#pragma once

#include <filesystem>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::annotator {

enum class FlipOutcome { kWritten, kExists, kNoAnnotation, kIsFlip };

// The template must be the annotation's (id and vertex count; its symmetry map is used). Fails
// naming the file (annotation, image or output) that cannot be read, decoded or written, or on a
// template mismatch. Writes are atomic.
Result<FlipOutcome> flip_photo(const std::filesystem::path& image, const face::FaceTemplate& t, bool force = false);

struct FlipFolderReport {
  int written = 0, existed = 0, unannotated = 0;
};
Result<FlipFolderReport> flip_folder(const std::filesystem::path& folder, const face::FaceTemplate& t, bool force = false);

}  // namespace avateer::annotator
