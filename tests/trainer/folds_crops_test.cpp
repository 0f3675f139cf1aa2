// trainer/folds.h: crops.csv source photos and the one fold assignment of a dataset
// (assign_dataset_folds), on crops.csv files written in a scratch folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include "avateer/trainer/folds.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHeader = "folder,stem,src_w,src_h,crop_left,crop_top,crop_side,out_side,scale,padded\n";

std::string row(const std::string& folder, const std::string& stem) { return folder + "," + stem + ",640,480,1,2,300,300,1.0,0\n"; }

// A dataset of crops: photo p<i> has sizes[i] crops "p<i>_<k>" in folder "a" (and "b" for i odd).
struct CropsDataset {
  std::string csv = kHeader;
  std::vector<FoldItem> items;
};

CropsDataset make_dataset(const fs::path& root, const std::vector<int>& sizes) {
  CropsDataset d;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const std::string folder = i % 2 ? "b" : "a";
    for (int k = 1; k <= sizes[i]; ++k) {
      const std::string stem = "p" + std::to_string(i) + "_" + std::to_string(k);
      d.csv += row(folder, stem);
      // The fallback group deliberately differs from the source photo: the csv must win.
      d.items.push_back({root / folder / (stem + ".jpg"), {}, folder + "/" + stem + ".jpg", "fallback/" + stem});
    }
  }
  std::ofstream(root / kCropsCsvName) << d.csv;
  return d;
}

TEST(CropsCsv, ParsesRowsAndNamesTheSourcePhoto) {
  auto r = parse_crops_csv(std::string(kHeader) + row("afw", "111076519_2") + "\r\n" + row("helen_train", "100040721_1"), "c.csv");
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0], (CropRow{"afw", "111076519_2", "afw/111076519"}));
  EXPECT_EQ((*r)[1].source_photo, "helen_train/100040721");
  auto bare = parse_crops_csv("stem,folder\nphoto,x\n", "c.csv");  // any column order, a stem without '_'
  ASSERT_TRUE(bare) << bare.error().message();
  EXPECT_EQ((*bare)[0].source_photo, "x/photo");
}

TEST(CropsCsv, MalformedFilesAreErrorsNamingTheLineAndColumn) {
  struct Case {
    std::string text, expect;
  };
  for (const Case& c : std::vector<Case>{{"", "no header"},
                                         {"folder,src_w\na,1\n", "no column \"stem\""},
                                         {std::string(kHeader) + "afw,1_1,640\n", "line 2"},
                                         {std::string(kHeader) + row("afw", "1_1") + row("afw", "1_1"), "listed twice"},
                                         {std::string(kHeader) + row("", "1_1"), "folder"},
                                         {std::string(kHeader) + "\n" + row("afw", ""), "line 3: stem"}}) {
    auto r = parse_crops_csv(c.text, "bad.csv");
    ASSERT_FALSE(r) << c.text;
    EXPECT_NE(r.error().message().find("bad.csv"), std::string::npos) << r.error().message();
    EXPECT_NE(r.error().message().find(c.expect), std::string::npos) << r.error().message();
  }
  testing::ScratchDir dir;
  auto missing = read_crops_csv(dir / "crops.csv");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("crops.csv"), std::string::npos);
}

