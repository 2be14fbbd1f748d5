// The self-collision matrix (issue 47): MoveIt's reasons on authored hands, its stopping rule,
// its cache, the SRDF override, and that synthesis uses the very matrix hand-info prints.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/synth/collision_matrix.h"
#include "core/synth/grasp_synth.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

CollisionReason ReasonOf(const HandModel& hand, const CollisionMatrix& m, const char* a,
                         const char* b) {
  const CollisionPair* p = m.Find(hand.LinkIndex(a), hand.LinkIndex(b));
  EXPECT_NE(p, nullptr) << a << " / " << b;
  return p ? p->reason : CollisionReason::kChecked;
}

// The cache in a folder of the test's own, restored afterwards.
class CacheIn {
 public:
  explicit CacheIn(const std::filesystem::path& dir) {
    if (const char* old = std::getenv("GEOMATCH_CACHE")) old_ = old;
    ::setenv("GEOMATCH_CACHE", dir.c_str(), 1);
  }
  ~CacheIn() {
    if (old_.empty()) {
      ::unsetenv("GEOMATCH_CACHE");
    } else {
      ::setenv("GEOMATCH_CACHE", old_.c_str(), 1);
    }
  }

 private:
  std::string old_;
};

TEST(CollisionMatrix, TheFourFingerHandsTouchingKnucklesAreDisabledAsDefault) {
  const HandModel hand = LoadHand("quadhand", std::nullopt);
  const CollisionMatrix m = ComputeCollisionMatrix(hand, MakeSelfCollisionSpheres(hand));
  // Neighbouring knuckles overlap at rest (by design); a finger's own links and the palm are
  // joined by one joint; opposite fingers meet as the hand closes and stay checked.
  EXPECT_EQ(ReasonOf(hand, m, "a1_knuckle", "a2_knuckle"), CollisionReason::kDefault);
  EXPECT_EQ(ReasonOf(hand, m, "b1_knuckle", "b2_knuckle"), CollisionReason::kDefault);
  EXPECT_EQ(ReasonOf(hand, m, "palm", "a1_knuckle"), CollisionReason::kAdjacent);
  EXPECT_EQ(ReasonOf(hand, m, "a1_knuckle", "a1_distal"), CollisionReason::kAdjacent);
  EXPECT_EQ(ReasonOf(hand, m, "a1_distal", "b1_distal"), CollisionReason::kChecked);
  EXPECT_EQ(m.pairs.size(), 36u);  // 9 links with geometry
  // Stable: no pair changed class over the last half of the samples.
  EXPECT_TRUE(m.stable);
  EXPECT_GE(m.samples, CollisionMatrixSettings{}.min_samples);
  EXPECT_LE(2 * m.last_change, m.samples);
  // Seeded: the same matrix again.
  EXPECT_EQ(ComputeCollisionMatrix(hand, MakeSelfCollisionSpheres(hand)).Hash(hand), m.Hash(hand));
}

TEST(CollisionMatrix, AdjacencyPassesThroughFixedJointsAndLinksWithoutGeometry) {
  testing::TempDir dir;
  const std::string box = R"(<visual><geometry><box size="0.01 0.01 0.01"/></geometry></visual>)";
  auto link = [&](const std::string& name, bool geometry) {
    return "<link name=\"" + name + "\">" + (geometry ? box : "") + "</link>";
  };
  auto joint = [](const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, double z) {
    return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
           "\"/><child link=\"" + child + "\"/><origin xyz=\"0 0 " + std::to_string(z) +
           "\"/><axis xyz=\"0 1 0\"/>" +
           "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
  };
  // base -fixed- mount -revolute- arm: base and arm are one joint apart once base and mount are
  // one body. base -revolute- hub (no geometry) -revolute- tip: the empty hub passes on.
  const std::string xml = "<robot name=\"t\">" + link("base", true) + link("mount", true) +
                          link("arm", true) + link("hub", false) + link("tip", true) +
                          joint("f", "fixed", "base", "mount", 0.02) +
                          joint("r1", "revolute", "mount", "arm", 0.02) +
                          joint("r2", "revolute", "base", "hub", -0.05) +
                          joint("r3", "revolute", "hub", "tip", -0.02) + "</robot>";
  const HandModel hand = HandModel::Load(dir.Write("t.urdf", xml), "t");
  const CollisionMatrix m = ComputeCollisionMatrix(hand, MakeSelfCollisionSpheres(hand));
  EXPECT_EQ(ReasonOf(hand, m, "base", "mount"), CollisionReason::kAdjacent);
  EXPECT_EQ(ReasonOf(hand, m, "base", "arm"), CollisionReason::kAdjacent);
  EXPECT_EQ(ReasonOf(hand, m, "base", "tip"), CollisionReason::kAdjacent);
  EXPECT_EQ(m.Find(hand.LinkIndex("hub"), hand.LinkIndex("tip")), nullptr);  // no geometry, no pair
  // arm and tip are 7 cm apart whatever the joints do.
  EXPECT_EQ(ReasonOf(hand, m, "arm", "tip"), CollisionReason::kNever);
}

