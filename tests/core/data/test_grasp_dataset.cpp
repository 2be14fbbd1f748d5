#include <gtest/gtest.h>

#include <fstream>

#include "core/common/error.h"
#include "core/data/contact_labels.h"
#include "core/data/grasp_dataset.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

Manifest OneHand(const std::string& hand, int dof) {
  Manifest m;
  m.generator = {{"method", "test"}, {"seed", 1}};
  ManifestHand h;
  h.dof = dof;
  for (int d = 0; d < dof; ++d) h.joints.push_back("j" + std::to_string(d));
  h.keypoints = {{"hand", hand}};
  h.keypoints_hash = HashText(h.keypoints.dump());
  m.hands[hand] = h;
  m.objects["box"] = {"clouds/box.ply", 2048, "box"};
  return m;
}

GraspRecord Record(const std::string& hand, int attempt, int size, bool kept = true) {
  GraspRecord r;
  r.hand = hand;
  r.object = "box";
  r.attempt = attempt;
  r.seed = 1000 + attempt;
  r.kept = kept;
  r.q = Eigen::VectorXd::Constant(size, 0.1 * attempt);
  r.metrics = {{"energy", 1e-5}};
  if (!kept) r.rejection = "contact 6 mm off the surface";
  return r;
}

void AppendText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::app) << text;
}

TEST(GraspDataset, ManifestMergesHandsAndRefusesOtherSettings) {
  TempDir dir;
  const Manifest a = UpdateManifest(dir.path(), OneHand("gripper2", 2));
  EXPECT_EQ(a.id, HashText(a.generator.dump()));
  const Manifest b = UpdateManifest(dir.path(), OneHand("gripper3", 6));  // another shard, another hand
  EXPECT_EQ(b.hands.size(), 2u);
  EXPECT_EQ(ReadManifest(dir.path()).hands.at("gripper3").dof, 6);
  Manifest other = OneHand("gripper2", 2);
  other.generator["seed"] = 2;
  EXPECT_THROW(UpdateManifest(dir.path(), other), Error);
  Manifest moved = OneHand("gripper2", 2);
  moved.hands["gripper2"].keypoints = {{"hand", "gripper2"}, {"moved", true}};
  moved.hands["gripper2"].keypoints_hash = HashText(moved.hands["gripper2"].keypoints.dump());
  EXPECT_THROW(UpdateManifest(dir.path(), moved), Error);
  EXPECT_THROW(ReadManifest(dir / "nowhere"), Error);
}

TEST(GraspDataset, AKilledWriterLeavesATornLineThatResumingCutsOff) {
  TempDir dir;
  UpdateManifest(dir.path(), OneHand("gripper2", 2));
  const auto file = DatasetGraspsPath(dir.path(), "gripper2");
  {
    RecordWriter w(file);
    EXPECT_TRUE(w.existing().empty());
    for (int a = 0; a < 3; ++a) w.Append(Record("gripper2", a, 11, a != 1));
  }
  AppendText(file, R"({"hand": "gripper2", "object": "bo)");  // the kill, mid-line
  // Readers refuse the torn file, naming file and line ...
  try {
    GraspDataset::Open(dir.path());
    FAIL() << "a torn file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("gripper2.jsonl:4: truncated record"), std::string::npos) << e.what();
  }
  // ... the resuming writer repairs it and sees the three whole records.
  {
    RecordWriter w(file);
    EXPECT_TRUE(w.repaired());
    ASSERT_EQ(w.existing().size(), 3u);
    EXPECT_EQ(w.existing()[2].attempt, 2);
    w.Append(Record("gripper2", 3, 11));
  }
  const GraspDataset d = GraspDataset::Open(dir.path());
  ASSERT_EQ(d.records().size(), 4u);
  EXPECT_EQ(d.Kept("gripper2").size(), 3u);  // attempt 1 was rejected
  EXPECT_EQ(d.Kept("gripper2", "box")[1]->attempt, 2);
  EXPECT_EQ(d.records()[1].rejection, "contact 6 mm off the surface");
  EXPECT_DOUBLE_EQ(d.records()[3].q[4], 0.3);
}

