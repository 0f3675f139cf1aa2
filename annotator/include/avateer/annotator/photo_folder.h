// avateer/annotator/photo_folder.h — the photos of a folder and the state of their annotations.
//
// The annotator works on a folder of photos. Each photo <stem>.<ext> has its annotation at
// <out>/<stem>.avateer.json (out defaults to the photo's folder), and a mirrored copy
// <stem>_flip.<ext> may sit beside it with <stem>_flip.avateer.json (data-schema/annotation.h).
//
//   Result<std::vector<PhotoEntry>> photos = scan_photo_folder("photos/");
//   for (const PhotoEntry& p : *photos) if (p.state == AnnotationState::kMissing) queue(p);
//   if (Status s = check_writable_folder("photos/", {"../shared/data"}); !s) ...   // before writing
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::annotator {

enum class AnnotationState {
  kMissing,  // no annotation file yet
  kPresent,  // an annotation file exists (not validated by the scan)
};

struct PhotoEntry {
  std::filesystem::path image;       // the photo
  std::filesystem::path annotation;  // where its annotation is or will be
  AnnotationState state = AnnotationState::kMissing;
  bool is_flip = false;  // the photo is a mirrored copy (<stem>_flip.<ext>)
};

// Lists the photos (.jpg .jpeg .png .bmp, any case) directly inside `folder`, sorted by name.
// Fails (kIo) when `folder` is not a readable folder.
Result<std::vector<PhotoEntry>> scan_photo_folder(const std::filesystem::path& folder,
                                                  const std::optional<std::filesystem::path>& out = std::nullopt);

// Whether the headless commands (auto, flip) may write into `folder`: refused (kInvalid, naming
// the folder and telling the user to pass --out DIR) when it is, or lies inside, one of
// `read_only_roots` (the shared data, ../shared/data, read-only in CI; compared after resolving
// symbolic links and "..") or when it has no write permission bit at all (as CI's copy of the
// shared data: a root user could write there anyway). A folder that does not exist yet is judged
// by its nearest existing parent.
Status check_writable_folder(const std::filesystem::path& folder, const std::vector<std::filesystem::path>& read_only_roots);

}  // namespace avateer::annotator
