// avateer-track --dump-landmarks: one line per frame,
//     frame found x0 y0 ... x67 y67
// the 68 correspondence vertices of the landmarks as published (after the filter, unless
// --no-filter), 0-based pixels (x right, y down), `found` 0 or 1 and no points when it is 0.
// Numbers are written with 3 decimals. The file is written to "<path>.tmp" and renamed at finish()
// (a run stopped early leaves no half file at <path>).
#pragma once

#include <filesystem>
#include <fstream>

#include "avateer/data_schema/result.h"
#include "avateer/tracker/face_tracker.h"

namespace avateer::apps {

class LandmarkDump {
 public:
  static Result<LandmarkDump> create(const std::filesystem::path& path);
  Status write(const tracker::TrackedFace& face);
  Status finish();

 private:
  std::filesystem::path path_, temp_;
  std::ofstream out_;
};

}  // namespace avateer::apps
