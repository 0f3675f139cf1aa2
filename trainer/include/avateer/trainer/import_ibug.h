// avateer/trainer/import_ibug.h — a dataset manifest from folders of images with iBUG .pts files.
//
// Walks a folder (recursively) for images (.jpg .jpeg .png .bmp) that have a .pts of the same
// stem beside them, and lists them in a DatasetManifest (data-schema/dataset.h) with paths
// relative to `manifest_dir`. Groups follow the rule that keeps a video clip whole: a file named
// like 300-VW frames, "<clip>_<frame>" with an all-digit frame number of 6 digits
// (001_000006.jpg), is grouped by "<folder>/<clip>"; any other image is its own group
// ("<folder>/<stem>"). The split is then made over groups (split_by_group).
//
//   ImportOptions o; o.test_fraction = 0.25; o.seed = 1;
//   Result<schema::DatasetManifest> d = import_ibug_folder("../shared/data/faces68", "out", o);
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "avateer/data_schema/dataset.h"

namespace avateer::trainer {

struct ImportOptions {
  std::string name = "ibug";    // the dataset's name
  double test_fraction = 0.25;  // share of groups in the test split
  std::uint64_t seed = 1;       // for the split's shuffle
};

// The group of an image path relative to the imported root (see the header comment).
std::string group_of(const std::filesystem::path& relative_image);

// Fails (kIo) when `root` is not a folder, (kInvalid) when no image with a .pts is found.
Result<schema::DatasetManifest> import_ibug_folder(const std::filesystem::path& root, const std::filesystem::path& manifest_dir,
                                                   const ImportOptions& options = {});

}  // namespace avateer::trainer
