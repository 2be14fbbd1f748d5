// ODE's revision-3 verdicts on a fixed sample, exactly as recorded before the engine seam
// (tests/fixtures/ode_rev3_sample.json): a refactor of core/sim that changes any number ODE
// computes for a grasp fails here. The sample is the bundled hands' synthesised grasps on the
// bundled objects, under both protocols, with QuickStep (gripper2, gripper3) and the direct
// solver of the coupled hands (fourbar_gripper, mimic_slider).
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

double Recorded(const nlohmann::json& v) {
  return v.is_null() ? std::numeric_limits<double>::infinity() : v.get<double>();
}

TEST(OdeVerdicts, TheRevision3SampleIsReproducedExactly) {
  std::ifstream in(std::string(GEOMATCH_SOURCE_DIR) + "/tests/fixtures/ode_rev3_sample.json");
  ASSERT_TRUE(in) << "missing fixture";
  const nlohmann::json sample = nlohmann::json::parse(in);
  std::map<std::string, HandModel> hands;
  std::map<std::string, SimHand> sim_hands;
  std::map<std::string, SimObject> objects;
  int checked = 0;
  for (const auto& g : sample.at("grasps")) {
    const std::string hand = g.at("hand"), object = g.at("object");
    if (!hands.count(hand)) {
      hands.emplace(hand, LoadHand(hand, std::nullopt));
      sim_hands.emplace(hand, PrepareSimHand(hands.at(hand)));
    }
    if (!objects.count(object)) {
      objects.emplace(object, MakeSimObject(object, LoadMesh(ResolveObject(object, std::nullopt))));
    }
    const std::vector<double> qv = g.at("q");
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(qv.data(), qv.size());
    for (const auto& [protocol, want] : g.at("expected").items()) {
      const ShakeResult r = RunShakeTest(sim_hands.at(hand), objects.at(object), q, ProtocolOptions(ParseProtocol(protocol)));
      const std::string what = hand + " on " + object + ", " + protocol + ", grasp " + std::to_string(checked / 2);
      EXPECT_EQ(r.success, want.at("success").get<bool>()) << what;
      EXPECT_EQ(r.blew_up, want.at("blew_up").get<bool>()) << what;
      EXPECT_EQ(r.failure, want.at("failure").get<std::string>()) << what;
      EXPECT_EQ(r.contacts_after_settle, want.at("contacts").get<int>()) << what;
      for (int k = 0; k < 6; ++k) EXPECT_EQ(r.displacement[k], Recorded(want.at("displacement_m").at(k))) << what << " " << k;
      EXPECT_EQ(r.initial_penetration, want.at("initial_penetration_m").get<double>()) << what;
      EXPECT_EQ(r.settle_displacement, want.at("settle_displacement_m").get<double>()) << what;
      EXPECT_EQ(r.settle_rotation, want.at("settle_rotation_rad").get<double>()) << what;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 36);
}

}  // namespace
}  // namespace geomatch
