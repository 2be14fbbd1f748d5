// The inspector as a grasp debugger, driven without a window: a grasps file and its eval report
// as a table (sorted, filtered, stepped), a row shown at once, its test re-run in the background
// for the recording, the reasons in words, the compare view, and the overlays' picture.
// Regenerate the golden image after an intended change of the picture:
//   GEOMATCH_UPDATE_GOLDEN=1 build/tests/test_inspector_state --gtest_filter='*Golden*'
#include <gtest/gtest.h>

#include <cstdlib>

#include "app/inspector/grasp_explain.h"
#include "app/inspector/inspector_state.h"
#include "core/common/error.h"
#include "core/eval/shake_batch.h"
#include "core/formats/grasps_file.h"
#include "core/formats/report_file.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/renderer.h"
#include "tests/test_util.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

GraspEntry Entry(const std::string& hand, const std::string& object, const std::string& method,
                 std::vector<double> q) {
  GraspEntry g;
  g.hand = hand;
  g.object = object;
  g.method = method;
  g.q = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
  return g;
}

// Four grasps of the bundled hands, tested as `geomatch eval --trials 2` would, in this process:
// 0 gripper2's jaws closed on the box from below (held), 1 the jaws open (the box drifts off in a
// push), 2 the palm inside the box (the penetration gate), 3 gripper3 at rest beside the
// cylinder (nothing holds it).
struct Eval {
  TempDir dir;
  fs::path grasps = dir / "grasps.json", report = dir / "report.json";
  GraspsFile file;
  Eval() {
    file.grasps = {Entry("gripper2", "box", "squeeze", {0, 0, -0.06, 1, 0, 0, 0, 1, 0, 0.0148, 0.0148}),
                   Entry("gripper2", "box", "open", {0, 0, -0.06, 1, 0, 0, 0, 1, 0, 0, 0}),
                   Entry("gripper2", "box", "deep", {0, 0, -0.01, 1, 0, 0, 0, 1, 0, 0.0148, 0.0148}),
                   Entry("gripper3", "cylinder", "open", {0.12, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0})};
    WriteGraspsFile(grasps, file);
    BatchOptions options;
    options.trials = DefaultTrials(2, 7);
    GraspAssets assets;
    EvalReport r;
    for (size_t i = 0; i < file.grasps.size(); ++i) {
      const GraspEntry& g = file.grasps[i];
      LoadGraspAssets(g, static_cast<int>(i), grasps.string(), true, std::nullopt, Engine::kOde, &assets);
      r.grasps.push_back(TestGrasp(assets.sim.at(g.hand), assets.objects.at(g.object), g, static_cast<int>(i), options));
    }
    r.batch = MakeBatchId(file.grasps, grasps.string());
    r.shake_test_revision = kShakeTestRevision;
    r.engine_revision = EngineRevision(Engine::kOde);
    r.trials = options.trials;
    r.quality = QualityConventions(options.sim);
    WriteReport(report, r);
  }
};

GraspFilter Filter(bool failures_only, const std::string& hand = "", const std::string& method = "",
                   const std::string& object = "") {
  GraspFilter f;
  f.failures_only = failures_only;
  f.hand = hand;
  f.method = method;
  f.object = object;
  return f;
}

// One eval for the whole suite: the physics is the slow part.
const Eval& SharedEval() {
  static const Eval* eval = new Eval;
  return *eval;
}

TEST(InspectorGrasps, OpensAGraspsFileWithItsReport) {
  const Eval& e = SharedEval();
  InspectorState s(std::nullopt);
  s.OpenGrasps(e.grasps, e.report);
  ASSERT_TRUE(s.has_grasps());
  const auto& rows = s.grasps().rows();
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_NE(s.message().find("4 grasps"), std::string::npos) << s.message();
  EXPECT_EQ(rows[0].hand, "gripper2");
  EXPECT_EQ(rows[3].object, "cylinder");
  EXPECT_EQ(rows[1].method, "open");
  ASSERT_TRUE(rows[0].held && rows[1].held && rows[2].held && rows[3].held);
  EXPECT_TRUE(*rows[0].held);
  EXPECT_FALSE(*rows[1].held);
  EXPECT_EQ(rows[1].cause, "push");
  EXPECT_EQ(rows[2].cause, "penetration");
  ASSERT_TRUE(rows[0].probability);  // the report has trials
  EXPECT_GE(*rows[0].probability, 0.0);
  ASSERT_TRUE(rows[0].epsilon);
  ASSERT_TRUE(rows[0].settle);
  // Without a report: the grasps alone, no outcome columns.
  InspectorState bare(std::nullopt);
  bare.OpenGrasps(e.grasps);
  EXPECT_FALSE(bare.grasps().rows()[0].held);
  EXPECT_EQ(bare.grasps().VisibleRows().size(), 4u);
}

