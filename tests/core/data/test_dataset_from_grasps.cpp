#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/data/dataset_from_grasps.h"
#include "core/geometry/point_cloud_io.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// A data set of one two-joint hand and one object with its cloud, no records.
fs::path LikeDataSet(const fs::path& dir) {
  Manifest m;
  m.generator = {{"method", "test"}};
  ManifestHand h;
  h.dof = 2;
  h.joints = {"a", "b"};
  h.keypoints = {{"hand", "gripper2"}};
  h.keypoints_hash = HashText(h.keypoints.dump());
  m.hands["gripper2"] = h;
  PointCloud cloud;
  cloud.points = Points::Random(64, 3);
  cloud.normals = Points::Zero(64, 3);
  cloud.normals.col(2).setOnes();
  WritePointCloud(CloudFile(dir, "box"), cloud);
  m.objects["box"] = {"clouds/box.ply", 64, "box"};
  UpdateManifest(dir, m);
  return dir;
}

std::vector<GraspEntry> Grasps(int n, int size = 11) {
  std::vector<GraspEntry> grasps(n);
  for (int i = 0; i < n; ++i) {
    grasps[i].hand = "gripper2";
    grasps[i].object = "box";
    grasps[i].q = Eigen::VectorXd::Constant(size, 0.01 * i);
    grasps[i].method = "true-contacts";
  }
  return grasps;
}

bool NothingBeside(const fs::path& out) {
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    if (e.path().filename().string().find(out.filename().string()) != std::string::npos) return false;
  }
  return true;
}

TEST(DatasetFromGrasps, KeepsWhatHeldUnderEveryTestWithTheHandsAndCloudsOfItsSource) {
  TempDir dir;
  const GraspDataset like = GraspDataset::Open(LikeDataSet(dir / "like"));
  const std::vector<GraspKeys> keys(3, {"gripper2", "box"});
  const std::vector<GraspVerdicts> verdicts = {{"gendexgrasp", {true, true, false}}, {"gravity", {true, false, true}}};
  const auto counts =
      WriteDatasetFromGrasps(like, Grasps(3), keys, verdicts, "g.json", {{"file", "g.json"}}, dir / "out");
  EXPECT_EQ(counts.at("gripper2").kept, 1);
  EXPECT_EQ(counts.at("gripper2").grasps, 3);
  const GraspDataset out = GraspDataset::Open(dir / "out");
  ASSERT_EQ(out.records().size(), 3u);
  EXPECT_TRUE(out.records()[0].kept);
  EXPECT_EQ(out.records()[1].rejection, "did not hold under the gravity test");
  EXPECT_EQ(out.records()[2].rejection, "did not hold under the gendexgrasp test");
  EXPECT_EQ(out.records()[2].metrics["held"]["gravity"], true);
  EXPECT_EQ(out.records()[1].metrics["from_grasps"], 1);
  EXPECT_EQ(out.records()[1].attempt, 1);
  EXPECT_DOUBLE_EQ(out.records()[2].q[0], 0.02);
  EXPECT_EQ(out.Kept("gripper2").size(), 1u);
  EXPECT_EQ(out.Cloud("box").points, like.Cloud("box").points);
  EXPECT_EQ(out.manifest().hands.at("gripper2").keypoints_hash, like.manifest().hands.at("gripper2").keypoints_hash);
  EXPECT_EQ(out.manifest().generator["like"], like.manifest().id);
  EXPECT_EQ(out.manifest().generator["held_under"], nlohmann::json({"gendexgrasp", "gravity"}));
  EXPECT_NE(out.manifest().id, like.manifest().id);
}

TEST(DatasetFromGrasps, GraspsTheSourceCannotHoldAreRefusedAndLeaveNothing) {
  TempDir dir;
  const GraspDataset like = GraspDataset::Open(LikeDataSet(dir / "like"));
  const fs::path out = dir / "out";
  const std::vector<GraspVerdicts> held = {{"gendexgrasp", {true, true}}};
  auto refused = [&](const std::vector<GraspEntry>& grasps, const std::vector<GraspKeys>& keys,
                     const std::vector<GraspVerdicts>& verdicts, const std::string& what) {
    try {
      WriteDatasetFromGrasps(like, grasps, keys, verdicts, "g.json", {}, out);
      ADD_FAILURE() << "accepted; wanted: " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_TRUE(NothingBeside(out)) << what;
  };
  refused(Grasps(2), {{"gripper2", "box"}, {"barrett", "box"}}, held, "g.json: grasp 1: hand 'barrett' is not in the data set");
  refused(Grasps(2), {{"gripper2", "box"}, {"gripper2", "mug"}}, held, "grasp 1: object 'mug' is not in the data set");
  refused(Grasps(2, 12), {{"gripper2", "box"}, {"gripper2", "box"}}, held, "grasp 0: pose has 12 values, hand 'gripper2' needs 11");
  refused(Grasps(2), {{"gripper2", "box"}, {"gripper2", "box"}}, {{"gravity", {true}}}, "has 2 grasps, the gravity verdicts 1");
  refused({}, {}, held, "g.json: holds no grasps");
  fs::create_directories(out);
  EXPECT_THROW(WriteDatasetFromGrasps(like, Grasps(2), {{"gripper2", "box"}, {"gripper2", "box"}}, held, "g.json", {}, out),
               Error);
}

}  // namespace
}  // namespace geomatch