TEST(DatasetFolds, CropsOfOneSourcePhotoShareAFoldDeterministically) {
  testing::ScratchDir dir;
  std::mt19937 rng(3);
  std::vector<int> sizes;
  for (int i = 0; i < 60; ++i) sizes.push_back(1 + static_cast<int>(rng() % 5));
  const CropsDataset d = make_dataset(dir.path(), sizes);
  auto plan = assign_dataset_folds(d.items, 5, 1);
  ASSERT_TRUE(plan) << plan.error().message();
  EXPECT_EQ(plan->from_crops, static_cast<int>(d.items.size()));
  ASSERT_EQ(plan->crops_csv.size(), 1u);
  EXPECT_EQ(plan->crops_csv[0].filename(), "crops.csv");
  std::map<std::string, std::set<int>> folds_of_photo;
  std::vector<int> load(5, 0);
  for (std::size_t i = 0; i < d.items.size(); ++i) {
    const std::string stem = d.items[i].image.stem().string();
    const std::string photo = d.items[i].image.parent_path().filename().string() + "/" + stem.substr(0, stem.rfind('_'));
    EXPECT_EQ(plan->group[i], photo);
    EXPECT_EQ(plan->name[i], d.items[i].name);
    folds_of_photo[photo].insert(plan->fold[i]);
    ++load[static_cast<std::size_t>(plan->fold[i])];
  }
  EXPECT_EQ(folds_of_photo.size(), 60u);
  for (const auto& [photo, folds] : folds_of_photo) EXPECT_EQ(folds.size(), 1u) << photo << " straddles folds";
  EXPECT_LE(*std::max_element(load.begin(), load.end()) - *std::min_element(load.begin(), load.end()), 5);

  // Deterministic, and the items' order does not matter.
  auto again = assign_dataset_folds(d.items, 5, 1);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->fold, plan->fold);
  std::vector<FoldItem> reversed(d.items.rbegin(), d.items.rend());
  auto rev = assign_dataset_folds(reversed, 5, 1);
  ASSERT_TRUE(rev);
  for (std::size_t i = 0; i < d.items.size(); ++i) EXPECT_EQ(rev->fold[d.items.size() - 1 - i], plan->fold[i]);
  // Another seed deals them otherwise.
  EXPECT_NE(assign_dataset_folds(d.items, 5, 2)->fold, plan->fold);

  // A face one program could not load does not move the others: the folds are the dataset's.
  std::vector<FoldItem> fewer = d.items;
  fewer.erase(fewer.begin() + 7);
  fewer.erase(fewer.begin() + 2);
  auto partial = assign_dataset_folds(fewer, 5, 1);
  ASSERT_TRUE(partial) << partial.error().message();
  for (std::size_t i = 0, j = 0; i < d.items.size(); ++i) {
    if (i == 2 || i == 7) continue;
    EXPECT_EQ(partial->fold[j++], plan->fold[i]) << d.items[i].name;
  }
}

TEST(DatasetFolds, MirrorsJoinTheirOriginalAndOtherDataFallsBack) {
  testing::ScratchDir dir;
  const CropsDataset d = make_dataset(dir.path(), {3, 1, 2, 1, 2, 1});
  std::vector<FoldItem> items = d.items;
  // A mirrored copy beside its original, and one written elsewhere that names its original.
  items.push_back({dir / "a/p0_2_flip.jpg", {}, "a/p0_2_flip.jpg", "fallback/x"});
  items.push_back({dir / "out/p2_1_flip.jpg", dir / "a/p2_1.jpg", "p2_1_flip.jpg", "fallback/y"});
  // Photos no crops.csv lists.
  for (int i = 0; i < 4; ++i) items.push_back({dir / "other" / ("q" + std::to_string(i) + ".jpg"), {}, "q.jpg", "other/q" + std::to_string(i)});
  auto plan = assign_dataset_folds(items, 3, 1);
  ASSERT_TRUE(plan) << plan.error().message();
  const std::size_t n = d.items.size();
  EXPECT_EQ(plan->group[n], "a/p0");
  EXPECT_EQ(plan->fold[n], plan->fold[1]) << "p0_2_flip with p0_2";
  EXPECT_EQ(plan->name[n], "a/p0_2_flip.jpg");
  EXPECT_EQ(plan->group[n + 1], "a/p2");
  EXPECT_EQ(plan->name[n + 1], "a/p2_1_flip.jpg");
  EXPECT_EQ(plan->from_crops, static_cast<int>(n + 2));
  EXPECT_EQ(plan->group[n + 2], "other/q0");
  EXPECT_EQ(plan->name[n + 2], "q.jpg");
}

TEST(DatasetFolds, RefusesEmptyFoldsAndMalformedTables) {
  testing::ScratchDir dir;
  const CropsDataset d = make_dataset(dir.path(), std::vector<int>(20, 1));
  // Two faces of a folder with 10 photos: 5 folds are made over all 10, so some fold gets none.
  auto few = assign_dataset_folds({d.items[0], d.items[2]}, 5, 1);
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().what().find("holds none of the 2 items"), std::string::npos) << few.error().message();
  std::ofstream(dir / kCropsCsvName) << kHeader << "a,p0_1\n";
  auto bad = assign_dataset_folds(d.items, 2, 1);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("crops.csv"), std::string::npos) << bad.error().message();
}

TEST(Folds, AMirrorJoinsItsOriginalsFileNameGroup) {
  EXPECT_EQ(fold_group_of("helen/18489332_4_flip.jpg"), "helen/18489332");
  EXPECT_EQ(fold_group_of("photo_flip.jpg"), "photo");
  EXPECT_EQ(fold_group_of("x/_flip.jpg"), "x/_flip");
}

}  // namespace
}  // namespace avateer::trainer
