// Closed linkages (issue 47): links that touch at rest across a mimic joint, and the warning
// when they tear apart as the hand closes.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/hand/hand_checks.h"
#include "core/hand/linkage_check.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

TEST(Linkage, ClosingSweepGoesFromTheLowerToTheUpperLimits) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const auto sweep = ClosingSweep(hand, 5);
  ASSERT_EQ(sweep.size(), 5u);
  EXPECT_TRUE(sweep.front().isApprox(hand.LowerLimits()));
  EXPECT_TRUE(sweep.back().isApprox(hand.UpperLimits()));
  EXPECT_TRUE(sweep[2].isApprox(0.5 * (hand.LowerLimits() + hand.UpperLimits())));
}

// The bundled four-bar closes without tearing: each pad touches its inner knuckle at rest and all
// the way, so hand-info has nothing to say about it.
TEST(Linkage, TheFourBarsPadsStayOnTheirInnerKnuckles) {
  const HandModel hand = LoadHand("fourbar_gripper", std::nullopt);
  const HandCheck check = CheckHand(hand, std::nullopt);
  ASSERT_EQ(check.linkages.size(), 2u);
  for (const LinkageGap& g : check.linkages) {
    EXPECT_NE(hand.links()[g.a].name.find("inner_finger"), std::string::npos);
    EXPECT_NE(hand.links()[g.b].name.find("inner_knuckle"), std::string::npos);
    EXPECT_LE(g.rest_gap, kLinkageTouch);
    EXPECT_LE(g.max_gap, kLinkageTear);
  }
  for (const std::string& w : check.warnings)
    EXPECT_EQ(w.find("separate by"), std::string::npos) << w;
}

// The same four-bar with one inner knuckle turning at 0.3 of its outer knuckle's angle: the loop
// tears open as the jaws open, and the warning names the links and how far.
TEST(Linkage, AWrongMultiplierTearsTheLinkageAndIsWarnedAbout) {
  testing::TempDir dir;
  const std::filesystem::path source = ResolveHand("fourbar_gripper", std::nullopt).urdf;
  std::ifstream in(source);
  std::stringstream xml;
  xml << in.rdbuf();
  std::string text = xml.str();
  const std::string knuckle = R"(<joint name="left_inner_knuckle_joint")";
  const size_t at = text.find(R"(multiplier="1")", text.find(knuckle));
  text.replace(at, 14, R"(multiplier="0.3")");
  std::filesystem::copy(source.parent_path() / "meshes", dir / "meshes");
  const HandModel hand = HandModel::Load(dir.Write("torn.urdf", text), "torn");
  const HandCheck check = CheckHand(hand, std::nullopt);
  std::string warning;
  for (const std::string& w : check.warnings) {
    if (w.find("separate by") != std::string::npos) warning = w;
  }
  EXPECT_NE(warning.find("links 'left_inner_finger' and 'left_inner_knuckle' touch at rest or in "
                         "the URDF's zero pose but separate by"),
            std::string::npos)
      << warning;
  double torn = 0;
  for (const LinkageGap& g : check.linkages) torn = std::max(torn, g.max_gap);
  EXPECT_GT(torn, 0.005);
}

}  // namespace
}  // namespace geomatch
