#pragma once
// Inference (PROTOCOL.md "Inference"): encode object and hand once; keypoint 0 takes the object
// vertex of rank k by P_F(., 0) for each k asked for; keypoints 1..5 take the arg-max of their
// AR module given the contacts chosen before; a contact is flagged when its probability is at
// least 0.5. Also returns the likelihood maps the inspector draws.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/model/training.h"

namespace geomatch {

struct PredictedGrasp {
  int rank = 0;                                       // of keypoint 0's vertex by P_F(., 0)
  std::array<int, kNumKeypoints> vertex{};            // chosen object vertex per keypoint
  std::array<double, kNumKeypoints> probability{};    // sigmoid of the chosen vertex's logit
  std::array<bool, kNumKeypoints> flag{};             // probability >= 0.5
  Eigen::Matrix<double, kNumKeypoints, 3> contacts, normals;  // object frame
  std::vector<Eigen::VectorXf> marginals;             // 5 x N: sigmoid of M_1..M_5 at this grasp's steps
};

struct Prediction {
  Eigen::MatrixXf likelihood;  // N x 6: sigmoid(P_F)
  std::vector<PredictedGrasp> grasps;
  double seconds = 0;          // network time
};

Prediction PredictContacts(GeoMatchNet& net, const NetHand& hand, const NetObject& object, const std::vector<int>& ranks);

}  // namespace geomatch
