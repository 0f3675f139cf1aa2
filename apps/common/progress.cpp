#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace avateer::apps {

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO) == 1) {}

void ProgressBar::update(int done, int total) {
  if (total <= 0) {
    if (tty_) std::fprintf(stderr, "\r%s %d", label_.c_str(), done);
    open_ = tty_;
    return;
  }
  const int width = 30;
  const int filled = done >= total ? width : width * done / total;
  const int tenth = done >= total ? 10 : 10 * done / total;
  if (tty_) {
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(width - filled), '.');
    std::fprintf(stderr, "\r%s [%s] %d/%d", label_.c_str(), bar.c_str(), done, total);
    open_ = true;
  } else if (tenth != last_tenth_) {
    std::fprintf(stderr, "%s %d/%d\n", label_.c_str(), done, total);
  }
  last_tenth_ = tenth;
}

void ProgressBar::finish() {
  if (open_) std::fputc('\n', stderr);
  open_ = false;
}

ProgressBar::~ProgressBar() { finish(); }

}  // namespace avateer::apps
