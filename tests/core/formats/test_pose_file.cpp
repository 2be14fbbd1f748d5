// The pose file: written with its extra fields (what `geomatch ik` records), read back against
// the hand, and refused for another hand or a degenerate rotation.
#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/data/catalog.h"
#include "core/formats/pose_file.h"
#include "core/hand/kinematics.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

TEST(PoseFile, RoundTripsWithExtraFieldsAndChecksTheHand) {
  TempDir dir;
  const HandModel hand = LoadHand("gripper2", std::nullopt);
  const Eigen::VectorXd q = RestPose(hand);
  WritePose(dir / "p.json", hand.name(), q, {{"object", "box"}, {"ik", {{"max_error_m", 0.001}}}});
  const nlohmann::json j = ReadJsonFile(dir / "p.json");
  EXPECT_EQ(j.at("object"), "box");
  EXPECT_EQ(j.at("ik").at("max_error_m"), 0.001);
  EXPECT_TRUE(ReadPose(dir / "p.json", hand).isApprox(q, 0));

  const HandModel other = LoadHand("gripper3", std::nullopt);
  EXPECT_THROW(ReadPose(dir / "p.json", other), Error);
  Eigen::VectorXd flat = q;
  flat.segment<3>(kPoseRotation).setZero();
  WritePose(dir / "flat.json", hand, flat);
  try {
    ReadPose(dir / "flat.json", hand);
    ADD_FAILURE() << "a zero rotation column was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has a column of length 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace geomatch
