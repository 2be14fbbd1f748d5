#include "app/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace geomatch::app {

std::string Clock(double seconds) {
  const int s = static_cast<int>(std::lround(seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%d:%02d", s / 60, s % 60);
  return text;
}

Progress::Progress(std::string label, int total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), tty_(isatty(2)),
      start_(std::chrono::steady_clock::now()) {}

void Progress::Update(int done, const std::string& detail) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int percent = total_ ? 100 * done / total_ : 100;
  if (!tty_ && (percent < next_percent_ || done == last_done_) && done < total_) return;
  if (done >= total_ && last_done_ >= total_) return;  // the end is reported once
  last_done_ = done;
  next_percent_ = percent + 10;
  const double eta = done ? elapsed / done * (total_ - done) : 0;
  constexpr int kWidth = 30;
  const int bar = total_ ? std::min(kWidth, kWidth * done / total_) : kWidth;
  std::fprintf(stderr, "%s%s [%s%s] %d/%d %s%s%s, %s elapsed, ETA %s%s", tty_ ? "\r" : "", label_.c_str(),
               std::string(bar, '#').c_str(), std::string(kWidth - bar, '.').c_str(), done, total_, unit_.c_str(),
               detail.empty() ? "" : ", ", detail.c_str(), Clock(elapsed).c_str(), Clock(eta).c_str(),
               tty_ ? "\033[K" : "\n");
  if (tty_ && done >= total_) std::fprintf(stderr, "\n");
}

}  // namespace geomatch::app
