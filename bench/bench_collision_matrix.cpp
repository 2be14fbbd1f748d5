// How stable the self-collision matrix is (issue 47): for each hand, the matrix under several
// seeds, with the samples its stopping rule took, the median seconds, and the pairs whose class
// differs between seeds (with the share of samples they collided in: pairs near "never" or near the
// 95% line of "always" are the ones a seed can flip). Run:
//   GEOMATCH_DATA=../shared/data/gendexgrasp build/bench/bench_collision_matrix [seeds=5] [hand...]
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "core/common/data_paths.h"
#include "core/data/catalog.h"
#include "core/synth/collision_matrix.h"

namespace geomatch {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int Run(int argc, char** argv) {
  const int seeds = argc > 1 ? std::stoi(argv[1]) : 5;
  std::vector<std::string> hands;
  for (int i = 2; i < argc; ++i) hands.push_back(argv[i]);
  if (hands.empty())
    hands = {"gripper2", "gripper3", "fourbar_gripper", "parallel_flip", "quadhand"};
  const DataRoot data = DataDir("");
  std::printf("%-18s %6s %16s %10s %8s  %s\n", "hand", "pairs", "samples", "median s", "differ",
              "pairs that differ");
  for (const std::string& name : hands) {
    const HandModel hand = LoadHand(name, data);
    const HandCollision spheres = MakeSelfCollisionSpheres(hand);
    std::vector<CollisionMatrix> runs;
    int lo = 1 << 30, hi = 0;
    std::vector<double> seconds;
    for (int s = 0; s < seeds; ++s) {
      CollisionMatrixSettings settings;
      settings.seed += s;
      runs.push_back(ComputeCollisionMatrix(hand, spheres, settings));
      lo = std::min(lo, runs.back().samples);
      hi = std::max(hi, runs.back().samples);
      seconds.push_back(runs.back().seconds);
    }
    std::string differ;
    int count = 0;
    for (size_t p = 0; p < runs[0].pairs.size(); ++p) {
      std::map<std::string, int> classes;
      double fraction = 0;
      for (const CollisionMatrix& m : runs) {
        ++classes[CollisionReasonName(m.pairs[p].reason)];
        fraction = std::max(fraction, m.pairs[p].fraction);
      }
      if (classes.size() == 1) continue;
      ++count;
      char item[200];
      std::snprintf(item, sizeof item, "%s%s/%s (up to %.2f%%)", differ.empty() ? "" : ", ",
                    hand.links()[runs[0].pairs[p].a].name.c_str(),
                    hand.links()[runs[0].pairs[p].b].name.c_str(), 100 * fraction);
      differ += item;
    }
    std::printf("%-18s %6zu %7d-%-8d %10.3f %8d  %s\n", name.c_str(), runs[0].pairs.size(), lo, hi,
                Median(seconds), count, differ.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace geomatch

int main(int argc, char** argv) {
  try {
    return geomatch::Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_collision_matrix: error: " << e.what() << "\n";
    return 1;
  }
}