TEST(CollisionMatrix, IsCachedByContentAndADamagedEntryIsRecomputed) {
  testing::TempDir dir;
  CacheIn cache(dir.path());
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const CollisionMatrix first = HandCollisionMatrix(hand);
  EXPECT_FALSE(first.from_cache);
  const CollisionMatrix again = HandCollisionMatrix(hand);
  EXPECT_TRUE(again.from_cache);
  EXPECT_EQ(again.Hash(hand), first.Hash(hand));
  EXPECT_EQ(again.samples, first.samples);
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir / "collision_matrix"))
    files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  std::ofstream(files[0]) << "{\"format\": \"geomatch-collision-matrix\", \"pairs\": [";  // torn
  const CollisionMatrix repaired = HandCollisionMatrix(hand);
  EXPECT_FALSE(repaired.from_cache);
  EXPECT_EQ(repaired.Hash(hand), first.Hash(hand));
  EXPECT_TRUE(HandCollisionMatrix(hand).from_cache);  // rewritten whole
}

TEST(CollisionMatrix, AnSrdfOverridesPairsAndBadOnesAreOneLineErrors) {
  testing::TempDir dir;
  const HandModel hand = LoadHand("quadhand", std::nullopt);
  const auto srdf = dir.Write("q.srdf", R"(<?xml version="1.0"?>
<robot name="quadhand">
  <group name="hand"><link name="palm"/></group>
  <disable_collisions link1="a1_distal" link2="b1_distal" reason="Never"/>
  <enable_collisions link1="a2_knuckle" link2="a1_knuckle"/>
</robot>)");
  const CollisionMatrix m = HandCollisionMatrix(hand, srdf.string());
  EXPECT_EQ(ReasonOf(hand, m, "a1_distal", "b1_distal"), CollisionReason::kUser);
  EXPECT_EQ(m.Find(hand.LinkIndex("a1_distal"), hand.LinkIndex("b1_distal"))->note,
            "Never, q.srdf");
  EXPECT_TRUE(m.Checked(hand.LinkIndex("a1_knuckle"), hand.LinkIndex("a2_knuckle")));
  EXPECT_NE(m.Hash(hand), HandCollisionMatrix(hand).Hash(hand));
  auto expect_error = [&](const std::string& body, const std::string& fragment) {
    const auto file = dir.Write("bad.srdf", "<robot name=\"quadhand\">" + body + "</robot>");
    try {
      HandCollisionMatrix(hand, file.string());
      ADD_FAILURE() << "accepted: " << body;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.srdf"), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  };
  expect_error(R"(<disable_collisions link1="a1_distal" link2="a9_distal"/>)",
               "names link 'a9_distal', which hand");
  expect_error(R"(<disable_collisions link1="palm" link2="palm"/>)",
               "pairs link 'palm' with itself");
  expect_error(R"(<disable_collisions link1="palm"/>)", "needs link1 and link2");
  expect_error(R"(<disable_colisions link1="palm" link2="a1_distal"/>)",
               "unknown element <disable_colisions>");
  expect_error(R"(<disable_collisions link1="palm" link2="a1_distal">)", "malformed XML");
}

// The matrix synthesis keeps the links apart by is the one hand-info prints (the same cached
// content), and its checked pairs are exactly the sphere pairs synthesis watches.
TEST(CollisionMatrix, SynthesisUsesTheMatrixHandInfoPrints) {
  const HandModel hand = LoadHand("quadhand", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  const SynthHand synth(hand, keypoints);
  const CollisionMatrix printed = HandCollisionMatrix(hand);
  EXPECT_EQ(synth.collision_matrix().Hash(hand), printed.Hash(hand));
  const int n = static_cast<int>(hand.links().size());
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b)
      EXPECT_EQ(synth.MayCollide(a, b), printed.Checked(a, b)) << a << " " << b;
  }
  const auto& spheres = synth.self_spheres().spheres;
  for (const auto& [i, j] : synth.sphere_pairs())
    EXPECT_TRUE(printed.Checked(spheres[i].link, spheres[j].link));
}

// Issue 47's figure in small: with the matrix the four-finger hand keeps at least a fifth of its
// attempts on bundled objects; with its knuckle pairs checked again (what the old heuristic did:
// links of different fingers) it keeps none, every attempt rejected for those links.
TEST(CollisionMatrix, TheTouchingKnucklesHandSynthesisesWithTheMatrixAndNotWithout) {
  testing::TempDir dir;
  const HandModel hand = LoadHand("quadhand", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  const auto srdf =
      dir.Write("k.srdf", R"(<robot><enable_collisions link1="a1_knuckle" link2="a2_knuckle"/>
<enable_collisions link1="b1_knuckle" link2="b2_knuckle"/></robot>)");
  const SynthHand with(hand, keypoints);
  const SynthHand without(hand, keypoints, {}, HandCollisionMatrix(hand, srdf.string()));
  int kept_with = 0, kept_without = 0, attempts = 0, knuckles = 0;
  for (const char* name : {"sphere", "box"}) {
    const SynthObject object = MakeSynthObject(name, LoadMesh(ResolveObject(name, std::nullopt)));
    for (int a = 0; a < 5; ++a, ++attempts) {
      const uint64_t seed = AttemptSeed(0, "quadhand", name, a);
      kept_with += SynthesizeGrasp(with, object, seed).kept;
      const SynthCandidate c = SynthesizeGrasp(without, object, seed);
      kept_without += c.kept;
      // The links' gate comes first, so the knuckles are named even where the overlap's penalty
      // also pushed the contacts off the surface.
      knuckles += c.cause.rfind("links overlap: ", 0) == 0 &&
                  c.rejection.find("_knuckle)") != std::string::npos;
    }
  }
  EXPECT_GE(kept_with, attempts / 5) << kept_with << " of " << attempts;
  EXPECT_EQ(kept_without, 0);
  EXPECT_EQ(knuckles, attempts);
}

}  // namespace
}  // namespace geomatch
