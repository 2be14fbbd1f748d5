// The eval report: everything written reads back, old reports keep their meaning, and files
// that are not reports (or are damaged ones) are one-line errors naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/formats/report_file.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

GraspOutcome Outcome(int index, bool success) {
  GraspOutcome o;
  o.index = index;
  o.hand = "gripper2";
  o.object = "box";
  o.method = "random";
  o.success = success;
  o.failure = success ? "" : "object moved 3.0 cm during the +y push";
  o.cause = success ? "" : "push";
  o.lost_at = success ? -1 : 2;
  o.displacement = {0.001, 0.002, 0.03, 0.004, 0.005, success ? 0.006 : std::numeric_limits<double>::infinity()};
  o.trial_contacts = {1, 2, 3, 4, 5, 6};
  o.initial_penetration = 0.0015;
  o.deepest_point = Eigen::Vector3d(0.01, -0.02, 0.03);
  o.contacts = 7;
  o.settle_displacement = 0.004;
  o.settle_rotation = 0.1;
  o.seconds = 0.25;
  o.q = Eigen::VectorXd::LinSpaced(11, -1, 1);
  o.refined_q = o.q * 0.5;
  o.trials_held = 3;
  o.trials_count = 4;
  o.epsilon = 0.12;
  o.volume = 0.003;
  o.quality_contacts = 5;
  return o;
}

TEST(ReportFile, EveryFieldReadsBack) {
  TempDir dir;
  EvalReport r;
  r.shard = "1/2";
  r.batch = {"abc", "grasps.json", 9};
  r.shake_test_revision = 3;
  r.protocol = "gravity";
  r.engine = "mujoco";
  r.engine_revision = 1;
  r.trials = {16, 0.005, 0.087, 7};
  r.quality = QualitySettings{8, 3, "object radius", "union (L1)"};
  r.grasps = {Outcome(1, true), Outcome(3, false)};
  WriteReport(dir / "r.json", r);
  const EvalReport back = ReadReport(dir / "r.json");
  EXPECT_EQ(back.shard, "1/2");
  EXPECT_EQ(back.batch.id, "abc");
  EXPECT_EQ(back.batch.size, 9u);
  EXPECT_EQ(back.protocol, "gravity");
  EXPECT_EQ(back.engine, "mujoco");
  EXPECT_EQ(back.engine_revision, 1);
  EXPECT_EQ(back.trials.count, 16);
  EXPECT_EQ(back.trials.seed, 7u);
  ASSERT_TRUE(back.quality);
  EXPECT_EQ(back.quality->space, "union (L1)");
  ASSERT_EQ(back.grasps.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const GraspOutcome &a = back.grasps[i], &b = r.grasps[i];
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.method, b.method);
    EXPECT_EQ(a.success, b.success);
    EXPECT_EQ(a.cause, b.cause);
    EXPECT_EQ(a.lost_at, b.lost_at);
    EXPECT_EQ(a.displacement, b.displacement);  // infinity survives as null
    EXPECT_EQ(a.trial_contacts, b.trial_contacts);
    EXPECT_TRUE(a.deepest_point.isApprox(b.deepest_point, 0));
    EXPECT_TRUE(a.q.isApprox(b.q, 0));
    EXPECT_TRUE(a.refined_q.isApprox(b.refined_q, 0));
    EXPECT_EQ(a.trials_held, 3);
    EXPECT_EQ(a.trials_count, 4);
    EXPECT_EQ(a.epsilon, b.epsilon);
    EXPECT_EQ(a.quality_contacts, 5);
  }
}

TEST(ReportFile, AReportFromBeforeTheEngineWasRecordedRanOde) {
  TempDir dir;
  nlohmann::json old = ToJson(EvalReport{});
  old["shake_test_revision"] = 2;
  for (const char* key : {"shake_test_engine", "shake_test_engine_revision", "shake_test_protocol"}) old.erase(key);
  old["grasps"] = nlohmann::json::array({ToJson(Outcome(0, true))});
  for (const char* key : {"cause", "lost_at", "trial_contacts", "deepest_point", "trials", "quality", "method"}) {
    old["grasps"][0].erase(key);
  }
  WriteJsonFileAtomically(dir / "old.json", old);
  const EvalReport back = ReadReport(dir / "old.json");
  EXPECT_EQ(back.engine, "ode");
  EXPECT_EQ(back.engine_revision, 2);
  EXPECT_EQ(back.protocol, "gendexgrasp");
  EXPECT_EQ(back.grasps.at(0).trials_count, 0);
  EXPECT_FALSE(back.grasps.at(0).epsilon);
}

TEST(ReportFile, AFileThatIsNotAReportOrIsDamagedIsAOneLineError) {
  TempDir dir;
  nlohmann::json held_too_often = ToJson(EvalReport{});
  nlohmann::json g = ToJson(Outcome(0, true));
  g["trials"]["held"] = 9;  // of 4
  held_too_often["grasps"] = nlohmann::json::array({g});
  nlohmann::json nan_pose = held_too_often;
  nan_pose["grasps"][0] = ToJson(Outcome(0, true));
  nan_pose["grasps"][0]["q"][0] = "x";
  const std::vector<std::filesystem::path> bad = {
      dir.Write("g.json", R"({"grasps": [{"hand": "h"}]})"), dir.Write("o.json", R"({"hands": {}})"),
      dir.Write("t.json", held_too_often.dump()), dir.Write("n.json", nan_pose.dump())};
  for (const auto& path : bad) {
    try {
      ReadReport(path);
      ADD_FAILURE() << path << " was read as a report";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(ReportFile, TheBatchIdentityIsOfTheGraspsInOrder) {
  GraspEntry a, b;
  a.hand = b.hand = "gripper2";
  a.object = b.object = "box";
  a.q = Eigen::VectorXd::Zero(11);
  b.q = Eigen::VectorXd::Ones(11);
  const BatchId ab = MakeBatchId({a, b}, "x.json"), ba = MakeBatchId({b, a}, "y.json");
  EXPECT_EQ(ab.size, 2u);
  EXPECT_NE(ab.id, ba.id);
  EXPECT_EQ(ab.id, MakeBatchId({a, b}, "z.json").id);  // the source names, it does not identify
}

}  // namespace
}  // namespace geomatch
