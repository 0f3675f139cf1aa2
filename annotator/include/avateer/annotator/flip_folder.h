// avateer/annotator/flip_folder.h — the mirrored image and its index-invariant annotation
// (blendshapes/flip.h), for one photo or a whole folder.
//
// For a photo <stem>.<ext> with <stem>.avateer.json beside it: <stem>_flip.<ext> is the image
// flipped left to right (cv::flip, encoded in the same format), and <stem>_flip.avateer.json its
// annotation: landmark i = (W - 1 - x[sym(i)], y[sym(i)]), the pose reflected, _L and _R weights
// swapped, offsets through sym, the image's SHA-256 that of the bytes written. Photos that are
// themselves flips are skipped. Existing outputs are kept unless `force`.
//
// With an output folder `out` (`avateer-annotate flip --out DIR`), the photo's annotation is read
// from out/<stem>.avateer.json (where `auto --out` wrote it), or from beside the photo when out
// has none, and both outputs are written into out, never beside the photo: its folder may be
// read-only (../shared/data).
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::annotator {

enum class FlipOutcome { kWritten, kExists, kNoAnnotation, kIsFlip };

// The template must be the annotation's (id and vertex count; its symmetry map is used). Fails
// naming the file (annotation, image or output) that cannot be read, decoded or written, or on a
// template mismatch. Writes are atomic.
Result<FlipOutcome> flip_photo(const std::filesystem::path& image, const face::FaceTemplate& t, bool force = false,
                               const std::optional<std::filesystem::path>& out = std::nullopt);

struct FlipFolderReport {
  int written = 0, existed = 0, unannotated = 0;
  std::vector<Error> problems;  // photos whose flip failed (each names its file); the others are still written
};
// flip_photo for every photo of the folder. Fails only when the folder cannot be listed.
Result<FlipFolderReport> flip_folder(const std::filesystem::path& folder, const face::FaceTemplate& t, bool force = false,
                                     const std::optional<std::filesystem::path>& out = std::nullopt);

}  // namespace avateer::annotator
