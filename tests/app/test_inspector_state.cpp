// The inspector's state and commands, driven without a window: load, pick, reorder, undo,
// save, reload — the annotation workflow a person follows in the GUI.
#include <gtest/gtest.h>

#include <numeric>

#include "app/inspector/inspector_state.h"
#include "app/inspector/recent_files.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/data/grasp_dataset.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "tests/test_util.h"

namespace geomatch::app {
namespace {

using testing::TempDir;

// A ray from 0.3 m away straight at the world point p (from +x+y+z, at the hand at rest).
bool PickPoint(InspectorState& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d from = p + Eigen::Vector3d(0.0, -0.3, 0.05);
  return s.Pick(from, p - from);
}

Eigen::Vector3d LinkCentre(const HandModel& hand, const std::string& link) {
  const auto T = LinkTransforms(hand, RestPose(hand));
  const int l = hand.LinkIndex(link);
  const Visual& v = hand.links()[l].visuals.at(0);
  return T[l] * v.T_link_visual * Bounds(v.mesh).center();
}

TEST(KeypointEditor, EditsUndoRedoAndDirtyState) {
  KeypointEditor e;
  EXPECT_FALSE(e.Dirty());
  e.Assign(0, {"a", Eigen::Vector3d(1, 0, 0)});
  e.Assign(1, {"b", Eigen::Vector3d(0, 1, 0)});
  e.Assign(2, {"c", Eigen::Vector3d(0, 0, 1)});
  EXPECT_TRUE(e.Dirty());
  e.Move(2, 0);  // c, a, b
  EXPECT_EQ(e.annotation().slots[0]->link, "c");
  EXPECT_EQ(e.annotation().slots[1]->link, "a");
  EXPECT_EQ(e.annotation().slots[2]->link, "b");
  EXPECT_TRUE(e.Undo());
  EXPECT_EQ(e.annotation().slots[0]->link, "a");
  EXPECT_TRUE(e.Redo());
  EXPECT_EQ(e.annotation().slots[0]->link, "c");
  e.Clear(1);
  EXPECT_FALSE(e.annotation().slots[1]);
  EXPECT_FALSE(e.Complete());
  EXPECT_THROW(e.ToSet("h"), Error);
  EXPECT_THROW(e.Assign(6, {"a", {}}), Error);
  const uint64_t v = e.version();
  e.Undo();
  EXPECT_NE(e.version(), v);
  EXPECT_TRUE(e.annotation().slots[1]);
  // A new edit after undo drops the redo history.
  e.Undo();
  e.Assign(5, {"z", Eigen::Vector3d::Zero()});
  EXPECT_FALSE(e.CanRedo());
}

TEST(InspectorState, AnnotateANewHandEndToEnd) {
  TempDir dir;
  InspectorState s(std::nullopt);
  s.LoadHand("gripper3");
  ASSERT_NE(s.hand(), nullptr);
  const HandModel& hand = *s.hand();

  // The bundled keypoints were opened with the hand; start from nothing, as for a new hand.
  EXPECT_TRUE(s.editor().Complete());
  s.editor().Reset();
  // Pick slot 0 on finger a's distal link: it lands on that link, snapped to a graph vertex.
  s.selected_slot = 0;
  ASSERT_TRUE(PickPoint(s, LinkCentre(hand, "a_distal")));
  ASSERT_TRUE(s.editor().annotation().slots[0]);
  EXPECT_EQ(s.editor().annotation().slots[0]->link, "a_distal");
  EXPECT_EQ(s.selected_slot, 1) << "selection moves on to the next empty slot";
  EXPECT_FALSE(s.Pick(Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(1, 0, 0))) << "a ray into nothing misses";

  // The suggestion fills all six; a reorder and an undo behave.
  s.SuggestKeypoints();
  ASSERT_TRUE(s.editor().Complete());
  const std::string first = s.editor().annotation().slots[0]->link;
  s.editor().Move(0, 5);
  EXPECT_EQ(s.editor().annotation().slots[5]->link, first);
  s.editor().Undo();
  EXPECT_EQ(s.editor().annotation().slots[0]->link, first);

  // Refine slot 3 by picking again, and the palm centre.
  s.selected_slot = 3;
  ASSERT_TRUE(PickPoint(s, LinkCentre(hand, "b_proximal")));
  EXPECT_EQ(s.editor().annotation().slots[3]->link, "b_proximal");
  s.pick_palm = true;
  ASSERT_TRUE(PickPoint(s, LinkCentre(hand, "palm") + Eigen::Vector3d(0, 0, 0.005)));
  EXPECT_TRUE(s.editor().annotation().palm);

  // Save, then reopen in a fresh state: the same annotation comes back, nothing unsaved.
  EXPECT_TRUE(s.editor().Dirty());
  s.SaveKeypoints(dir / "gripper3_kp.json");
  EXPECT_FALSE(s.editor().Dirty());
  InspectorState reopened(std::nullopt);
  reopened.LoadHand("gripper3");
  reopened.OpenKeypoints(dir / "gripper3_kp.json");
  EXPECT_TRUE(reopened.editor().annotation() == s.editor().annotation());
  EXPECT_FALSE(reopened.editor().Dirty());
}

// Issue 26: annotation that cannot lose or misplace work.
TEST(InspectorState, AnnotationCannotLoseOrMisplaceWork) {
  TempDir dir;
  InspectorState s(std::nullopt);
  s.LoadHand("gripper3");
  const HandModel& hand = *s.hand();
  // The bundled keypoint file is never where Save writes by default.
  ASSERT_FALSE(s.keypoint_file().empty());
  EXPECT_NE(s.DefaultSavePath(), s.keypoint_file());
  EXPECT_EQ(s.DefaultSavePath().filename(), "gripper3_keypoints.json");

  // A click on keypoint 2's sphere selects it; nothing is added or moved.
  const Annotation before = s.editor().annotation();
  const auto T = LinkTransforms(hand, RestPose(hand));
  const Eigen::Vector3d p2 = T[hand.LinkIndex(before.slots[2]->link)] * before.slots[2]->p_link;
  s.selected_slot = 0;
  ASSERT_TRUE(PickPoint(s, p2));
  EXPECT_EQ(s.selected_slot, 2);
  EXPECT_TRUE(s.editor().annotation() == before);
  EXPECT_FALSE(s.editor().Dirty());
  // The hover names what a click on the bare surface would pick.
  const Eigen::Vector3d centre = LinkCentre(hand, "c_distal");
  const auto hover = s.Hover(centre + Eigen::Vector3d(0, -0.3, 0.05), Eigen::Vector3d(0, 0.3, -0.05));
  ASSERT_TRUE(hover);
  EXPECT_EQ(hover->link, "c_distal");

  // Two keypoints on one vertex: the app warns, Save refuses and writes nothing.
  s.editor().Assign(1, *before.slots[0]);
  const auto dup = dir / "dup.json";
  EXPECT_THROW(s.SaveKeypoints(dup), Error);
  EXPECT_FALSE(std::filesystem::exists(dup));
  s.UndoKeypoints();
  EXPECT_EQ(s.message(), "undid the last keypoint edit");
  EXPECT_TRUE(s.editor().annotation() == before);

  // Load hand refuses to drop unsaved edits; asked to discard them, it loads.
  s.editor().Clear(4);
  ASSERT_TRUE(s.editor().Dirty());
  EXPECT_THROW(s.LoadHand("gripper2"), Error);
  EXPECT_EQ(s.hand()->name(), "gripper3");
  EXPECT_FALSE(s.editor().annotation().slots[4]) << "the edit survives the refused load";
  s.LoadHand("gripper2", true);
  EXPECT_EQ(s.hand()->name(), "gripper2");

  // A hand given as a URDF in a writable folder saves beside it, under its own name.
  std::filesystem::copy(std::filesystem::path(GEOMATCH_SOURCE_DIR) / "assets/hands/gripper2/gripper2.urdf", dir / "my_jaws.urdf");
  s.LoadHand((dir / "my_jaws.urdf").string());
  EXPECT_EQ(s.DefaultSavePath(), dir / "my_jaws_keypoints.json");
}

TEST(InspectorState, IncompleteOrBadInputIsRefusedWithAMessage) {
  TempDir dir;
  InspectorState s(std::nullopt);
  EXPECT_THROW(s.SuggestKeypoints(), Error);  // no hand yet
  s.LoadHand(dir.Write("probe/probe.urdf", R"(<robot name="probe">
    <link name="base"><visual><geometry><box size="0.04 0.04 0.01"/></geometry></visual></link>
    <link name="f1"><visual><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></visual></link>
    <link name="f2"><visual><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></visual></link>
    <joint name="j1" type="revolute"><parent link="base"/><child link="f1"/><origin xyz="-0.015 0 0.005"/>
      <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="base"/><child link="f2"/><origin xyz="0.015 0 0.005"/>
      <axis xyz="0 -1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  </robot>)").string());
  ASSERT_NE(s.hand(), nullptr);
  EXPECT_EQ(s.hand()->name(), "probe");
  EXPECT_THROW(s.SaveKeypoints(dir / "x.json"), Error);  // nothing annotated yet
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
  s.SuggestKeypoints();  // a hand the project has never seen still gets a starting set
  EXPECT_TRUE(s.editor().Complete());
  s.SaveKeypoints(dir / "probe.json");
  EXPECT_THROW(s.OpenFile(dir / "notes.txt"), Error);
  EXPECT_THROW(s.SetPoseJson("[1, 2]"), Error);
  s.SetPoseJson(s.PoseJson());
}

TEST(InspectorState, JointsStayWithinLimitsAndTheSceneFollows) {
  InspectorState s(std::nullopt);
  s.LoadHand("gripper2");
  s.SetJoint(0, 5.0);
  EXPECT_DOUBLE_EQ(s.joints()[0], s.hand()->UpperLimits()[0]);
  s.LoadObject("box");
  const render::Scene scene = s.BuildScene();
  EXPECT_EQ(scene.meshes.size(), 4u);  // box + palm + 2 fingers
  EXPECT_EQ(scene.points.at(0).positions.size(), 1000u);
  EXPECT_EQ(scene.markers.size(), 7u);  // the bundled keypoints and the palm centre
  s.ResetPose();
  EXPECT_TRUE(s.joints().isApprox(s.hand()->RestJoints()));
}

TEST(InspectorState, IkReachesTargetsTakenFromAPose) {
  // The debugging loop of the IK panel: pose the hand, take its keypoints as targets, go back
  // to rest, solve; the hand returns to keypoints on the targets, and the scene shows them.
  TempDir dir;
  InspectorState s(std::nullopt);
  s.LoadHand("gripper3");
  EXPECT_THROW(s.SolveIk(), Error);  // no targets yet
  for (int d = 0; d < s.hand()->NumDof(); ++d) s.SetJoint(d, s.joints()[d] + 0.2);
  s.TargetsFromPose();
  const Eigen::VectorXd posed = s.joints();
  s.ResetPose();
  EXPECT_GT(s.IkErrors().maxCoeff(), 0.005);
  s.SolveIk();
  ASSERT_TRUE(s.ik_result());
  EXPECT_LT(s.IkErrors().maxCoeff(), 0.002);
  EXPECT_LT(s.ik_result()->max_error, 0.002);
  EXPECT_GT((s.joints() - s.hand()->RestJoints()).norm(), 0.1);
  const render::Scene scene = s.BuildScene();
  EXPECT_EQ(scene.markers.size(), 7u + 6u);  // keypoints, palm, and the six targets
  ASSERT_EQ(scene.lines.size(), 1u);          // residual segments
  EXPECT_EQ(scene.lines[0].points.size(), 12u);
  // The solved pose pastes back with its base placement.
  const std::string q = s.PoseJson();
  s.ResetPose();
  s.SetPoseJson(q);
  EXPECT_LT(s.IkErrors().maxCoeff(), 0.002);

  // Contacts from a file, dispatched by content when dropped; bad ones are refused.
  s.ClearIk();
  const auto contacts = dir.Write("c.json", R"({"hand": "gripper3", "contacts": [[0,0,0.1],[0,0,0.1],[0,0,0.1],[0,0,0.1],[0,0,0.1],[0,0,0.1]]})");
  s.OpenFile(contacts);
  ASSERT_TRUE(s.ik_targets());
  EXPECT_DOUBLE_EQ((*s.ik_targets())(3, 2), 0.1);
  EXPECT_THROW(s.OpenContacts(dir.Write("b.json", R"({"hand": "barrett", "contacts": []})")), Error);
  EXPECT_THROW(s.OpenContacts(dir.Write("f.json", R"({"contacts": [[0,0,0]]})")), Error);
  EXPECT_DOUBLE_EQ((*s.ik_targets())(3, 2), 0.1);  // a refused file leaves the targets alone

  // With normals the solve also starts against the palm contact's normal, as `geomatch ik`
  // does: out of reach, no start stops the search early, so twice the starts.
  const std::string far = R"([[0,0,2],[0,0,2],[0,0,2],[0,0,2],[0,0,2],[0,0,2]])";
  s.OpenContacts(dir.Write("n.json", R"({"hand": "gripper3", "contacts": )" + far + R"(, "normals": )" +
                                         R"([[0,0,1],[0,0,1],[0,0,1],[0,0,1],[0,0,1],[0,0,1]]})"));
  s.SolveIk();
  EXPECT_EQ(s.ik_result()->starts, 2 * s.ik_restarts);
  s.OpenContacts(dir.Write("m.json", R"({"hand": "gripper3", "contacts": )" + far + "}"));
  s.SolveIk();
  EXPECT_EQ(s.ik_result()->starts, s.ik_restarts);
}

TEST(InspectorState, ShakeTestRecordsAPlaybackOfTheCurrentGrasp) {
  InspectorState s(std::nullopt);
  s.LoadHand("gripper2");
  EXPECT_THROW(s.RunShake(), Error);  // no object
  s.LoadObject("box");
  // Jaws closed on the 5 cm box from below (as in test_sim): the grasp holds.
  s.SetPoseJson(R"({"q": [0, 0, -0.06, 1, 0, 0, 0, 1, 0, 0.0148, 0.0148]})");
  s.RunShake();
  ASSERT_TRUE(s.shake());
  EXPECT_TRUE(s.shake()->success) << s.shake()->failure;
  ASSERT_EQ(s.shake()->frames.size(), 501u);  // start + 200 settle + 6 x 50 push steps
  EXPECT_NE(s.message().find("held"), std::string::npos);
  // Playback: the scene shows the recorded state; the caption says where in the protocol.
  s.shake_time = 4.0;
  const render::Scene at4 = s.BuildScene();
  ASSERT_FALSE(at4.texts.empty());
  EXPECT_NE(at4.texts[0].text.find("push +x"), std::string::npos) << at4.texts[0].text;
  const Eigen::Matrix4f box_at4 = at4.meshes.at(0).model;
  EXPECT_TRUE(box_at4.isApprox(FrameAt(*s.shake(), 4.0).object.matrix().cast<float>()));
  EXPECT_GT(s.ShakeDisplacementNow(), 0.0);
  EXPECT_LT(s.ShakeDisplacementNow(), 0.02);
  s.shake_view = false;  // back to the pose itself
  EXPECT_TRUE(s.BuildScene().meshes.at(0).model.isIdentity());
  // Changing the pose drops the recording, which was of the old pose.
  s.SetJoint(0, 0.0);
  EXPECT_FALSE(s.shake());
  s.SetJoint(1, 0.0);
  s.RunShake();
  EXPECT_FALSE(s.shake()->success);  // both jaws open: the box drifts away
}

TEST(InspectorState, BrowsesADataSetWithItsContactLabels) {
  // A one-grasp data set: gripper2 squeezing the bundled box.
  TempDir dir;
  const HandModel hand = LoadHand("gripper2", std::nullopt);
  Manifest m;
  m.generator = {{"method", "test"}};
  ManifestHand mh;
  mh.dof = hand.NumDof();
  for (int d = 0; d < hand.NumDof(); ++d) mh.joints.push_back(hand.joints()[hand.DofJoint(d)].name);
  mh.keypoints = ReadJsonFile(*DefaultKeypointFile(hand));
  mh.keypoints_hash = HashText(mh.keypoints.dump());
  m.hands["gripper2"] = mh;
  m.objects["box"] = {"clouds/box.ply", 2048, "box"};
  UpdateManifest(dir.path(), m);
  std::filesystem::create_directories(dir / "clouds");
  WritePointCloud(dir / "clouds/box.ply", SampleSurface(LoadMesh(ResolveObject("box", std::nullopt)), 2048, 1).cloud);
  GraspRecord r;
  r.hand = "gripper2";
  r.object = "box";
  r.kept = true;
  r.q = (Eigen::VectorXd(11) << 0, 0, -0.06, 1, 0, 0, 0, 1, 0, 0.0148, 0.0148).finished();
  r.metrics = {{"test", {{"success", true}, {"displacement_m", {0.001, 0, 0, 0, 0, 0}}}}};
  {
    RecordWriter w(DatasetGraspsPath(dir.path(), "gripper2"));
    w.Append(r);
    r.attempt = 1;
    r.kept = false;  // rejected attempts are not browsed
    w.Append(r);
  }
  InspectorState s(std::nullopt);
  EXPECT_THROW(s.ShowDatasetGrasp("gripper2", "box", 0), Error);  // nothing open
  s.OpenDataset(dir.path());
  EXPECT_NE(s.message().find("1 kept grasps"), std::string::npos) << s.message();
  // The grasps table lists the kept grasps with their stored test results.
  EXPECT_TRUE(s.grasps_from_dataset());
  ASSERT_EQ(s.grasps().rows().size(), 1u);
  ASSERT_TRUE(s.grasps().rows()[0].held);
  EXPECT_TRUE(*s.grasps().rows()[0].held);
  EXPECT_EQ(s.grasps().rows()[0].object, "box");
  EXPECT_THROW(s.ShowDatasetGrasp("gripper3", "box", 0), Error);
  s.ShowDatasetGrasp("gripper2", "box", 5);  // clamped to the one grasp
  ASSERT_TRUE(s.dataset_grasp());
  EXPECT_EQ(s.dataset_index(), 0);
  EXPECT_EQ(s.hand()->name(), "gripper2");
  EXPECT_NEAR(s.joints()[0], 0.0148, 1e-12);
  EXPECT_NEAR(s.base().translation().z(), -0.06, 1e-12);
  // Jaw keypoints touch the box: in contact; the heatmap marks 20 points per contact keypoint.
  ASSERT_TRUE(s.labels());
  EXPECT_TRUE(s.labels()->in_contact[0]);
  EXPECT_TRUE(s.labels()->in_contact[1]);
  ASSERT_TRUE(s.heatmap());
  EXPECT_EQ(s.heatmap()->values.size(), 2048u);
  s.SetLabelKeypoint(0);
  EXPECT_FLOAT_EQ(std::accumulate(s.heatmap()->values.begin(), s.heatmap()->values.end(), 0.0f), 20.0f);
  const render::Scene scene = s.BuildScene();
  ASSERT_TRUE(scene.colorbar);
  EXPECT_NE(scene.colorbar->title.find("keypoint 0"), std::string::npos);
  // Choosing the table's row shows the same grasp, with its labels.
  s.record_on_select = false;
  s.SelectGrasp(0);
  EXPECT_EQ(s.selected_grasp(), 0);
  EXPECT_EQ(s.dataset_grasp(), &s.dataset()->records()[0]);
  EXPECT_TRUE(s.labels());
}

TEST(InspectorState, StepsThroughAPredictionKeypointByKeypoint) {
  // A predictions file as geomatch predict --maps writes it, made by hand: 8 points, one grasp.
  TempDir dir;
  nlohmann::json maps = {{"hand", "gripper2"}, {"object", "box"}};
  for (int v = 0; v < 8; ++v) maps["points"].push_back({0.01 * v, 0.0, 0.0});
  for (int i = 0; i < 6; ++i) maps["likelihood"].push_back(std::vector<float>(8, 0.1f * i));
  nlohmann::json marginals = nlohmann::json::array();
  for (int k = 1; k < 6; ++k) marginals.push_back(std::vector<float>(8, 0.5f));
  maps["grasps"].push_back({{"rank", 20}, {"vertices", {1, 2, 3, 4, 5, 6}}, {"marginals", marginals},
                            {"q", {0, 0, -0.06, 1, 0, 0, 0, 1, 0, 0.0148, 0.0148}}});
  const auto file = dir.Write("maps.json", maps.dump());
  InspectorState s(std::nullopt);
  EXPECT_THROW(s.ShowLikelihood(0), Error);
  s.OpenPrediction(file);
  EXPECT_EQ(s.hand()->name(), "gripper2");
  EXPECT_EQ(s.object_name(), "box");
  ASSERT_TRUE(s.heatmap());
  EXPECT_FLOAT_EQ(s.heatmap()->values[0], 0.0f);  // P_F of keypoint 0
  s.ShowLikelihood(4);
  EXPECT_FLOAT_EQ(s.heatmap()->values[3], 0.4f);
  // The map is painted on the object's surface with its colour bar; unticked, it is dots again.
  auto drawn = [&] {
    const render::Scene scene = s.BuildScene();
    int painted = 0, dots = 0;
    for (const auto& m : scene.meshes) painted += !m.geometry->colors.empty();
    for (const auto& p : scene.points) dots += !p.scalars.empty();
    EXPECT_TRUE(scene.colorbar);
    return std::make_pair(painted, dots);
  };
  EXPECT_EQ(drawn(), std::make_pair(1, 0));
  s.paint_heatmap = false;
  EXPECT_EQ(drawn(), std::make_pair(0, 1));
  s.paint_heatmap = true;
  s.ShowPredictionStep(0, 0);
  auto contact_markers = [&] {
    int n = 0;
    for (const auto& m : s.BuildScene().markers) n += m.label.rfind("C", 0) == 0;
    return n;
  };
  EXPECT_EQ(contact_markers(), 1);
  EXPECT_EQ(s.prediction_rank(0), 20);
  s.ShowPredictionStep(0, 3);  // M_3, after contacts 0..2
  EXPECT_EQ(contact_markers(), 4);
  EXPECT_NE(s.heatmap()->title.find("M_3"), std::string::npos);
  EXPECT_GT(s.base().translation().x(), 0.07);  // the hand stands beside the cloud
  EXPECT_EQ(s.selected_slot, 3);
  s.ShowPredictionStep(0, 9);  // clamped to the IK step: the hand at the grasp
  EXPECT_EQ(s.prediction_step(), 6);
  EXPECT_NEAR(s.base().translation().z(), -0.06, 1e-12);
  EXPECT_EQ(contact_markers(), 6);
  // Files that are not predictions, or do not fit together, are refused.
  EXPECT_THROW(s.OpenPrediction(dir.Write("x.json", R"({"points": []})")), Error);
  maps["likelihood"][2] = std::vector<float>(7, 0.f);
  EXPECT_THROW(s.OpenPrediction(dir.Write("y.json", maps.dump())), Error);
}

TEST(RecentFiles, NewestFirstAndPersistent) {
  TempDir dir;
  {
    RecentFiles r(dir / "cfg" / "recent.json");
    r.Add("a.urdf");
    r.Add("b.stl");
    r.Add("a.urdf");
    EXPECT_EQ(r.items(), (std::vector<std::string>{"a.urdf", "b.stl"}));
  }
  EXPECT_EQ(RecentFiles(dir / "cfg" / "recent.json").items().size(), 2u);
  dir.Write("bad.json", "{ not json");
  EXPECT_TRUE(RecentFiles(dir / "bad.json").items().empty());
}

}  // namespace
}  // namespace geomatch::app
