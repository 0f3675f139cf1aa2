#include "avateer/trainer/folds.h"

#include <algorithm>
#include <map>
#include <utility>

namespace avateer::trainer {

std::string fold_group_of(const std::filesystem::path& image) {
  std::string stem = image.stem().string();
  if (stem.size() > 5 && stem.ends_with("_flip")) stem.resize(stem.size() - 5);  // a mirror joins its original
  const std::filesystem::path folder = image.parent_path();
  const auto us = stem.rfind('_');
  const std::string name = (us == std::string::npos || us == 0) ? stem : stem.substr(0, us);
  return (folder / name).generic_string();
}

std::vector<std::string> groups_of(const schema::DatasetManifest& d) {
  std::vector<std::string> out;
  out.reserve(d.items.size());
  for (const schema::DatasetItem& it : d.items) out.push_back(it.group);
  return out;
}

Result<std::vector<int>> assign_folds(const std::vector<std::string>& groups, int k, std::uint64_t seed) {
  if (k < 2) return Error(ErrorKind::kInvalid, "assign_folds", "k", "expected at least 2 folds, found " + std::to_string(k));
  std::map<std::string, int> size;  // sorted by name
  for (const std::string& g : groups) ++size[g];
  if (static_cast<int>(size.size()) < k) {
    return Error(ErrorKind::kInvalid, "assign_folds", "k",
                 std::to_string(k) + " folds need at least " + std::to_string(k) + " groups, found " + std::to_string(size.size()) + " groups in " +
                     std::to_string(groups.size()) + " items");
  }
  const std::vector<std::pair<std::string, int>> sorted(size.begin(), size.end());
  std::vector<std::pair<std::string, int>> order;
  for (std::size_t i : schema::seeded_permutation(sorted.size(), seed)) order.push_back(sorted[i]);  // as schema::split_by_group
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.second > b.second; });

  std::vector<int> load(static_cast<std::size_t>(k), 0);
  std::map<std::string, int> fold_of;
  for (const auto& [name, count] : order) {
    const auto emptiest = std::min_element(load.begin(), load.end());  // first minimum: lowest index
    fold_of[name] = static_cast<int>(emptiest - load.begin());
    *emptiest += count;
  }
  std::vector<int> out;
  out.reserve(groups.size());
  for (const std::string& g : groups) out.push_back(fold_of.at(g));
  return out;
}

std::vector<int> items_in_fold(const std::vector<int>& folds, int fold) {
  std::vector<int> out;
  for (std::size_t i = 0; i < folds.size(); ++i) {
    if (folds[i] == fold) out.push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<int> items_not_in_fold(const std::vector<int>& folds, int fold) {
  std::vector<int> out;
  for (std::size_t i = 0; i < folds.size(); ++i) {
    if (folds[i] != fold) out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace avateer::trainer
