// The grasps file: every optional field round-trips, absent ones stay absent, and bad entries
// get one-line errors that name the file and the grasp.
#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/formats/grasps_file.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

std::string ErrorOf(const std::filesystem::path& path) {
  try {
    ReadGraspsFile(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

GraspEntry FullEntry() {
  GraspEntry g;
  g.hand = "gripper3";
  g.object = "sphere";
  g.q = Eigen::VectorXd::LinSpaced(12, 0.1, 1.2);
  g.method = "random";
  g.ik_approach = "palm";
  g.index = 3;
  g.rank = 20;
  g.candidate = 2;
  g.tries = 4;
  g.reach_fallbacks = 1;
  g.seconds = 0.25;
  g.ik_max_error = 0.004;
  g.touch = TouchRecord{17, 5, 0.31, 0.002};
  KeypointRows c;
  for (int i = 0; i < kGraspKeypoints; ++i) c.row(i) << 0.01 * i - 0.03, 0.1 / (i + 1), -0.0123456789 * i;
  g.contacts = c;
  g.normals = KeypointRows(c * 0.5);
  g.flags = std::array<bool, 6>{true, false, true, true, false, true};
  g.likelihoods = std::array<double, 6>{0.9, 0.2, 0.7, 0.55, 0.1, 0.6};
  g.vertices = std::array<int, 6>{0, 5, 10, 200, 511, 7};
  return g;
}

TEST(GraspsFile, EveryFieldRoundTrips) {
  TempDir dir;
  GraspsFile file;
  file.model = "run/best.pt";
  file.method = "random";
  file.seed = 1234567890123ull;
  file.grasps = {FullEntry()};
  GraspEntry bare;
  bare.hand = "gripper2";
  bare.object = "box";
  bare.q = Eigen::VectorXd::Zero(11);
  file.grasps.push_back(bare);
  WriteGraspsFile(dir / "g.json", file);
  const GraspsFile back = ReadGraspsFile(dir / "g.json");
  EXPECT_EQ(back.model, file.model);
  EXPECT_EQ(back.method, file.method);
  EXPECT_EQ(back.seed, file.seed);
  ASSERT_EQ(back.grasps.size(), 2u);
  const GraspEntry& g = back.grasps[0];
  const GraspEntry want = FullEntry();
  EXPECT_EQ(g.hand, want.hand);
  EXPECT_EQ(g.object, want.object);
  EXPECT_TRUE(g.q.isApprox(want.q, 0));
  EXPECT_EQ(g.method, want.method);
  EXPECT_EQ(g.ik_approach, want.ik_approach);
  EXPECT_EQ(g.index, want.index);
  EXPECT_EQ(g.rank, want.rank);
  EXPECT_EQ(g.candidate, want.candidate);
  EXPECT_EQ(g.tries, want.tries);
  EXPECT_EQ(g.reach_fallbacks, want.reach_fallbacks);
  EXPECT_EQ(g.seconds, want.seconds);
  EXPECT_EQ(g.ik_max_error, want.ik_max_error);
  ASSERT_TRUE(g.touch);
  EXPECT_EQ(g.touch->points, 17);
  EXPECT_EQ(g.touch->directions, 5);
  EXPECT_EQ(g.touch->surround, 0.31);
  ASSERT_TRUE(g.contacts && g.normals);
  EXPECT_EQ(*g.contacts, *want.contacts);
  EXPECT_EQ(*g.normals, *want.normals);
  EXPECT_EQ(g.flags, want.flags);
  EXPECT_EQ(g.likelihoods, want.likelihoods);
  EXPECT_EQ(g.vertices, want.vertices);
  // What was absent stays absent (and is not written).
  const GraspEntry& b = back.grasps[1];
  EXPECT_FALSE(b.method || b.index || b.rank || b.touch || b.contacts || b.flags || b.seconds);
  WriteGraspsFile(dir / "again.json", back);
  EXPECT_EQ(ReadGraspsFile(dir / "again.json").grasps.size(), 2u);
}

TEST(GraspsFile, ReadsABareListAndAPoseFile) {
  TempDir dir;
  const auto list = dir.Write("list.json", R"([{"hand": "a", "object": "o", "q": [0,0,0,1,0,0,0,1,0,0.5]}])");
  ASSERT_EQ(ReadGrasps(list).size(), 1u);
  const auto pose = dir.Write("pose.json", R"({"hand": "a", "object": "o", "q": [0,0,0,1,0,0,0,1,0], "ik": {}})");
  const auto grasps = ReadGrasps(pose);
  ASSERT_EQ(grasps.size(), 1u);
  EXPECT_EQ(grasps[0].q.size(), 9);
}

TEST(GraspsFile, BadEntriesNameTheFileTheGraspAndTheField) {
  TempDir dir;
  const std::string q = R"("q": [0,0,0,1,0,0,0,1,0])";
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {R"({"grasps": []})", "no grasps"},
      {R"({"grasps": [{"object": "o", )" + q + "}]}", "grasp 0 needs a \"hand\" name"},
      {R"({"grasps": [{"hand": "h", "object": "o", "q": [0, 1]}]})", "at least 9 numbers"},
      {R"({"grasps": [{"hand": "h", "object": "o", )" + q + R"(, "flags": [true]}]})", "\"flags\" to list 6"},
      {R"({"grasps": [{"hand": "h", "object": "o", )" + q + R"(, "likelihoods": [0,0,0,0,0,2]}]})",
       "likelihoods[5] outside [0, 1]"},
      {R"({"grasps": [{"hand": "h", "object": "o", )" + q + R"(, "vertices": [0,0,0,0,0,-1]}]})",
       "vertices[5] that is not a vertex index"},
      {R"({"grasps": [{"hand": "h", "object": "o", )" + q + R"(, "contacts": [[0,0,0]]}]})", "\"contacts\" to list 6"},
      {R"({"grasps": [{"hand": "h", "object": "o", )" + q + R"(, "rank": 1.5}]})", "\"rank\" that is not an integer"},
      {R"({"grasps": [{"hand": "h", "object": "o", )" + q + R"(, "touch": {"points": 1}}]})", "touch.directions"},
      {R"({"grasps": [{"hand": "h", "object": "o", )" + q + R"(, "tries": 0}]})", "\"tries\" below 1"},
      {R"({"seed": -1, "grasps": [{"hand": "h", "object": "o", )" + q + "}]}", "\"seed\" must be a non-negative"},
      {R"("just text")", "expected {\"grasps\""},
  };
  for (const Case& c : cases) {
    const auto path = dir.Write("bad.json", c.text);
    const std::string error = ErrorOf(path);
    EXPECT_NE(error.find(path.string()), std::string::npos) << c.text << " -> " << error;
    EXPECT_NE(error.find(c.expect), std::string::npos) << c.text << " -> " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
}

// grasps join: entries in order, a URDF hand rebased from its file onto the joined file, the header
// kept only where the files agree.
TEST(GraspsFile, JoinKeepsOrderRebasesUrdfHandsAndKeepsAgreedHeaders) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "a" / "hands");
  std::filesystem::create_directories(dir.path() / "out");
  GraspsFile a, b;
  a.model = b.model = "run/best.pt";
  a.method = "random";
  b.method = "approach";
  a.seed = b.seed = 7;
  a.grasps = {FullEntry(), FullEntry()};
  a.grasps[1].hand = "hands/new.urdf";  // relative to a's folder
  a.grasps[1].index = 1;
  b.grasps = {FullEntry()};
  b.grasps[0].object = "torus";
  WriteGraspsFile(dir.path() / "a" / "g.json", a);
  WriteGraspsFile(dir.path() / "b.json", b);
  const std::filesystem::path joined = dir.path() / "out" / "all.json";
  const GraspsFile all = JoinGraspsFiles({dir.path() / "a" / "g.json", dir.path() / "b.json"}, joined);
  ASSERT_EQ(all.grasps.size(), 3u);
  EXPECT_EQ(all.grasps[0].hand, "gripper3");
  EXPECT_EQ(all.grasps[1].hand, "../a/hands/new.urdf");
  EXPECT_EQ(all.grasps[1].index, 1);
  EXPECT_EQ(all.grasps[2].object, "torus");
  EXPECT_EQ(all.model, "run/best.pt");
  EXPECT_EQ(all.seed, 7u);
  EXPECT_FALSE(all.method.has_value());  // random and approach: not one method
  EXPECT_NE(ErrorOf(dir.path() / "missing.json"), "");
  EXPECT_THROW(JoinGraspsFiles({dir.path() / "b.json", dir.path() / "missing.json"}, joined), Error);
}

}  // namespace
}  // namespace geomatch
