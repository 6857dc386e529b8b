#include "app/progress.hpp"

#include <unistd.h>

namespace impulse::app {

Progress::Progress(long total, bool quiet)
    : total_(total), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

void Progress::update(long done) {
  if (quiet_ || total_ <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
  if (tty_) {
    if (done < total_ && std::chrono::duration<double>(now - last_draw_).count() < 0.1) return;
    last_draw_ = now;
    const int width = 30, filled = int(width * done / total_);
    std::fprintf(stderr, "\r[%.*s%*s] %ld/%ld steps  %.1f steps/s  ETA %.0f s   ", filled,
                 "##############################", width - filled, "", done, total_, rate, eta);
    std::fflush(stderr);
  } else {
    const int decile = int(10 * done / total_);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%3d%%  %ld/%ld steps  %.1f steps/s  ETA %.0f s\n", 10 * decile, done,
                 total_, rate, eta);
  }
}

void Progress::finish() {
  if (!quiet_ && tty_) std::fprintf(stderr, "\n");
}

}  // namespace impulse::app
