#pragma once
// Inference (docs/PROTOCOL.md, "Inference and decoding"): encode object and hand once; keypoint 0 takes the object
// vertex of rank k by P_F(., 0) for each k asked for; keypoints 1..5 take the arg-max of their
// AR module given the contacts chosen before; a contact is flagged when its probability is at
// least 0.5. Also returns the likelihood maps the inspector draws.
//
// With a KeypointReach, each AR step takes the arg-max over the vertices the hand can reach
// given the contacts already chosen (within keypoint reach of every earlier contact at least
// `reach_from_probability` likely, give or take `reach_slack`); a step where no vertex
// qualifies falls back to the plain arg-max. The probabilities and marginals stay the
// network's own.
//
// With `candidates` C > 1, each rank gets C contact chains that share keypoint 0: the first is
// the arg-max chain above, the others draw each AR step from the step's vertices in proportion to
// their probability (seeded; among the `sample_top` most likely only, when it is above 0). The
// caller picks one, e.g. the chain that touches the object best (predict --candidates). With
// `sample_first`, chain 0 draws like the others.
//
// With `spread` s > 0, each AR step scores a vertex by its logit minus s times the one-sidedness
// the chain would have with it: the length of the mean of the unit vectors from the cloud's
// centroid to the chain's contacts (0: all around the object, 1: all on one side). The arg-max
// and the draws use that score; the probabilities, flags and marginals stay the network's own.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/hand/keypoint_reach.h"
#include "core/ik/pose_step.h"
#include "core/model/net_inputs.h"

namespace geomatch {

struct PredictedGrasp {
  int rank = 0;                                       // of keypoint 0's vertex by P_F(., 0)
  int candidate = 0;                                  // 0: the arg-max chain; >0: a sampled one
  std::array<int, kNumKeypoints> vertex{};            // chosen object vertex per keypoint
  std::array<double, kNumKeypoints> probability{};    // sigmoid of the chosen vertex's logit
  std::array<bool, kNumKeypoints> flag{};             // probability >= kContactProbability
  Eigen::Matrix<double, kNumKeypoints, 3> contacts, normals;  // object frame
  std::vector<Eigen::VectorXf> marginals;             // 5 x N: sigmoid of M_1..M_5 at this grasp's steps
  int reach_fallbacks = 0;                            // AR steps where no vertex was within reach
};

struct Prediction {
  Eigen::MatrixXf likelihood;  // N x 6: sigmoid(P_F)
  std::vector<PredictedGrasp> grasps;  // rank-major: ranks x candidates
  double seconds = 0;          // network time
};

// A chosen vertex is flagged as a contact at this probability or above (docs/PROTOCOL.md, "Inference and decoding" 3).
constexpr double kContactProbability = 0.5;

struct PredictOptions {
  const KeypointReach* reach = nullptr;  // none: the paper's plain arg-max
  double reach_slack = 0.01;             // metres
  double reach_from_probability = kContactProbability;  // earlier contacts this likely constrain the next
  int candidates = 1;                    // contact chains per rank (>= 1)
  int sample_top = 0;                    // sampled chains draw among this many vertices per step (0: all)
  bool sample_first = false;             // chain 0 draws too (no arg-max chain): every try a sample
  double spread = 0;                     // weight of the one-sidedness penalty on the AR steps' logits
  uint64_t seed = 0;                     // of the sampled chains
};

Prediction PredictContacts(GeoMatchNet& net, const NetHand& hand, const NetObject& object, const std::vector<int>& ranks,
                           const PredictOptions& options = {});

// The pose step's input (core/ik/pose_step.h) for a prediction made with `candidates` chains per
// rank: one list of chains per rank, in rank order; a keypoint weighs 1 in IK where its contact
// is flagged, else `unflagged_weight`.
std::vector<std::vector<ContactChain>> PoseStepChains(const Prediction& p, int candidates, double unflagged_weight);

}  // namespace geomatch
