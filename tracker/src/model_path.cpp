// The default trained face model's path (model_path.h).
#include "avateer/tracker/model_path.h"

#include <cstdlib>
#include <string>

namespace avateer::tracker {

std::filesystem::path default_face_model_path() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
  };
  if (const std::string m = env(kFaceModelEnv); !m.empty()) return m;
  if (const std::string x = env("XDG_DATA_HOME"); !x.empty() && std::filesystem::path(x).is_absolute()) {
    return std::filesystem::path(x) / "avateer" / "face.avtm";
  }
  if (const std::string h = env("HOME"); !h.empty()) return std::filesystem::path(h) / ".local" / "share" / "avateer" / "face.avtm";
  return {};
}

}  // namespace avateer::tracker
