// What a batch adds up to: success and the two diversity measures on hand-computed numbers, the
// Markdown report, and the intervals.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.h"
#include "core/hand/kinematics.h"
#include "core/eval/grasp_eval.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

GraspOutcome Outcome(int index, const std::string& object, bool success, std::vector<double> joints) {
  GraspOutcome o;
  o.index = index;
  o.hand = "h";
  o.object = object;
  o.success = success;
  o.failure = success ? "" : "object moved 3.0 cm during the +x push";
  o.initial_penetration = 0.001 * (index + 1);
  o.displacement = {0.001, 0.002, 0.003, 0.004, 0.005, success ? 0.006 : std::numeric_limits<double>::infinity()};
  o.q = Eigen::VectorXd::Zero(kPoseJoints + static_cast<int>(joints.size()));
  for (size_t j = 0; j < joints.size(); ++j) o.q[kPoseJoints + j] = joints[j];
  return o;
}

std::vector<GraspOutcome> Outcomes() {
  return {Outcome(0, "o1", true, {0, 0}), Outcome(1, "o1", true, {2, 2}), Outcome(2, "o2", true, {1, 3}),
          Outcome(3, "o2", false, {5, 5})};
}

TEST(GraspEval, SuccessAndDiversityMatchHandComputedValues) {
  const auto summary = Summarise(Outcomes());
  ASSERT_EQ(summary.count("h"), 1u);
  const HandSummary& h = summary.at("h");
  EXPECT_EQ(h.grasps, 4);
  EXPECT_EQ(h.successes, 3);
  EXPECT_DOUBLE_EQ(h.success_rate, 75.0);
  EXPECT_DOUBLE_EQ(h.mean_penetration, (0.001 + 0.002 + 0.003 + 0.004) / 4);
  // (a): o1's joints each have population std 1, o2 has one grasp (0); mean over objects 0.5.
  EXPECT_DOUBLE_EQ(h.diversity_object, 0.5);
  // (b): sample std of {0, 0, 2, 2, 1, 3} (the failed grasp does not count).
  const double m = 8.0 / 6, ss = 2 * m * m + 2 * (2 - m) * (2 - m) + (1 - m) * (1 - m) + (3 - m) * (3 - m);
  EXPECT_NEAR(h.diversity_pooled, std::sqrt(ss / 5), 1e-12);
  EXPECT_EQ(h.per_object.at("o1"), std::make_pair(2, 2));
  EXPECT_EQ(h.per_object.at("o2"), std::make_pair(1, 2));
}

TEST(GraspEval, TheMarkdownReportHasTheTableAndThePerObjectRows) {
  const std::string md = ReportMarkdown(Outcomes());
  EXPECT_NE(md.find("75.00"), std::string::npos) << md;
  EXPECT_NE(md.find("| h | o2 | 1 | 2 |"), std::string::npos) << md;
}

// Wilson score intervals against values worked by hand from the formula (z = 1.96).
TEST(GraspEval, WilsonIntervalsMatchWorkedValues) {
  const RateInterval seven_of_eight = WilsonInterval(7, 8);
  EXPECT_NEAR(seven_of_eight.low, 0.5291, 1e-4);
  EXPECT_NEAR(seven_of_eight.high, 0.9776, 1e-4);
  const RateInterval none = WilsonInterval(0, 4);  // never below 0; the upper end z^2 / (n + z^2)
  EXPECT_NEAR(none.low, 0, 1e-12);
  EXPECT_NEAR(none.high, 0.4899, 1e-4);
  const RateInterval all = WilsonInterval(20, 20);
  EXPECT_NEAR(all.low, 0.8389, 1e-4);
  EXPECT_NEAR(all.high, 1, 1e-12);
  const RateInterval half = WilsonInterval(50, 100);  // symmetric about one half
  EXPECT_NEAR(half.low + half.high, 1, 1e-12);
  EXPECT_NEAR(half.high - half.low, 0.1923, 2e-4);
  const RateInterval empty = WilsonInterval(0, 0);
  EXPECT_EQ(empty.low, 0);
  EXPECT_EQ(empty.high, 1);
  EXPECT_THROW(WilsonInterval(3, 2), Error);
  EXPECT_THROW(WilsonInterval(-1, 2), Error);
}

}  // namespace
}  // namespace geomatch
