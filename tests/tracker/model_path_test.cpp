// Where avateer-track looks for a trained face model without --model (tracker/model_path.h).
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "avateer/tracker/model_path.h"

namespace avateer::tracker {
namespace {

// Sets (or unsets) an environment variable for one scope, restoring it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ModelPath, TheEnvironmentVariableWins) {
  ScopedEnv m(kFaceModelEnv, "/models/mine.avtm"), x("XDG_DATA_HOME", "/xdg"), h("HOME", "/home/u");
  EXPECT_EQ(default_face_model_path(), std::filesystem::path("/models/mine.avtm"));
}

TEST(ModelPath, ThenXdgDataHomeThenHome) {
  ScopedEnv m(kFaceModelEnv, ""), x("XDG_DATA_HOME", "/xdg"), h("HOME", "/home/u");
  EXPECT_EQ(default_face_model_path(), std::filesystem::path("/xdg/avateer/face.avtm"));
  {
    ScopedEnv relative("XDG_DATA_HOME", "relative/dir");  // the XDG spec ignores relative paths
    EXPECT_EQ(default_face_model_path(), std::filesystem::path("/home/u/.local/share/avateer/face.avtm"));
  }
  ScopedEnv none("XDG_DATA_HOME", nullptr);
  EXPECT_EQ(default_face_model_path(), std::filesystem::path("/home/u/.local/share/avateer/face.avtm"));
  ScopedEnv no_home("HOME", nullptr);
  EXPECT_TRUE(default_face_model_path().empty());
}

}  // namespace
}  // namespace avateer::tracker
