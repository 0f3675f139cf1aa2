// avateer/trainer/folds.h — k-fold cross-validation folds made of whole groups.
//
// Cross-validation trains k times, each time on all folds but one and testing on the one left out.
// Images that are near copies of each other (frames of one video clip, crops of one photo) must
// not sit on both sides, or the test measures memory instead of generalisation. So items are put
// in GROUPS, and a group is always wholly inside one fold.
//
// Where the group comes from:
// - for crops of larger photos listed in a crops.csv (../shared/data/faces68-large), the crop's
//   SOURCE PHOTO (see "Source photos" below): crops of one photo never straddle folds;
// - with a dataset manifest (data-schema/dataset.h), each item's `group` (groups_of);
// - without one, from the file name (fold_group_of): the image's folder, a slash, and the file's
//   stem (less a trailing "_flip", so a mirrored copy joins its original) up to its LAST
//   underscore; a stem without an underscore (or whose only underscore is its first character) is
//   its own group:
//       helen/18489332_4.jpg                  -> "helen/18489332"
//       300vw/001_000006.jpg, 001_000009.jpg  -> "300vw/001"   (two frames of clip 001)
//       lfpw/image_0001.png .. image_0010.png -> "lfpw/image"  (all six in one group)
//       photo.jpg                             -> "photo"
//       helen/18489332_4_flip.jpg             -> "helen/18489332"   (a mirror, with its original)
//   This rule is deliberately coarser than import_ibug.h's group_of (which splits off only a
//   6-digit 300-VW frame number): it may merge unrelated photos (lfpw/image_*), which costs some
//   balance between folds but never lets related ones straddle a fold.
//
// How groups become folds (assign_folds), deterministic for a seed on every platform:
//   1. the distinct group names are sorted, then shuffled with the seed (Fisher-Yates driven by
//      splitmix64, the same generator as schema::split_by_group);
//   2. the groups are stably sorted by item count, largest first (equal sizes keep the shuffled
//      order, so the seed decides among them);
//   3. each group in turn goes to the fold with the fewest items so far (the lowest fold index on
//      a tie).
// This greedy "largest first into the emptiest" balances the folds' item counts as far as the
// group sizes allow (a group larger than n / k items makes its fold larger than the rest).
//
//   auto d = import_ibug_folder(root, root);
//   std::vector<std::string> groups;
//   for (const auto& it : d->items) groups.push_back(fold_group_of(it.image));
//   Result<std::vector<int>> fold = assign_folds(groups, 7, /*seed=*/1);   // fold[i] in 0..6
//
// Source photos (crops.csv). A dataset of crops keeps, at its root, a crops.csv: a header line
// naming the columns, then one row per crop, fields separated by commas (no quoting; CR LF or LF;
// blank lines ignored). The columns read are `folder` and `stem`: the crop is the image
// <root>/<folder>/<stem>.<ext> (any image extension); others (src_w, crop_left, scale, ...) are
// ignored. The crop's source photo is "<folder>/<stem up to its last '_'>": faces68-large names a
// crop "<Flickr photo id>_<k>", and crops of one Flickr photo may share pixels, in AFW (several
// people in one photo) and in HELEN too (its images 100040721_1 and 100040721_2 are two faces of
// one Flickr photo, cropped by HELEN to different sizes, so src_w x src_h may differ within a
// group).
//
// One assignment for a dataset (assign_dataset_folds), which every program that cross-validates
// calls (avateer-eval, bench_dlib_peer), so that two runs on the same data put every face in the
// same fold:
//   1. each item's image is looked up in the crops.csv of its folder's parent (a mirrored copy
//      "<stem>_flip.<ext>", or an item whose `mirror_of` is set, by the image it mirrors); found,
//      its group is the source photo and its name "<folder>/<file name>";
//   2. the folds are assigned (assign_folds) over ALL the rows of each crops.csv whose folder
//      holds one of the items, plus the fallback group of each item not in a crops.csv. So the
//      fold of a crop depends on the dataset, not on which of its faces a program could load (a
//      face skipped as bad input by one program does not move the others).
// The result names the crops.csv files used.
//
//   auto plan = assign_dataset_folds(items, 5, /*seed=*/1);   // items: image, name, fallback group
//   for (int f = 0; f < 5; ++f) train_and_test(items_not_in_fold(plan->fold, f), items_in_fold(plan->fold, f));
//
// Thread safety: pure functions (assign_dataset_folds reads files). Nothing is printed.
// Tests: tests/trainer/folds_test.cpp (unit), folds_data_test.cpp (faces68 and faces68-large,
// label data); fuzz_crops_csv.cpp (parse_crops_csv on untrusted bytes).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/dataset.h"
#include "avateer/data_schema/result.h"

