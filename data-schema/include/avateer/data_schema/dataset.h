// avateer/data_schema/dataset.h — the dataset manifest, <name>.dataset.json.
//
// A dataset lists images, the annotation of each (.pts or .avateer.json), and a train/test split
// made over GROUPS, not images: every item belongs to one group, and a group is wholly in train or
// wholly in test. All frames of one video clip share a group, so a clip never straddles the split.
// Schema: data-schema/schemas/dataset.schema.json; prose: data-schema/docs/dataset.md.
//
// Paths are relative to the manifest's folder (or absolute).
//
//   Result<DatasetManifest> d = read_dataset("faces68.dataset.json");
//   for (const DatasetItem& it : d->items) if (d->split_of(it) == Split::kTrain) train_on(it);
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::string_view kDatasetFormat = "avateer.dataset";
inline constexpr int kDatasetVersion = 1;
inline constexpr std::size_t kMaxDatasetItems = 10000000;

enum class Split { kTrain, kTest };
const char* to_string(Split s);

struct DatasetItem {
  std::string image;       // path relative to the manifest's folder
  std::string annotation;  // .pts or .avateer.json, relative to the manifest's folder
  int face = 0;            // index into the annotation's faces (0 for .pts)
  std::string group;       // e.g. "helen/18489332_4", or "300vw/001" for every frame of clip 001
  bool operator==(const DatasetItem&) const = default;
};

struct DatasetManifest {
  std::string name;
  // "ibug68", or the id of the template whose vertices are the landmarks.
  std::string landmark_scheme;
  std::vector<DatasetItem> items;
  std::map<std::string, Split> split;  // group -> split; every group of items appears once
  bool operator==(const DatasetManifest&) const = default;

  // The split of an item's group (validate() guarantees there is one).
  Split split_of(const DatasetItem& item) const;
  std::vector<const DatasetItem*> items_in(Split s) const;
};

// Checks the rules of docs/dataset.md: non-empty unique (image, face) pairs, every group assigned
// to exactly one split, no split entry without items.
Status validate(const DatasetManifest& d);

// 0..n-1 shuffled by Fisher-Yates driven by splitmix64 from `seed`: the same order on every
// platform (split_by_group's shuffle; the trainer's folds use it too).
std::vector<std::size_t> seeded_permutation(std::size_t n, std::uint64_t seed);

// Splits whole groups: about test_fraction of the groups (at least one when there are two or more)
// go to test, chosen by a deterministic shuffle from seed. Returns group -> split.
std::map<std::string, Split> split_by_group(const std::vector<DatasetItem>& items, double test_fraction, std::uint64_t seed);

Result<DatasetManifest> parse_dataset(std::string_view json_text, const std::string& source);
Result<DatasetManifest> read_dataset(const std::filesystem::path& path);
Result<std::string> format_dataset(const DatasetManifest& d);
Status write_dataset(const std::filesystem::path& path, const DatasetManifest& d);

}  // namespace avateer::schema
