// trainer/folds.h: the file-name group rule and the greedy assignment of whole groups to folds.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "avateer/trainer/folds.h"

namespace avateer::trainer {
namespace {

TEST(Folds, GroupIsTheNameUpToItsLastUnderscore) {
  EXPECT_EQ(fold_group_of("helen/18489332_4.jpg"), "helen/18489332");
  EXPECT_EQ(fold_group_of("300vw/001_000006.jpg"), "300vw/001");
  EXPECT_EQ(fold_group_of("300vw/001_000009.jpg"), "300vw/001");
  EXPECT_EQ(fold_group_of("lfpw/image_0001.png"), "lfpw/image");
  EXPECT_EQ(fold_group_of("lfpw/image_0010.png"), "lfpw/image");
  EXPECT_EQ(fold_group_of("helen/SAN_test_1.jpg"), "helen/SAN_test");
  EXPECT_EQ(fold_group_of("a/b/clip_7_000001.png"), "a/b/clip_7");
  EXPECT_EQ(fold_group_of("photo.jpg"), "photo");  // no underscore: its own group
  EXPECT_EQ(fold_group_of("x/_1.jpg"), "x/_1");    // only a leading underscore: its own group
}

TEST(Folds, ManifestGroupsAreTheItemsGroups) {
  schema::DatasetManifest d;
  d.items = {{"a_1.jpg", "a_1.pts", 0, "clipA"}, {"b.jpg", "b.pts", 0, "b"}};
  EXPECT_EQ(groups_of(d), (std::vector<std::string>{"clipA", "b"}));
}

TEST(Folds, RefusesTooFewFoldsOrGroups) {
  EXPECT_FALSE(assign_folds({"a", "b"}, 1, 1));
  auto r = assign_folds({"a", "a", "b"}, 3, 1);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
  EXPECT_NE(r.error().what().find("found 2 groups"), std::string::npos) << r.error().message();
}

TEST(Folds, LargestGroupFirstThenTheEmptiestFold) {
  // Sizes a:3 b:1 c:1 d:1, k = 2. a goes first (largest) to fold 0; each single then goes to the
  // emptiest fold, which is fold 1 every time (loads 0, 1, 2 against 3). Whatever the seed.
  const std::vector<std::string> g = {"b", "a", "c", "a", "d", "a"};
  for (std::uint64_t seed : {1u, 2u, 3u, 99u}) {
    auto f = assign_folds(g, 2, seed);
    ASSERT_TRUE(f) << f.error().message();
    EXPECT_EQ(*f, (std::vector<int>{1, 0, 1, 0, 1, 0})) << "seed " << seed;
  }
  EXPECT_EQ(items_in_fold({1, 0, 1, 0, 1, 0}, 0), (std::vector<int>{1, 3, 5}));
  EXPECT_EQ(items_not_in_fold({1, 0, 1, 0, 1, 0}, 0), (std::vector<int>{0, 2, 4}));
}

TEST(Folds, DeterministicWholeGroupsBalancedAndOrderFree) {
  std::mt19937 rng(5);
  std::vector<std::string> groups;
  for (int g = 0; g < 40; ++g) {
    const int size = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < size; ++i) groups.push_back("g" + std::to_string(g));
  }
  const int k = 5;
  auto a = assign_folds(groups, k, 7);
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(*a, *assign_folds(groups, k, 7));
  std::map<std::string, std::set<int>> folds_of_group;
  std::vector<int> load(k, 0);
  for (std::size_t i = 0; i < groups.size(); ++i) {
    folds_of_group[groups[i]].insert((*a)[i]);
    ++load[static_cast<std::size_t>((*a)[i])];
  }
  for (const auto& [g, f] : folds_of_group) EXPECT_EQ(f.size(), 1u) << g;
  // Greedy largest-first: the loads differ by at most the largest group (4).
  EXPECT_LE(*std::max_element(load.begin(), load.end()) - *std::min_element(load.begin(), load.end()), 4);
  EXPECT_GT(*std::min_element(load.begin(), load.end()), 0);

  // The order of the items does not matter, only the groups.
  std::vector<std::size_t> perm(groups.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<std::string> shuffled;
  for (std::size_t i : perm) shuffled.push_back(groups[i]);
  auto b = assign_folds(shuffled, k, 7);
  ASSERT_TRUE(b);
  for (std::size_t j = 0; j < perm.size(); ++j) EXPECT_EQ((*b)[j], (*a)[perm[j]]);

  // Another seed deals the equal-sized groups differently.
  EXPECT_NE(*a, *assign_folds(groups, k, 8));
}

}  // namespace
}  // namespace avateer::trainer