// Issue 27, family 1: a second writer of one grasps file (a second synth run on the same
// folder, hand and shard) is refused while the first holds it, and nothing is written twice.
TEST(GraspDataset, OneWriterPerGraspsFile) {
  TempDir dir;
  UpdateManifest(dir.path(), OneHand("gripper2", 2));
  const auto file = DatasetGraspsPath(dir.path(), "gripper2");
  {
    RecordWriter first(file);
    first.Append(Record("gripper2", 0, 11));
    try {
      RecordWriter second(file);
      FAIL() << "a second writer was let in";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("another synth is writing this grasps file"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("gripper2.jsonl"), std::string::npos) << e.what();
    }
    first.Append(Record("gripper2", 1, 11));
  }
  RecordWriter after(file);  // the lock went with the first writer
  EXPECT_EQ(after.existing().size(), 2u);
}

TEST(GraspDataset, MismatchedRecordsAreRefusedWithFileAndLine) {
  auto open_with = [](const std::string& line) -> std::string {
    TempDir dir;
    UpdateManifest(dir.path(), OneHand("gripper2", 2));
    std::filesystem::create_directories(dir / "grasps");
    AppendText(DatasetGraspsPath(dir.path(), "gripper2"), ToJson(Record("gripper2", 0, 11)).dump() + "\n" + line + "\n");
    try {
      GraspDataset::Open(dir.path());
    } catch (const Error& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(open_with(ToJson(Record("gripper2", 1, 12)).dump()).find(":2: q has 12 values, hand 'gripper2' needs 11"),
            std::string::npos);
  EXPECT_NE(open_with(ToJson(Record("barrett", 1, 17)).dump()).find("hand 'barrett' is not in the manifest"),
            std::string::npos);
  EXPECT_NE(open_with(ToJson(Record("gripper2", 0, 11)).dump()).find("attempt 0 on 'box' is also at"), std::string::npos);
  EXPECT_NE(open_with("{not json").find(":2: not a JSON record"), std::string::npos);
  EXPECT_NE(open_with(R"({"hand": "gripper2"})").find(":2: bad grasp record"), std::string::npos);
  EXPECT_NE(open_with(R"({"hand":"gripper2","object":"box","attempt":1,"seed":1,"kept":true,"q":[0,0,0,0,0,0,0,0,0,0,1e999]})")
                .find("gripper2.jsonl:2"),
            std::string::npos);
}

TEST(ContactLabels, MatchAHandMadeExample) {
  // Object points on the x axis every centimetre, 0 .. 1 m.
  Points points(101, 3);
  for (int i = 0; i <= 100; ++i) points.row(i) << 0.01 * i, 0, 0;
  const KdTree tree(points);
  Eigen::Matrix<double, Eigen::Dynamic, 3> keypoints(6, 3);
  keypoints << 0.201, 0.0, 0.0,  // on the object: nearest 20, then 21, 19
      0.5, 0.039, 0.0,            // 3.9 cm above point 50: in contact
      0.5, 0.041, 0.0,            // 4.1 cm: not
      -0.02, 0.0, 0.0,            // beyond the end: nearest 0, then 1, 2
      0.757, 0.0, 0.03,           // nearer 76 than 75, 3 cm up
      3.0, 3.0, 3.0;              // far away
  const ContactLabels labels = ComputeContactLabels(tree, keypoints, 3);
  EXPECT_EQ(labels.in_contact, (std::array<bool, 6>{true, true, false, true, true, false}));
  EXPECT_EQ(labels.nearest, (std::array<int, 6>{20, 50, 50, 0, 76, 100}));
  EXPECT_EQ(labels.proximity[0], (std::vector<int>{20, 21, 19}));
  EXPECT_EQ(labels.proximity[3], (std::vector<int>{0, 1, 2}));
  const Eigen::MatrixXf map = labels.Map(101);
  EXPECT_EQ(map.rows(), 101);
  EXPECT_FLOAT_EQ(map.col(0).sum(), 3);
  EXPECT_FLOAT_EQ(map(21, 0), 1);
  EXPECT_FLOAT_EQ(map.col(2).sum(), 0);  // not in contact: no labels
  EXPECT_FLOAT_EQ(map.col(5).sum(), 0);
  EXPECT_FLOAT_EQ(map.sum(), 12);
  EXPECT_THROW(ComputeContactLabels(tree, keypoints.topRows(5)), Error);
}

}  // namespace
}  // namespace geomatch