TEST(InspectorGrasps, AReportOfOtherGraspsIsAClearError) {
  const Eval& e = SharedEval();
  TempDir dir;
  GraspsFile other = e.file;
  other.grasps.pop_back();
  WriteGraspsFile(dir / "other.json", other);
  InspectorState s(std::nullopt);
  try {
    s.OpenGrasps(dir / "other.json", e.report);
    FAIL() << "a report of another batch was accepted";
  } catch (const Error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("is not an eval report of"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
  EXPECT_FALSE(s.has_grasps());  // nothing changed
}

TEST(InspectorGrasps, SortsFiltersAndSteps) {
  const Eval& e = SharedEval();
  InspectorState s(std::nullopt);
  s.record_on_select = false;
  s.OpenGrasps(e.grasps, e.report);
  auto visible_indices = [&] {
    std::vector<int> out;
    for (int row : s.grasps().VisibleRows()) out.push_back(s.grasps().rows()[row].index);
    return out;
  };
  EXPECT_EQ(visible_indices(), (std::vector<int>{0, 1, 2, 3}));
  s.SortGrasps(GraspColumn::kHeld, true);  // failures first, the file's order among equals
  EXPECT_EQ(visible_indices(), (std::vector<int>{1, 2, 3, 0}));
  s.SortGrasps(GraspColumn::kCause, false);  // "push", "penetration", then "" (held)
  EXPECT_EQ(visible_indices(), (std::vector<int>{1, 3, 2, 0}));
  s.SortGrasps(GraspColumn::kIndex, false);
  EXPECT_EQ(visible_indices(), (std::vector<int>{3, 2, 1, 0}));
  s.SortGrasps(GraspColumn::kIndex, true);
  s.FilterGrasps(Filter(true));
  EXPECT_EQ(visible_indices(), (std::vector<int>{1, 2, 3}));
  s.FilterGrasps(Filter(true, "gripper2"));
  EXPECT_EQ(visible_indices(), (std::vector<int>{1, 2}));
  s.FilterGrasps(Filter(false, "", "open"));
  EXPECT_EQ(visible_indices(), (std::vector<int>{1, 3}));
  s.FilterGrasps(Filter(false, "", "", "cylinder"));
  EXPECT_EQ(visible_indices(), (std::vector<int>{3}));
  EXPECT_EQ(s.grasps().Values(GraspColumn::kMethod), (std::vector<std::string>{"deep", "open", "squeeze"}));
  // Stepping goes through the visible rows only, and stops at the ends.
  s.FilterGrasps(Filter(true));
  s.StepGrasp(1);
  EXPECT_EQ(s.selected_grasp(), 1);
  s.StepGrasp(1);
  EXPECT_EQ(s.selected_grasp(), 2);
  s.StepGrasp(5);
  EXPECT_EQ(s.selected_grasp(), 3);
  s.StepGrasp(-1);
  EXPECT_EQ(s.selected_grasp(), 2);
  s.FilterGrasps(Filter(false, "nobody"));
  EXPECT_THROW(s.StepGrasp(1), Error);
}

TEST(InspectorGrasps, ChoosingARowShowsHandObjectAndPoseAtOnce) {
  const Eval& e = SharedEval();
  InspectorState s(std::nullopt);
  s.record_on_select = false;
  s.OpenGrasps(e.grasps, e.report);
  s.SelectGrasp(0);
  ASSERT_NE(s.hand(), nullptr);
  EXPECT_EQ(s.hand()->name(), "gripper2");
  EXPECT_EQ(s.object_name(), "box");
  EXPECT_NEAR(s.base().translation().z(), -0.06, 1e-12);
  EXPECT_NEAR(s.joints()[0], 0.0148, 1e-12);
  EXPECT_EQ(s.recording_state(), InspectorState::RecordingState::kNone);
  const HandModel* gripper2 = s.hand();
  s.SelectGrasp(3);
  EXPECT_EQ(s.hand()->name(), "gripper3");
  EXPECT_EQ(s.object_name(), "cylinder");
  EXPECT_NEAR(s.base().translation().x(), 0.12, 1e-12);
  s.SelectGrasp(1);  // back to a hand seen before: the same model, not loaded again
  EXPECT_EQ(s.hand(), gripper2);
  EXPECT_NEAR(s.joints()[0], 0.0, 1e-12);
  EXPECT_THROW(s.SelectGrasp(4), Error);
}

TEST(InspectorGrasps, TheBackgroundTestGivesARecordingWithContacts) {
  const Eval& e = SharedEval();
  InspectorState s(std::nullopt);
  s.OpenGrasps(e.grasps, e.report);
  // The newest request wins: row 1's test is dropped for row 0's.
  s.SelectGrasp(1);
  s.SelectGrasp(0);
  EXPECT_NE(s.recording_state(), InspectorState::RecordingState::kNone);
  EXPECT_NE(s.message().find("recording..."), std::string::npos);
  s.WaitForRecordings();
  ASSERT_EQ(s.recording_state(), InspectorState::RecordingState::kReady);
  ASSERT_TRUE(s.recording());
  EXPECT_EQ(s.recording()->outcome.index, 0);
  EXPECT_TRUE(s.shake()->success) << s.shake()->failure;  // as the report says
  ASSERT_EQ(s.shake()->frames.size(), 501u);
  s.shake_time = 4.0;  // the +x push
  EXPECT_GE(FrameAt(*s.shake(), 4.0).contacts.size(), 2u);
  EXPECT_GT(s.NewtonsPerCm(), 0);
  const render::Scene scene = s.BuildScene();
  bool legend = false;
  for (const render::TextDraw& t : scene.texts) legend |= t.text.find("force arrows: 1 cm =") != std::string::npos;
  EXPECT_TRUE(legend);
  EXPECT_GT(scene.meshes.size(), 5u);  // the arrows are meshes beside the hand and the box
  EXPECT_GE(scene.lines.size(), 7u);   // normals, the settle's trail and six pushes'
  // The penetration gate's row: hand points inside, a deepest point, and its reason.
  s.SelectGrasp(2);
  s.WaitForRecordings();
  ASSERT_TRUE(s.recording());
  EXPECT_FALSE(s.recording()->penetration.empty());
  const std::vector<std::string> why = s.Explain();
  ASSERT_FALSE(why.empty());
  EXPECT_NE(why[0].find("penetration gate"), std::string::npos) << why[0];
  EXPECT_NE(why[0].find("mm inside the object (limit 10.0 mm), deepest at ("), std::string::npos) << why[0];
  bool deepest = false;
  for (const render::MarkerDraw& m : s.BuildScene().markers) deepest |= m.label.rfind("deepest ", 0) == 0;
  EXPECT_TRUE(deepest);
  EXPECT_TRUE(s.BuildScene().colorbar);
}

TEST(InspectorGrasps, ExplainsPushPenetrationAndBlowUp) {
  const Eval& e = SharedEval();
  InspectorState s(std::nullopt);
  s.record_on_select = false;
  s.OpenGrasps(e.grasps, e.report);
  s.SelectGrasp(1);
  const std::vector<std::string> push = s.Explain();
  ASSERT_FALSE(push.empty());
  EXPECT_NE(push[0].find("Lost during the push along "), std::string::npos) << push[0];
  EXPECT_NE(push[0].find("(limit 2.0 cm)"), std::string::npos) << push[0];
  bool probability = false;
  for (const std::string& line : push) probability |= line.find("of 2 perturbed trials held") != std::string::npos;
  EXPECT_TRUE(probability);
  s.SelectGrasp(0);
  EXPECT_EQ(s.Explain()[0].rfind("Held", 0), 0u) << s.Explain()[0];
  // A blow-up in the +y push, and a gravity trial that lost the object, as records.
  const SimOptions paper = ProtocolOptions(Protocol::kGenDexGrasp);
  GraspOutcome o;
  o.cause = "blow-up";
  o.blew_up = true;
  o.displacement = {0.001, 0.002, INFINITY, 0, 0, 0};
  EXPECT_NE(ExplainOutcome(o, paper)[0].find("blew up during the push along +y"), std::string::npos)
      << ExplainOutcome(o, paper)[0];
  o = {};
  o.cause = "trial";
  o.lost_at = 4;
  o.displacement[4] = 0.31;
  o.epsilon = 0.0;
  o.volume = 0.0;
  const auto gravity = ExplainOutcome(o, ProtocolOptions(Protocol::kGravity));
  EXPECT_NE(gravity[0].find("Lost under gravity along +z"), std::string::npos) << gravity[0];
  EXPECT_NE(gravity[0].find("31.0 cm"), std::string::npos) << gravity[0];
  EXPECT_NE(gravity[1].find("no force closure"), std::string::npos) << gravity[1];
}

TEST(InspectorGrasps, ComparesTheSameGraspUnderTheOtherEngine) {
  const Eval& e = SharedEval();
  InspectorState s(std::nullopt);
  s.OpenGrasps(e.grasps, e.report);
  s.SelectGrasp(0);
  s.SetCompare(0, Engine::kMujoco);
  ASSERT_TRUE(s.comparing());
  s.WaitForRecordings();
  ASSERT_EQ(s.compare_state(), InspectorState::RecordingState::kReady);
  EXPECT_EQ(s.compare_recording()->result.engine, "mujoco");
  EXPECT_EQ(s.recording()->result.engine, "ode");
  EXPECT_EQ(s.compare_recording()->result.frames.size(), s.shake()->frames.size());  // one time for both
  const render::Scene b = s.BuildCompareScene();
  ASSERT_FALSE(b.texts.empty());
  EXPECT_EQ(b.texts[0].text, "B: #0 gripper2 on box, mujoco");
  EXPECT_EQ(s.BuildScene().texts.at(0).text, "A: #0 gripper2 on box");
  EXPECT_FALSE(s.ExplainCompare().empty());
  const nlohmann::json summary = s.Summary();
  EXPECT_EQ(summary["compare"]["engine"], "mujoco");
  EXPECT_EQ(summary["compare"]["recording"], "ready");
  s.ClearCompare();
  EXPECT_FALSE(s.comparing());
}

// The overlays as the inspector draws them: the squeezed box in the +x push with its contacts,
// force arrows, friction cones (flat: mu is 10) and trails, rendered offscreen, against a golden
// image.
TEST(InspectorGrasps, GoldenSqueezedBoxWithContactsForcesConesAndTrails) {
  const Eval& e = SharedEval();
  InspectorState s(std::nullopt);
  s.OpenGrasps(e.grasps, e.report);
  s.SelectGrasp(0);
  s.WaitForRecordings();
  ASSERT_TRUE(s.recording());
  s.overlays.cones = true;
  s.show_keypoints = false;
  s.shake_time = 3.4;  // early in the +x push, seen from above: both jaws' arrows and cones
  s.camera.SetView("top");
  s.FitView(480.0f / 360.0f);
  auto context = render::CreateContext("osmesa", {64, 64});
  render::Renderer renderer(*context);
  const render::Image image = renderer.Render(s.BuildScene(), 480, 360);
  EXPECT_GT(render::DistinctColors(image), 200);
  const fs::path golden = fs::path(GEOMATCH_SOURCE_DIR) / "tests/golden/inspector_squeezed_box_physics.png";
  if (const char* dir = std::getenv("GEOMATCH_RENDER_OUT"); dir && *dir) {
    fs::create_directories(dir);
    render::WritePng(fs::path(dir) / golden.filename(), image);
  }
  if (const char* update = std::getenv("GEOMATCH_UPDATE_GOLDEN"); update && std::string(update) == "1") {
    render::WritePng(golden, image);
    GTEST_SKIP() << "golden image rewritten: " << golden;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; see the header of this file";
  const double within = render::FractionWithin(image, render::ReadPng(golden), 2);
  EXPECT_GE(within, 0.99) << "only " << within * 100 << "% of channel values within 2";
}

}  // namespace
}  // namespace geomatch::app
