#include "avateer/trainer/import_ibug.h"

#include <algorithm>
#include <vector>

#include "avateer/data_schema/files.h"

namespace avateer::trainer {
namespace fs = std::filesystem;

namespace {

// A path relative to `base`, or absolute when it is not below it.
std::string relative_or_absolute(const fs::path& p, const fs::path& base) {
  const fs::path rel = fs::weakly_canonical(p).lexically_relative(fs::weakly_canonical(base));
  return rel.empty() ? fs::weakly_canonical(p).string() : rel.generic_string();
}

}  // namespace

std::string group_of(const fs::path& relative_image) {
  const std::string stem = relative_image.stem().string();
  const fs::path folder = relative_image.parent_path();
  const auto us = stem.rfind('_');
  if (us != std::string::npos && stem.size() - us - 1 == 6 &&
      std::all_of(stem.begin() + static_cast<std::ptrdiff_t>(us) + 1, stem.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
    return (folder / stem.substr(0, us)).generic_string();
  }
  return (folder / stem).generic_string();
}

Result<schema::DatasetManifest> import_ibug_folder(const fs::path& root, const fs::path& manifest_dir, const ImportOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return Error(ErrorKind::kIo, root.string(), "", "not a folder");
  std::vector<fs::path> images;
  for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file() && schema::is_image_path(it->path()) && fs::exists(fs::path(it->path()).replace_extension(".pts"))) {
      images.push_back(it->path());
    }
  }
  if (ec) return Error(ErrorKind::kIo, root.string(), "", "cannot list the folder: " + ec.message());
  if (images.empty()) return Error(ErrorKind::kInvalid, root.string(), "", "no image with a .pts beside it");
  std::sort(images.begin(), images.end());
  schema::DatasetManifest d;
  d.name = options.name;
  d.landmark_scheme = "ibug68";
  for (const fs::path& im : images) {
    schema::DatasetItem item;
    item.image = relative_or_absolute(im, manifest_dir);
    item.annotation = relative_or_absolute(fs::path(im).replace_extension(".pts"), manifest_dir);
    item.group = group_of(im.lexically_relative(root));
    d.items.push_back(std::move(item));
  }
  d.split = schema::split_by_group(d.items, options.test_fraction, options.seed);
  if (Status s = schema::validate(d); !s) return s.error();
  return d;
}

}  // namespace avateer::trainer
