#include "avateer/annotator/photo_folder.h"

#include <algorithm>

#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/files.h"

namespace avateer::annotator {
namespace fs = std::filesystem;

Result<std::vector<PhotoEntry>> scan_photo_folder(const fs::path& folder, const std::optional<fs::path>& out) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return Error(ErrorKind::kIo, folder.string(), "", "not a folder");
  std::vector<PhotoEntry> photos;
  for (auto it = fs::directory_iterator(folder, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec) || !schema::is_image_path(it->path())) continue;
    PhotoEntry e;
    e.image = it->path();
    e.annotation = schema::annotation_path_for_image(e.image, out);
    e.state = fs::exists(e.annotation, ec) ? AnnotationState::kPresent : AnnotationState::kMissing;
    e.is_flip = e.image.stem().string().ends_with("_flip");
    photos.push_back(std::move(e));
  }
  if (ec) return Error(ErrorKind::kIo, folder.string(), "", "cannot list the folder: " + ec.message());
  std::sort(photos.begin(), photos.end(), [](const PhotoEntry& a, const PhotoEntry& b) { return a.image < b.image; });
  return photos;
}

}  // namespace avateer::annotator
