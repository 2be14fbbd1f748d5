// MultiDex's PyTorch pickles through LibTorch: files written by Python (tests/fixtures/multidex,
// made by scripts/make_multidex_fixture.py with Debian's python3-torch), our own round trip, and
// the errors for files that are not what they claim.
#include <gtest/gtest.h>

#include <fstream>

#include "core/common/error.h"
#include "core/model/multidex_pickle.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

const fs::path kFixtures = fs::path(GEOMATCH_SOURCE_DIR) / "tests" / "fixtures" / "multidex";

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MultiDexPickle, ReadsFilesWrittenByPython) {
  const MultiDexSet set = ReadMultiDex(kFixtures / "multidex_small.pt", kFixtures / "object_point_clouds.pt");
  ASSERT_EQ(set.grasps.size(), 10u);  // ezgripper 2 x 3, barrett 2 x 2
  EXPECT_EQ(set.grasps[0].robot, "ezgripper");
  EXPECT_EQ(set.grasps[0].object, "fixture+box");
  ASSERT_EQ(set.grasps[0].q.size(), 13);
  // The first q as Python prints it (float32, 4 decimals).
  const double expected[] = {0.0294, -0.0206, 0.0236, -0.9231, -0.0939, -0.3729, 0.2756, -0.8379, -0.4712};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(set.grasps[0].q[i], expected[i], 1e-4) << i;
  EXPECT_EQ(set.grasps.back().robot, "barrett");
  EXPECT_EQ(set.grasps.back().q.size(), 17);
  ASSERT_EQ(set.clouds.size(), 2u);
  const Points& box = set.clouds.at("fixture+box");
  ASSERT_EQ(box.rows(), 2048);
  // Every box point lies on a face of the 6 x 4 x 3 cm box.
  for (int i = 0; i < box.rows(); ++i) {
    const double on_face = std::max({std::abs(box(i, 0)) / 0.03, std::abs(box(i, 1)) / 0.02, std::abs(box(i, 2)) / 0.015});
    ASSERT_NEAR(on_face, 1, 1e-5) << i;
  }
  EXPECT_NEAR(set.clouds.at("fixture+ball").row(7).norm(), 0.025, 1e-6);
}

TEST(MultiDexPickle, WhatWeWriteReadsBackTheSame) {
  const TempDir dir;
  const MultiDexSet set = ReadMultiDex(kFixtures / "multidex_small.pt", kFixtures / "object_point_clouds.pt");
  WriteMultiDex(set, dir / "g.pt", dir / "c.pt");
  const MultiDexSet back = ReadMultiDex(dir / "g.pt", dir / "c.pt");
  ASSERT_EQ(back.grasps.size(), set.grasps.size());
  for (size_t k = 0; k < set.grasps.size(); ++k) {
    EXPECT_EQ(back.grasps[k].robot, set.grasps[k].robot);
    EXPECT_EQ(back.grasps[k].object, set.grasps[k].object);
    EXPECT_TRUE(back.grasps[k].q.isApprox(set.grasps[k].q, 1e-6));
  }
  EXPECT_TRUE(back.clouds.at("fixture+ball").isApprox(set.clouds.at("fixture+ball"), 1e-6));
  // One hand and one object: LibTorch writes one-entry dicts it can read itself.
  MultiDexSet one;
  one.grasps = {set.grasps[0]};
  one.clouds["fixture+box"] = set.clouds.at("fixture+box");
  WriteMultiDex(one, dir / "g1.pt", dir / "c1.pt");
  EXPECT_EQ(ReadMultiDex(dir / "g1.pt", dir / "c1.pt").grasps.size(), 1u);
}

TEST(MultiDexPickle, BadFilesGiveOneLineErrorsNamingTheFile) {
  const TempDir dir;
  const fs::path clouds = kFixtures / "object_point_clouds.pt";
  const std::string one_entry = ErrorOf([&] { ReadMultiDex(kFixtures / "multidex_small.pt", kFixtures / "one_entry.pt"); });
  EXPECT_NE(one_entry.find("one_entry.pt"), std::string::npos) << one_entry;
  EXPECT_NE(one_entry.find("exactly one entry"), std::string::npos) << one_entry;
  EXPECT_EQ(one_entry.find('\n'), std::string::npos) << one_entry;

  // Cut short.
  std::ifstream in(kFixtures / "multidex_small.pt", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "cut.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string cut = ErrorOf([&] { ReadMultiDex(dir / "cut.pt", clouds); });
  EXPECT_NE(cut.find("cut.pt"), std::string::npos) << cut;
  EXPECT_EQ(cut.find('\n'), std::string::npos) << cut;

  std::ofstream(dir / "text.pt") << "not a pickle";
  EXPECT_NE(ErrorOf([&] { ReadMultiDex(dir / "text.pt", clouds); }).find("text.pt"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadMultiDex(dir / "missing.pt", clouds); }).find("missing.pt: not found"), std::string::npos);
  // The clouds file where the grasps file belongs: a dict without 'metadata'.
  EXPECT_NE(ErrorOf([&] { ReadMultiDex(clouds, clouds); }).find("has no 'metadata' entry"), std::string::npos);
  // The grasps file where the clouds file belongs.
  EXPECT_NE(ErrorOf([&] { ReadMultiDex(kFixtures / "multidex_small.pt", kFixtures / "multidex_small.pt"); })
                .find("expected entries object name -> tensor"),
            std::string::npos);
}

TEST(MultiDexPickle, ImportsRealHandsAndRefusesAWrongSizedQ) {
  GEOMATCH_REQUIRE_DATA(root);
  const TempDir dir;
  const fs::path clouds = kFixtures / "object_point_clouds.pt";
  const MultiDexSet set = ReadMultiDex(kFixtures / "multidex_small.pt", clouds);
  const ImportReport report = ImportMultiDex(set, "multidex_small.pt", "x", root, dir / "ds");
  EXPECT_EQ(report.grasps_per_hand.at("ezgripper"), 6);
  EXPECT_EQ(report.grasps_per_hand.at("barrett"), 4);
  const GraspDataset d = GraspDataset::Open(dir / "ds");
  EXPECT_EQ(d.Kept("barrett", "fixture+ball").size(), 2u);
  // Box normals, estimated from the cloud, point out of the faces.
  const PointCloud box = d.Cloud("fixture+box");
  int outward = 0;
  for (int i = 0; i < box.Size(); ++i) outward += box.normals.row(i).dot(box.points.row(i)) > 0;
  EXPECT_GT(outward, 0.97 * box.Size());

  const MultiDexSet bad = ReadMultiDex(kFixtures / "wrong_q_size.pt", clouds);
  const std::string e = ErrorOf([&] { ImportMultiDex(bad, "wrong_q_size.pt", "y", root, dir / "bad"); });
  EXPECT_NE(e.find("wrong_q_size.pt: metadata[0]: q has 12 values, hand 'ezgripper' needs 13"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

}  // namespace
}  // namespace geomatch
