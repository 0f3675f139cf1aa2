// trainer/folds.h on the real file list of ../shared/data/faces68 (label: data).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "avateer/trainer/folds.h"
#include "avateer/trainer/import_ibug.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

TEST(FoldsData, SevenFoldsOfFaces68) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  auto d = import_ibug_folder(root, root);
  ASSERT_TRUE(d) << d.error().message();
  ASSERT_EQ(d->items.size(), 21u);
  std::vector<std::string> groups;
  for (const auto& it : d->items) groups.push_back(fold_group_of(it.image));
  // 11 HELEN photos, clips 001 and 401 of 300-VW, and the six lfpw/image_* as one group.
  EXPECT_EQ(std::set<std::string>(groups.begin(), groups.end()).size(), 14u);
  EXPECT_EQ(std::count(groups.begin(), groups.end(), "lfpw/image"), 6);
  EXPECT_EQ(std::count(groups.begin(), groups.end(), "300vw/001"), 2);

  auto f = assign_folds(groups, 7, 1);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(*f, *assign_folds(groups, 7, 1));
  std::map<std::string, std::set<int>> folds_of_group;
  std::vector<int> load(7, 0);
  for (std::size_t i = 0; i < groups.size(); ++i) {
    folds_of_group[groups[i]].insert((*f)[i]);
    ++load[static_cast<std::size_t>((*f)[i])];
  }
  for (const auto& [g, folds] : folds_of_group) EXPECT_EQ(folds.size(), 1u) << g << " is split";
  // The lfpw group (6) fills one fold; the other 15 items spread as 3 3 3 2 2 2.
  std::sort(load.begin(), load.end());
  EXPECT_EQ(load, (std::vector<int>{2, 2, 2, 3, 3, 3, 6}));
}

// The one assignment of faces68-large (its crops.csv): 5 folds, every source photo in one fold,
// deterministic, and balanced up to the largest photo.
TEST(FoldsData, FiveFoldsOfFaces68LargeBySourcePhoto) {
  AVATEER_REQUIRE_DATA(root, "faces68-large");
  std::vector<FoldItem> items;
  for (const char* folder : {"afw", "helen_train"}) {
    std::vector<std::filesystem::path> images;
    for (const auto& e : std::filesystem::directory_iterator(root / folder)) {
      if (e.path().extension() == ".jpg") images.push_back(e.path());
    }
    std::sort(images.begin(), images.end());
    for (const auto& p : images) {
      const std::string name = std::string(folder) + "/" + p.filename().string();
      items.push_back({p, {}, name, fold_group_of(name)});
    }
  }
  ASSERT_EQ(items.size(), 1166u);
  auto plan = assign_dataset_folds(items, 5, 1);
  ASSERT_TRUE(plan) << plan.error().message();
  EXPECT_EQ(plan->from_crops, 1166);
  ASSERT_EQ(plan->crops_csv.size(), 1u);
  std::map<std::string, std::set<int>> folds_of_photo;
  std::set<std::string> afw_photos;
  std::vector<int> load(5, 0);
  for (std::size_t i = 0; i < items.size(); ++i) {
    folds_of_photo[plan->group[i]].insert(plan->fold[i]);
    if (plan->group[i].starts_with("afw/")) afw_photos.insert(plan->group[i]);
    ++load[static_cast<std::size_t>(plan->fold[i])];
    EXPECT_EQ(plan->name[i], items[i].name);
  }
  EXPECT_EQ(afw_photos.size(), 174u) << "the README: 296 AFW faces from 174 photos";
  for (const auto& [photo, folds] : folds_of_photo) EXPECT_EQ(folds.size(), 1u) << photo << " straddles folds";
  std::sort(load.begin(), load.end());
  EXPECT_LE(load.back() - load.front(), 17) << "balanced up to the largest photo's faces";
  EXPECT_EQ(assign_dataset_folds(items, 5, 1)->fold, plan->fold);
}

}  // namespace
}  // namespace avateer::trainer
