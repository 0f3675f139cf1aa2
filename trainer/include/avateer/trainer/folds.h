// avateer/trainer/folds.h — k-fold cross-validation folds made of whole groups.
//
// Cross-validation trains k times, each time on all folds but one and testing on the one left out.
// Images that are near copies of each other (frames of one video clip, crops of one photo) must
// not sit on both sides, or the test measures memory instead of generalisation. So items are put
// in GROUPS, and a group is always wholly inside one fold.
//
// Where the group comes from:
// - with a dataset manifest (data-schema/dataset.h), each item's `group` (groups_of);
// - without one, from the file name (fold_group_of): the image's folder, a slash, and the file's
//   stem up to its LAST underscore; a stem without an underscore (or whose only underscore is its
//   first character) is its own group:
//       helen/18489332_4.jpg                  -> "helen/18489332"
//       300vw/001_000006.jpg, 001_000009.jpg  -> "300vw/001"   (two frames of clip 001)
//       lfpw/image_0001.png .. image_0010.png -> "lfpw/image"  (all six in one group)
//       photo.jpg                             -> "photo"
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
// Thread safety: pure functions. Nothing is printed.
// Tests: tests/trainer/folds_test.cpp (unit), folds_data_test.cpp (faces68, label data).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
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

}  // namespace avateer::trainer
