#pragma once
// How well the network's maps find the true contacts (docs/PROTOCOL.md, "Metrics"): precision and
// recall of P_F, top-1 errors and ranks of P_F and of the AR modules, on a set of samples.
#include <cstdint>
#include <vector>

#include "core/model/training_set.h"

namespace geomatch {

struct EpochMetrics {
  int epoch = 0;
  double train_loss = 0, val_loss = 0;
  double precision = 0, recall = 0;   // of P_F >= 0.5 against the contact map, validation
  double top1_error = 0;              // m: argmax P_F vertex to the true contact, keypoints in contact
  double random_top1_error = 0;       // m: the same for a uniformly random vertex (baseline)
  // Rank of the true contact vertex among the N, as a fraction of the others scored above it
  // (0: the best scored, 0.5: chance). Unlike the top-1 error it is fair to a map with several
  // modes, which P_F must have: it sees the object and hand, never the grasp.
  double rank = 0;
  // The AR modules M_1..M_5 with teacher forcing (the true earlier contacts), keypoints in
  // contact: the arg-max vertex's distance to the true contact and the true vertex's rank.
  double ar_top1_error = 0, ar_rank = 0;
  double seconds = 0;
};
// A rank as EpochMetrics::rank counts it: `above` of the other n - 1 vertices scored higher.
inline double RankFraction(int64_t above, int64_t n) {
  return n > 1 ? static_cast<double>(above) / static_cast<double>(n - 1) : 0;
}
// Validation metrics of `net` on samples `indices` (no gradients, no augmentation).
EpochMetrics ContactMetrics(GeoMatchNet& net, const TrainingSet& set, const std::vector<int>& indices, int batch);

}  // namespace geomatch
