#pragma once
// A progress line on stderr for long batch work: a bar, counts, elapsed time and ETA. On a
// terminal it redraws in place; in a log (CI) it prints a line every 10%.
#include <chrono>
#include <string>

namespace geomatch::app {

class Progress {
 public:
  // `label` starts the line ("eval", "synth barrett"); `unit` names what is counted.
  Progress(std::string label, int total, std::string unit);
  // `detail` follows the counts ("12 held").
  void Update(int done, const std::string& detail = "");
  void SetTotal(int total) { total_ = total; }

 private:
  std::string label_, unit_;
  int total_;
  bool tty_;
  int next_percent_ = 0;
  int last_done_ = -1;
  std::chrono::steady_clock::time_point start_;
};

// m:ss
std::string Clock(double seconds);

}  // namespace geomatch::app
