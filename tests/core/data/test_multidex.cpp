// The LibTorch-free half of MultiDex interchange (conversion to and from a data-set folder), the
// contact-label cache and cloud normal estimation. The pickle files are tested in test_model.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/data/contact_labels.h"
#include "core/data/multidex.h"
#include "core/geometry/normal_estimation.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

Points Ball(int n, double radius, uint64_t seed) {
  Rng rng(seed);
  Points p(n, 3);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
    p.row(i) = radius * d.normalized().transpose();
  }
  return p;
}

// Two built-in hands' worth of grasps on a ball and a box-named cloud.
MultiDexSet SmallSet() {
  MultiDexSet set;
  set.clouds["ball"] = Ball(300, 0.03, 1);
  set.clouds["other_ball"] = Ball(200, 0.02, 2);
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(11);  // gripper2: 9 + 2 DOF
    q << 0.01 * k, 0, 0.1, 1, 0, 0, 0, 1, 0, 0.01, 0.02;
    set.grasps.push_back({q, k < 3 ? "ball" : "other_ball", "gripper2"});
  }
  Eigen::VectorXd q3 = Eigen::VectorXd::Zero(9 + 6);  // gripper3: 9 + 6 DOF
  q3.segment(3, 6) << 1, 0, 0, 0, 1, 0;
  set.grasps.push_back({q3, "ball", "gripper3"});
  return set;
}

TEST(NormalEstimation, PointsAwayFromTheCentreOfABall) {
  const Points points = Ball(2000, 0.05, 3);
  const Points normals = EstimateNormals(points);
  ASSERT_EQ(normals.rows(), points.rows());
  double worst = 1;
  for (int i = 0; i < points.rows(); ++i) {
    EXPECT_NEAR(normals.row(i).norm(), 1, 1e-9);
    worst = std::min(worst, normals.row(i).dot(points.row(i).normalized()));
  }
  EXPECT_GT(worst, 0.95);
  EXPECT_THROW(EstimateNormals(points.topRows(2)), Error);
  Points bad = points;
  bad(5, 1) = NAN;
  EXPECT_THROW(EstimateNormals(bad), Error);
}

TEST(MultiDex, ImportMakesADataSetThatExportGivesBack) {
  const TempDir dir;
  const MultiDexSet set = SmallSet();
  const ImportReport report = ImportMultiDex(set, "fixture.pt", "abc", std::nullopt, dir / "ds");
  EXPECT_EQ(report.grasps_per_hand.at("gripper2"), 5);
  EXPECT_EQ(report.grasps_per_hand.at("gripper3"), 1);
  EXPECT_EQ(report.objects, 2);
  EXPECT_EQ(report.estimated_normals, 2);  // no mesh named "ball" anywhere
  const GraspDataset d = GraspDataset::Open(dir / "ds");
  EXPECT_EQ(d.manifest().hands.at("gripper2").dof, 2);
  EXPECT_EQ(d.manifest().generator.at("method"), "multidex-import");
  ASSERT_EQ(d.Kept("gripper2").size(), 5u);
  EXPECT_EQ(d.Kept("gripper2", "other_ball")[1]->attempt, 1);  // numbered per hand and object
  const PointCloud ball = d.Cloud("ball");
  ASSERT_TRUE(ball.HasNormals());
  EXPECT_GT(ball.normals.row(0).dot(ball.points.row(0).normalized()), 0.9);
  EXPECT_FALSE(std::filesystem::exists(dir / "ds" / "manifest.lock"));

  const MultiDexSet back = ExportMultiDex(d);
  ASSERT_EQ(back.grasps.size(), set.grasps.size());
  for (const MultiDexGrasp& g : back.grasps) {
    bool found = false;
    for (const MultiDexGrasp& s : set.grasps) found |= s.robot == g.robot && s.object == g.object && s.q.isApprox(g.q);
    EXPECT_TRUE(found) << g.robot << " on " << g.object;
  }
  EXPECT_NEAR((back.clouds.at("ball") - set.clouds.at("ball")).cwiseAbs().maxCoeff(), 0, 1e-6);
  EXPECT_EQ(ExportMultiDex(d, {"gripper3"}).grasps.size(), 1u);
  EXPECT_THROW(ExportMultiDex(d, {"shadowhand"}), Error);
}