namespace avateer::trainer {

// The cross-validation group of an image path (relative to the dataset's root, as in a manifest),
// by the file-name rule of the header comment. The folder part uses '/' on every platform.
std::string fold_group_of(const std::filesystem::path& image);

// The manifest's items' groups, in item order.
std::vector<std::string> groups_of(const schema::DatasetManifest& d);

// The fold (0 .. k-1) of each item, whose group is groups[i]; see the header comment for the
// algorithm. Every fold receives at least one group, no group is split, and the same (groups,
// k, seed) always give the same folds. The result does not depend on the order of the items
// (only on which items share a group, and the groups' names).
// Fails (kInvalid) when k < 2, or when there are fewer distinct groups than k (a fold would be
// empty; the message gives both counts).
Result<std::vector<int>> assign_folds(const std::vector<std::string>& groups, int k, std::uint64_t seed);

// The items of fold `fold` (test) or of every other fold (train), as indices into `folds`.
std::vector<int> items_in_fold(const std::vector<int>& folds, int fold);
std::vector<int> items_not_in_fold(const std::vector<int>& folds, int fold);

// ---- Source photos and one assignment per dataset (header comment) ---------------------------

inline constexpr const char* kCropsCsvName = "crops.csv";
// The largest crops.csv read (bytes).
inline constexpr std::size_t kMaxCropsCsvBytes = std::size_t{64} << 20;

struct CropRow {
  std::string folder;        // the crop's folder below the crops.csv's own
  std::string stem;          // its file name without the extension
  std::string source_photo;  // "<folder>/<stem up to its last '_'>"
  bool operator==(const CropRow&) const = default;
};

// The rows of a crops.csv, in file order. `source` names it in errors. Fails (kParse) on a missing
// header or column, a row with another number of fields than the header; (kInvalid) on an empty
// folder or stem, or a crop listed twice. Messages give the source, "line N" and the column.
Result<std::vector<CropRow>> parse_crops_csv(std::string_view text, const std::string& source);
// Reads and parses the file. Fails (kIo) naming it when it cannot be read, (kTooLarge) past
// kMaxCropsCsvBytes, or as parse_crops_csv.
Result<std::vector<CropRow>> read_crops_csv(const std::filesystem::path& path);

struct FoldItem {
  std::filesystem::path image;      // the image file, as found (relative to the working folder or absolute)
  std::filesystem::path mirror_of;  // a mirrored copy: the image it mirrors, when known (else empty)
  std::string name;                 // its path relative to the input it came from, e.g. "afw/1_1.jpg"
  std::string fallback_group;       // its group when no crops.csv lists it (fold_group_of, a manifest's)
};

struct FoldPlan {
  std::vector<int> fold;                         // per item: 0 .. k-1
  std::vector<std::string> group;                // per item: its source photo, or its fallback group
  std::vector<std::string> name;                 // per item: "<folder>/<file name>" by its crops.csv, else item.name
  std::vector<std::filesystem::path> crops_csv;  // the crops.csv files used, sorted
  int from_crops = 0;                            // items grouped by a crops.csv
};

// The folds of `items` (header comment, "One assignment for a dataset"). Deterministic for
// (items' images and groups, k, seed) and independent of the items' order. Fails as
// read_crops_csv on a crops.csv it finds, as assign_folds on too few groups, and (kInvalid) when a
// fold would hold none of the items (a crops.csv whose rows are mostly missing from the items:
// give more of the dataset or fewer folds).
Result<FoldPlan> assign_dataset_folds(const std::vector<FoldItem>& items, int k, std::uint64_t seed);

}  // namespace avateer::trainer
