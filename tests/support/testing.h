// Test support shared by every test folder: where the real data is, scratch folders.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace avateer::testing {

// The shared real-data folder: $AVATEER_SHARED_DATA, or the build's AVATEER_SHARED_DATA
// (../shared/data beside the repository by default).
std::filesystem::path shared_data_root();

// shared_data_root() / relative, or an empty path when it does not exist.
std::filesystem::path shared_data(const std::string& relative);

// The repository's root: $AVATEER_SOURCE_DIR, or the source folder of this build.
std::filesystem::path source_root();

// A fresh, empty folder for one test, removed when the object dies.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace avateer::testing

// Declares `var` as the path of a shared-data file or folder, or skips the test with a message
// naming the missing path.
#define AVATEER_REQUIRE_DATA(var, relative)                                                                   \
  const std::filesystem::path var = ::avateer::testing::shared_data(relative);                                \
  if (var.empty()) {                                                                                          \
    GTEST_SKIP() << "shared data missing: " << (::avateer::testing::shared_data_root() / (relative)).string() \
                 << " (tests that need ../shared/data skip without it)";                                      \
  }
