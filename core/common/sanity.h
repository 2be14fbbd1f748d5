#pragma once
// What numbers read from a user's file must be before anything computes with them, said once:
// finite, and coordinates within kMaxCoordinate metres of the origin (1e300 passes isfinite but
// overflows every squared distance). Loaders throw geomatch::Error naming the file when not.
#include <cmath>

namespace geomatch {

inline constexpr double kMaxCoordinate = 1e4;  // m: no hand or object is 10 km from its frame
inline constexpr double kMaxJointValue = 1e3;  // rad or m: 160 turns of a continuous joint, 1 km of travel

inline bool SaneCoordinate(double x) { return std::isfinite(x) && std::abs(x) <= kMaxCoordinate; }

template <class Matrix>
bool SaneCoordinates(const Matrix& m) {
  return m.allFinite() && (m.size() == 0 || m.cwiseAbs().maxCoeff() <= kMaxCoordinate);
}

}  // namespace geomatch
