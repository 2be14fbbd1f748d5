#include <gtest/gtest.h>

#include <regex>

#include "core/common/error.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/primitives.h"
#include "core/hand/hand_model.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

const char* kTwoLinkUrdf = R"(<?xml version="1.0"?>
<robot name="probe">
  <link name="base"><visual><geometry><mesh filename="MESH"/></geometry></visual></link>
  <link name="tip"><visual><geometry><sphere radius="0.01"/></geometry></visual></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="tip"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
)";

std::string WithMesh(const std::string& mesh) {
  return std::regex_replace(kTwoLinkUrdf, std::regex("MESH"), mesh);
}

void ExpectLoadError(const std::filesystem::path& urdf, const std::string& why) {
  try {
    HandModel::Load(urdf, "probe");
    ADD_FAILURE() << "no error for " << urdf;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(urdf.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(why), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

TEST(HandModel, LoadsMeshesRelativeToTheUrdfAndPrimitives) {
  TempDir dir;
  const auto urdf = dir.Write("probe.urdf", WithMesh("package://probe/meshes/base.stl"));
  std::filesystem::create_directories(dir / "meshes");
  WriteBinaryStl(dir / "meshes" / "base.stl", MakeBox({0.02, 0.02, 0.02}));
  const HandModel hand = HandModel::Load(urdf, "probe");
  ASSERT_EQ(hand.links().size(), 2u);
  EXPECT_EQ(hand.NumDof(), 1);
  EXPECT_EQ(hand.links()[0].visuals.at(0).mesh.NumFaces(), 12);
  EXPECT_EQ(hand.links()[1].visuals.at(0).source, "sphere");
  EXPECT_EQ(hand.joints()[0].lower, -1);
}

TEST(HandModel, MalformedUrdfIsOneLineNamingTheFile) {
  TempDir dir;
  std::string xml = WithMesh("x.stl");
  xml += "</robot>\n";  // duplicated closing tag
  ExpectLoadError(dir.Write("dup.urdf", xml), "malformed XML at line 9");
  ExpectLoadError(dir.Write("open.urdf", "<robot name=\"r\"><link name=\"a\">\n</robot>"),
                  "does not match <link>");
  ExpectLoadError(dir.Write("nolink.urdf", "<robot name=\"r\"></robot>"), "cannot parse URDF");
  ExpectLoadError(dir.Write("empty.urdf", "  \n"), "empty");
  ExpectLoadError(dir / "absent.urdf", "not found");
}

TEST(HandModel, MissingMeshIsNamed) {
  TempDir dir;
  ExpectLoadError(dir.Write("probe.urdf", WithMesh("meshes/nowhere.stl")), "nowhere.stl");
}

TEST(HandModel, EmptyAndNanMeshesAreNamed) {
  TempDir dir;
  dir.Write("empty.stl", "");
  ExpectLoadError(dir.Write("a.urdf", WithMesh("empty.stl")), "empty.stl");
  dir.Write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectLoadError(dir.Write("b.urdf", WithMesh("nan.obj")), "non-finite");
}

int CountTags(const std::filesystem::path& urdf, const std::string& tag) {
  std::ifstream in(urdf);
  const std::string xml((std::istreambuf_iterator<char>(in)), {});
  const std::regex re("<" + tag + R"(\s+name\s*=)");
  return static_cast<int>(std::distance(std::sregex_iterator(xml.begin(), xml.end(), re), {}));
}

TEST(HandModel, AllFiveDataHandsLoadWithTheirDofAndLinks) {
  GEOMATCH_REQUIRE_DATA(data);
  for (const auto& info : testing::kDataHands) {
    const HandModel hand = LoadHand(info.name, data);
    EXPECT_EQ(hand.NumDof(), info.dof) << info.name;
    EXPECT_EQ(static_cast<int>(hand.links().size()), CountTags(hand.urdf_path(), "link")) << info.name;
    int with_mesh = 0;
    for (const Link& link : hand.links()) with_mesh += !link.visuals.empty();
    EXPECT_GE(with_mesh, info.dof / 2) << info.name;
    for (int d = 0; d < hand.NumDof(); ++d) {
      EXPECT_LT(hand.LowerLimits()[d], hand.UpperLimits()[d]) << info.name << " dof " << d;
    }
  }
}

TEST(HandModel, JointOrderIsDepthFirstInDocumentOrder) {
  GEOMATCH_REQUIRE_DATA(data);
  const HandModel shadow = LoadHand("shadowhand", data);
  EXPECT_EQ(shadow.joints()[shadow.DofJoint(0)].name, "WRJ2");
  EXPECT_EQ(shadow.joints()[shadow.DofJoint(2)].name, "FFJ4");
  EXPECT_EQ(shadow.joints()[shadow.DofJoint(23)].name, "THJ1");
}

TEST(HandModel, OnlyTheShadowhandsTwoWristJointsCarryTheWholeHand) {
  GEOMATCH_REQUIRE_DATA(data);
  for (const auto& info : testing::kDataHands) {
    const HandModel hand = LoadHand(info.name, data);
    const std::vector<bool> wrist = hand.WristDofs();
    ASSERT_EQ(static_cast<int>(wrist.size()), hand.NumDof()) << info.name;
    std::vector<std::string> names;
    for (int d = 0; d < hand.NumDof(); ++d) {
      if (wrist[d]) names.push_back(hand.joints()[hand.DofJoint(d)].name);
    }
    const std::vector<std::string> expected =
        std::string(info.name) == "shadowhand" ? std::vector<std::string>{"WRJ2", "WRJ1"} : std::vector<std::string>{};
    EXPECT_EQ(names, expected) << info.name;
  }
  for (const char* name : {"gripper2", "gripper3"}) {
    const HandModel hand = LoadHand(name, std::nullopt);
    for (bool w : hand.WristDofs()) EXPECT_FALSE(w) << name;
  }
}

TEST(HandModel, ASingleChainHasNoWristDofs) {
  TempDir dir;
  const auto urdf = dir.Write("chain.urdf", R"(<?xml version="1.0"?>
<robot name="chain">
  <link name="a"><visual><geometry><box size="0.01 0.01 0.01"/></geometry></visual></link>
  <link name="b"><visual><geometry><box size="0.01 0.01 0.01"/></geometry></visual></link>
  <link name="c"><visual><geometry><box size="0.01 0.01 0.01"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.02"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 0.02"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)");
  const HandModel hand = HandModel::Load(urdf, "chain");
  EXPECT_EQ(hand.WristDofs(), std::vector<bool>(2, false));
}

// A chain of 20000 links (issue 27: 10k overflowed the stack in the recursive tree walk) loads,
// in chain order.
TEST(HandModel, AVeryDeepChainLoadsWithoutOverflowingTheStack) {
  testing::TempDir dir;
  constexpr int kLinks = 20000;
  std::string xml = "<robot name=\"deep\"><link name=\"l0\"/>";
  for (int i = 1; i < kLinks; ++i) {
    xml += "<link name=\"l" + std::to_string(i) + "\"/><joint name=\"j" + std::to_string(i) +
           "\" type=\"revolute\"><parent link=\"l" + std::to_string(i - 1) + "\"/><child link=\"l" +
           std::to_string(i) + "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
  }
  const HandModel hand = HandModel::Load(dir.Write("deep.urdf", xml + "</robot>"), "deep");
  ASSERT_EQ(static_cast<int>(hand.links().size()), kLinks);
  EXPECT_EQ(hand.NumDof(), kLinks - 1);
  EXPECT_EQ(hand.links().back().name, "l" + std::to_string(kLinks - 1));
  EXPECT_EQ(hand.joints()[hand.DofJoint(kLinks - 2)].name, "j" + std::to_string(kLinks - 1));
}

TEST(HandModel, MimicJointsAreRecordedButStayIndependent) {
  GEOMATCH_REQUIRE_DATA(data);
  const HandModel ez = LoadHand("ezgripper", data);
  int mimics = 0;
  for (const Joint& j : ez.joints()) mimics += !j.mimic.joint.empty() && j.dof >= 0;
  EXPECT_EQ(mimics, 2);
  EXPECT_EQ(ez.NumDof(), 4);
}

}  // namespace
}  // namespace geomatch
