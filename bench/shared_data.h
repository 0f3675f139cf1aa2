// bench/shared_data.h — where the benches find ../shared/data: $AVATEER_SHARED_DATA when it is set
// and not empty, else the build's AVATEER_DEFAULT_SHARED_DATA (each bench target defines it, from
// the CMake cache's AVATEER_SHARED_DATA). A bench whose data is missing says which path and exits 0.
#pragma once

#include <cstdlib>
#include <filesystem>

#ifndef AVATEER_DEFAULT_SHARED_DATA
#error "AVATEER_DEFAULT_SHARED_DATA must be defined by the bench's target (bench/CMakeLists.txt)"
#endif

namespace avateer::bench {

inline std::filesystem::path shared_data_root() {
  if (const char* env = std::getenv("AVATEER_SHARED_DATA"); env && *env) return env;
  return AVATEER_DEFAULT_SHARED_DATA;
}

}  // namespace avateer::bench
