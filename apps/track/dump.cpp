// LandmarkDump (dump.h).
#include "track/dump.h"

#include <cstdio>
#include <string>

namespace avateer::apps {

Result<LandmarkDump> LandmarkDump::create(const std::filesystem::path& path) {
  LandmarkDump d;
  d.path_ = path;
  d.temp_ = path;
  d.temp_ += ".tmp";
  d.out_.open(d.temp_, std::ios::binary | std::ios::trunc);
  if (!d.out_) return Error(ErrorKind::kIo, path.string(), "", "cannot write the landmark dump");
  return d;
}

Status LandmarkDump::write(const tracker::TrackedFace& face) {
  std::string line = std::to_string(face.index) + (face.found ? " 1" : " 0");
  if (face.found) {
    char buf[64];
    for (Eigen::Index k = 0; k < face.points68.rows(); ++k) {
      std::snprintf(buf, sizeof buf, " %.3f %.3f", face.points68(k, 0), face.points68(k, 1));
      line += buf;
    }
  }
  line += '\n';
  out_ << line;
  if (!out_) return Error(ErrorKind::kIo, path_.string(), "", "writing the landmark dump failed");
  return Ok{};
}

Status LandmarkDump::finish() {
  out_.close();
  if (!out_) return Error(ErrorKind::kIo, path_.string(), "", "writing the landmark dump failed");
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) return Error(ErrorKind::kIo, path_.string(), "", "cannot rename " + temp_.string() + ": " + ec.message());
  return Ok{};
}

}  // namespace avateer::apps
