#pragma once
#include <cstdint>

namespace geomatch {

// A 64-bit generator with a portable uniform [0, 1) draw (std:: distributions differ between
// standard libraries, which would break cross-machine determinism).
class Rng {
 public:
  explicit Rng(uint64_t seed);
  double Uniform();                 // [0, 1)
  double Normal();                  // standard normal (Box-Muller)
  uint64_t Next();
  int UniformInt(int n);            // [0, n)

 private:
  uint64_t state_[4];
};

}  // namespace geomatch
