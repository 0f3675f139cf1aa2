#include "avateer/annotator/photo_folder.h"

#include <algorithm>
#include <iterator>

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

namespace {

// Whether `inner` is `outer` or inside it (both already resolved).
bool is_within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty() && std::next(o) == outer.end()) break;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

Status check_writable_folder(const fs::path& folder, const std::vector<fs::path>& read_only_roots) {
  std::error_code ec;
  fs::path existing = fs::absolute(folder, ec);
  while (!existing.empty() && !fs::exists(existing, ec) && existing.has_parent_path() && existing.parent_path() != existing) {
    existing = existing.parent_path();
  }
  const fs::path resolved = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  for (const fs::path& root : read_only_roots) {
    if (root.empty() || !fs::exists(root, ec)) continue;
    const fs::path r = fs::weakly_canonical(fs::absolute(root, ec), ec);
    if (is_within(resolved, r)) {
      return Error(ErrorKind::kInvalid, folder.string(), "folder",
                   "lies in the shared data (" + r.string() + "), which is read-only in CI: pass --out DIR to write elsewhere");
    }
  }
  const fs::perms p = fs::status(existing, ec).permissions();
  if (!ec && (p & (fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write)) == fs::perms::none) {
    return Error(ErrorKind::kInvalid, folder.string(), "folder", "is read-only (no write permission): pass --out DIR to write elsewhere");
  }
  return Ok{};
}

}  // namespace avateer::annotator
