// trainer/folds.h on the real file list of ../shared/data/faces68 (label: data).
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace avateer::trainer