void ExpectImportError(const MultiDexSet& set, const std::string& expected) {
  const TempDir dir;
  try {
    ImportMultiDex(set, "in.pt", "abc", std::nullopt, dir / "ds");
    ADD_FAILURE() << "import succeeded, expected: " << expected;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
  // Nothing half-written stays behind.
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "left files in " << dir.path();
}

TEST(MultiDex, BadInputIsRefusedAndLeavesNothing) {
  MultiDexSet short_q = SmallSet();
  short_q.grasps[4].q.conservativeResize(10);
  ExpectImportError(short_q, "in.pt: metadata[4]: q has 10 values, hand 'gripper2' needs 11");
  MultiDexSet unknown = SmallSet();
  unknown.grasps[2].robot = "no_such_hand";
  ExpectImportError(unknown, "in.pt: metadata[2]: robot 'no_such_hand'");
  MultiDexSet no_cloud = SmallSet();
  no_cloud.grasps[1].object = "cube";
  ExpectImportError(no_cloud, "metadata[1]: object 'cube' has no point cloud");
  MultiDexSet nan_q = SmallSet();
  nan_q.grasps[0].q[3] = NAN;
  ExpectImportError(nan_q, "metadata[0]: q has non-finite values");
  MultiDexSet bad_name = SmallSet();
  bad_name.clouds["../up"] = bad_name.clouds["ball"];
  bad_name.grasps[0].object = "../up";
  ExpectImportError(bad_name, "cannot be a file name");
  ExpectImportError(MultiDexSet{}, "holds no grasps");

  const TempDir dir;
  std::filesystem::create_directories(dir / "ds");
  EXPECT_THROW(ImportMultiDex(SmallSet(), "in.pt", "abc", std::nullopt, dir / "ds"), Error);
}

ContactLabels Label(int i) {
  ContactLabels l;
  for (int k = 0; k < kNumKeypoints; ++k) {
    l.in_contact[k] = (i + k) % 2 == 0;
    l.nearest[k] = 10 * i + k;
    l.proximity[k] = {10 * i + k, i, k};
  }
  return l;
}

TEST(ContactLabels, CacheIsReusedOnlyForItsKeyAndSurvivesDamage) {
  const TempDir dir;
  const auto file = dir / "labels" / "hand-n512.bin";
  int calls = 0;
  auto compute = [&](int i) {
    ++calls;
    return Label(i);
  };
  bool cached = true;
  const auto first = CachedContactLabels(file, "key-1", 7, compute, &cached);
  EXPECT_FALSE(cached);
  EXPECT_EQ(calls, 7);
  ASSERT_TRUE(std::filesystem::exists(file));
  const auto second = CachedContactLabels(file, "key-1", 7, compute, &cached);
  EXPECT_TRUE(cached);
  EXPECT_EQ(calls, 7);
  ASSERT_EQ(second.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(second[i].in_contact, first[i].in_contact);
    EXPECT_EQ(second[i].nearest, first[i].nearest);
    EXPECT_EQ(second[i].proximity, first[i].proximity);
  }
  CachedContactLabels(file, "key-2", 7, compute, &cached);  // other grasps: recomputed
  EXPECT_FALSE(cached);
  EXPECT_EQ(calls, 14);
  // A cut-off cache is recomputed, not trusted.
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 5);
  const auto repaired = CachedContactLabels(file, "key-2", 7, compute, &cached);
  EXPECT_FALSE(cached);
  EXPECT_EQ(repaired[3].proximity, Label(3).proximity);
  CachedContactLabels(file, "key-2", 6, compute, &cached);  // other count
  EXPECT_FALSE(cached);
}

}  // namespace
}  // namespace geomatch
