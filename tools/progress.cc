#include "tools/progress.h"

#include <unistd.h>

#include <cstdio>

namespace noisevo::cli {

Progress::Progress(std::string what, long total)
    : what_(std::move(what)),
      total_(total),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::Update(long done) {
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  // A terminal is redrawn ~10 times a second; a log gets a line every 10 s.
  if (done < total_ && since_last < (tty_ ? 0.1 : 10.0)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = done > 0 ? elapsed * (total_ - done) / done : 0.0;
  const double fraction = total_ > 0 ? static_cast<double>(done) / total_ : 1.0;
  if (tty_) {
    const int width = 30, filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%.*s%*s] %ld/%ld  %.0f s, ETA %.0f s ", what_.c_str(), filled,
                 "##############################", width - filled, "", done, total_, elapsed, eta);
  } else {
    std::fprintf(stderr, "%s: %ld/%ld (%.0f%%), %.0f s elapsed, ETA %.0f s\n", what_.c_str(), done, total_,
                 100.0 * fraction, elapsed, eta);
  }
  std::fflush(stderr);
}

void Progress::Finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace noisevo::cli
