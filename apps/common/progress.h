// A progress bar on stderr for the programs: "\r<label> [#####.....] 12/36" redrawn in place on a
// terminal; on a pipe or file, one line at each tenth of the way (so logs stay short).
#pragma once

#include <string>

namespace avateer::apps {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  // `total` < 0: unknown (a count only).
  void update(int done, int total);
  // Ends the line (once).
  void finish();
  ~ProgressBar();

 private:
  std::string label_;
  bool tty_ = false;
  int last_tenth_ = -1;
  bool open_ = false;
};

}  // namespace avateer::apps
