// End-to-end tests of the geomatch executable: exit codes, one-line errors, no partial output.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/json_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/hand/keypoints.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake.h"
#include "render/image.h"
#include "tests/app/cli_run.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

using testing::CliRun;
using testing::ExpectOneLineError;
using testing::Geomatch;

TEST(Cli, HelpListsTheSubcommands) {
  const CliRun run = Geomatch("--help");
  EXPECT_EQ(run.code, 0);
  for (const char* cmd : {"hand-info", "sample", "demo", "hands", "objects", "make-object", "render"}) {
    EXPECT_NE(run.output.find(cmd), std::string::npos) << cmd;
  }
  EXPECT_NE(Geomatch("").code, 0);  // a subcommand is required
}

TEST(Cli, HandInfoJsonDescribesTheHand) {
  const CliRun run = Geomatch("hand-info gripper3 --json");
  ASSERT_EQ(run.code, 0) << run.output;
  const auto j = nlohmann::json::parse(run.output);
  EXPECT_EQ(j["num_dof"], 6);
  EXPECT_EQ(j["rest_pose"].size(), 15u);
  EXPECT_EQ(j["joints"][0]["name"], "a_base_joint");
}

TEST(Cli, BadHandsGiveOneLineErrors) {
  TempDir dir;
  ExpectOneLineError(Geomatch("hand-info robonaut"), "unknown hand 'robonaut'");
  const auto dup = dir.Write("dup.urdf", "<robot name=\"r\"><link name=\"a\"/></robot></robot>\n");
  ExpectOneLineError(Geomatch("hand-info " + dup.string()), dup.string());
  const auto missing = dir.Write(
      "m.urdf", "<robot name=\"r\"><link name=\"a\"><visual><geometry><mesh filename=\"gone.stl\"/>"
                "</geometry></visual></link></robot>\n");
  ExpectOneLineError(Geomatch("hand-info " + missing.string()), "gone.stl");
}

TEST(Cli, SampleWritesTheCloud) {
  TempDir dir;
  const CliRun run = Geomatch("sample torus -n 2048 --seed 3 -o " + (dir / "t.ply").string());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_EQ(ReadPointCloud(dir / "t.ply").Size(), 2048);
}

TEST(Cli, BadMeshesFailWithoutWritingOutput) {
  TempDir dir;
  const auto out = (dir / "out.ply").string();
  ExpectOneLineError(Geomatch("sample " + dir.Write("empty.stl", "").string() + " -o " + out), "empty.stl");
  ExpectOneLineError(
      Geomatch("sample " + dir.Write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").string() + " -o " + out),
      "non-finite");
  ExpectOneLineError(Geomatch("sample " + (dir / "none.stl").string() + " -o " + out), "none.stl");
  ExpectOneLineError(Geomatch("sample box -o " + (dir.Write("plain", "a file") / "c.ply").string()), "plain/c.ply");
  EXPECT_FALSE(std::filesystem::exists(out));
  int leftovers = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) {
    leftovers += e.path().string().find(".tmp.") != std::string::npos;
  }
  EXPECT_EQ(leftovers, 0);
}

bool IsPng(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in && std::string(magic + 1, 3) == "PNG";
}

TEST(Cli, RenderWritesAPngHeadlessly) {
  TempDir dir;
  const auto cloud = (dir / "c.xyz").string();
  ASSERT_EQ(Geomatch("sample sphere -n 300 -o " + cloud).code, 0);
  std::string scalars;
  for (int i = 0; i < 300; ++i) scalars += std::to_string(i / 300.0) + "\n";
  const auto values = dir.Write("s.txt", scalars);
  const auto out = dir / "snap.png";
  const CliRun run = Geomatch("render --hand gripper2 --object sphere --cloud " + cloud + " --scalar " +
                              values.string() + " --view front,side,top --size 600x200 -o " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("osmesa"), std::string::npos) << run.output;
  EXPECT_TRUE(IsPng(out));
}

TEST(Cli, RenderRejectsBadInputWithoutWritingAnything) {
  TempDir dir;
  const auto out = (dir / "x.png").string();
  ExpectOneLineError(Geomatch("render --hand gripper2 --size 12x7000 -o " + out), "bad --size '12x7000'");
  ExpectOneLineError(Geomatch("render --hand gripper2 --size big -o " + out), "bad --size");
  ExpectOneLineError(Geomatch("render --hand gripper2 --view diagonal -o " + out), "unknown view 'diagonal'");
  ExpectOneLineError(Geomatch("render --hand gripper2 --backend vulkan -o " + out), "unknown render backend");
  ExpectOneLineError(Geomatch("render --object " + (dir / "no.stl").string() + " -o " + out), "no.stl");
  ExpectOneLineError(Geomatch("render --hand gripper2 -o " + (dir / "x.jpg").string()), ".png");
  const auto cloud = (dir / "c.xyz").string();
  ASSERT_EQ(Geomatch("sample sphere -n 10 -o " + cloud).code, 0);
  const auto few = dir.Write("few.txt", "0.1\n0.2\n");
  ExpectOneLineError(Geomatch("render --cloud " + cloud + " --scalar " + few.string() + " -o " + out),
                     "has 2 values, the cloud has 10 points");
  const auto pose = dir.Write("q.json", "{\"q\": [0, 0, 0]}");
  ExpectOneLineError(Geomatch("render --hand gripper2 --q " + pose.string() + " -o " + out), "needs 11");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Cli, DemoRunsTheWholeMainJobOnTheBuiltinDefault) {
  // --quick: the full pipeline (objects, synthesis, training, prediction, baselines, shake
  // tests, report) at its smallest; the real main job is the same code with more of each.
  TempDir dir;
  const auto out = dir / "demo";
  // With the experiments' options: Table 2 (--single), Table 3 (--robustness), the new hand and
  // the ablations.
  const CliRun run =
      Geomatch("demo --quick --single --robustness --new-hand gripper3 --ablations --candidates 2 -o " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  for (const char* line : {"GeoMatch", "random contacts + IK", "approach and close", "GeoMatch, noisy partial",
                           "GeoMatch, trained on the hand alone", "without it (zero-shot)",
                           "fine-tuned on 2 per object", "within the hand's keypoint reach", "weighted 1 in IK", "GeoMatch, best of 2 AR chains",
                           "random contacts + IK, best of 2", "approach and close, best of 2", "report: "}) {
    EXPECT_NE(run.output.find(line), std::string::npos) << line << "\n" << run.output;
  }
  for (const char* f : {"report.md", "index.html", "model/loss.png", "eval-geomatch.json", "eval-random.json",
                        "eval-approach.json", "snapshots/gripper2-box_45x35x70.grasp.png",
                        "snapshots/gripper3-box_45x35x70.pf0.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
  EXPECT_TRUE(IsPng(out / "snapshots/gripper2-box_45x35x70.grasp.png"));
  std::ifstream in(out / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| gripper2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("training objects: 2 (2 synthesised grasps each per hand)"), std::string::npos) << md;
  EXPECT_NE(md.find("![loss curve](model/loss.png)"), std::string::npos) << md;
  for (const char* section : {"## Success on held-out objects", "## Single- vs multi-embodiment (Table 2)",
                              "## Robustness to the input cloud (Table 3)", "## New hand gripper3",
                              "## Ablations of decoding and IK", "## Best of 2 tries by touch"}) {
    EXPECT_NE(md.find(section), std::string::npos) << section << "\n" << md;
  }
  // Every method was shake-tested on 2 grasps (--quick: ranks 0 and 20) per hand and held-out
  // object (2 hands x 1 object); the new-hand models on gripper3 only.
  for (const char* method : {"geomatch", "random", "approach", "geomatch-single", "geomatch-noisy",
                             "geomatch-partial", "geomatch-noisy-partial", "geomatch-reach",
                             "geomatch-weight1", "geomatch-best2", "random-best2", "approach-best2"}) {
    std::ifstream r(out / (std::string("eval-") + method + ".json"));
    EXPECT_EQ(nlohmann::json::parse(r)["grasps"].size(), 4u) << method;
  }
  for (const char* method : {"geomatch-new-0", "geomatch-new-2"}) {
    std::ifstream r(out / (std::string("eval-") + method + ".json"));
    const auto grasps = nlohmann::json::parse(r)["grasps"];
    EXPECT_EQ(grasps.size(), 2u) << method;
    for (const auto& g : grasps) EXPECT_EQ(g["hand"], "gripper3") << method;
  }
  EXPECT_TRUE(std::filesystem::exists(out / "model-without-gripper3/best.pt"));
  EXPECT_TRUE(std::filesystem::exists(out / "model-gripper3-n2/best.pt"));
  // On an existing data set: nothing synthesised, and the report says what it trained on.
  const auto reused = dir / "reused";
  const CliRun again = Geomatch("demo --quick --dataset " + (out / "dataset").string() + " --test-objects " +
                                (out / "objects" / "box_45x35x70.obj").string() + " -o " + reused.string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(again.output.find("synthesise"), std::string::npos) << again.output;
  std::ifstream reused_in(reused / "report.md");
  const std::string reused_md((std::istreambuf_iterator<char>(reused_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(reused_md.find("trained on the existing data set " + (out / "dataset").string()), std::string::npos)
      << reused_md;
  ExpectOneLineError(Geomatch("demo --quick --hands gripper9 -o " + (dir / "bad").string()), "unknown hand 'gripper9'");
  ExpectOneLineError(Geomatch("demo --quick --new-hand gripper9 -o " + (dir / "bad").string()),
                     "--new-hand 'gripper9' must be one of");
}

// The comparison at equal effort (demo --tries) at its smallest: two try counts, two training
// seeds, both physics protocols; every method's best-of-k grasps tested under each, and the
// report's tables and curves.
TEST(Cli, DemoComparesTheMethodsAgainstTheirNumberOfTries) {
  TempDir dir;
  const auto out = dir / "demo";
  // Trained on grasps whose contacts lie within 15 mm of a keypoint (synth --keypoint-radius).
  // --ceiling 1: one held grasp per hand and held-out object under each protocol, its own contacts
  // through the pose step.
  const CliRun run = Geomatch("demo --quick --tries 1,2 --seeds 2 --protocols gendexgrasp,gravity --keypoint-radius 0.015 "
                              "--ceiling 1 -o " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("train the cpu preset with seed 43"), std::string::npos) << run.output;
  EXPECT_TRUE(std::filesystem::exists(out / "model-seed43/best.pt"));
  for (const char* method : {"geomatch", "random", "approach"}) {
    for (const char* protocol : {"gendexgrasp", "gravity"}) {
      // 2 hands x 1 held-out object x 2 grasps x 2 seeds, each at k = 1 and k = 2.
      std::ifstream r(out / (std::string("eval-tries-") + method + "-" + protocol + ".json"));
      const auto report = nlohmann::json::parse(r);
      EXPECT_EQ(report["grasps"].size(), 16u) << method << " " << protocol;
      EXPECT_EQ(report["shake_test_protocol"], protocol);
    }
    std::ifstream g(out / (std::string("grasps-tries-") + method + ".json"));
    const auto joined = nlohmann::json::parse(g);
    int one = 0;
    for (const auto& e : joined["grasps"]) one += e["tries"] == 1;
    EXPECT_EQ(one, 8) << method;
  }
  for (const char* protocol : {"gendexgrasp", "gravity"}) {
    // 2 hands x 1 held-out object x 1 truth grasp, tested under the protocol it was kept under.
    std::ifstream r(out / (std::string("eval-truth-") + protocol + ".json"));
    const auto report = nlohmann::json::parse(r);
    EXPECT_EQ(report["grasps"].size(), 2u) << protocol;
    EXPECT_EQ(report["shake_test_protocol"], protocol);
    EXPECT_TRUE(std::filesystem::exists(out / (std::string("truth-") + protocol) / "manifest.json")) << protocol;
  }
  std::ifstream in(out / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* text : {"## Success against tries, gendexgrasp protocol", "## Success against tries, gravity protocol",
                           "| **all** | true contacts + IK (a perfect predictor, 1 try) | ",
                           "- the pose step's ceiling: 1 grasp(s) per hand and object that hold under this protocol",
                           "| **all** | GeoMatch | ", "| random contacts + IK | 43 | ", "GeoMatch with 1 against random with 2",
                           "](tries/gravity.png)", "](tries/gendexgrasp-gripper3.png)",
                           "grasps each per hand, contacts within 15 mm of a keypoint)"}) {
    EXPECT_NE(md.find(text), std::string::npos) << text << "\n" << md;
  }
  for (const char* png : {"tries/gendexgrasp.png", "tries/gravity.png", "tries/gravity-gripper2.png"}) {
    EXPECT_TRUE(IsPng(out / png)) << png;
  }
  // The same command again redoes nothing it finished (each step's record names its arguments and
  // inputs); other try counts redo the comparison's steps only.
  const CliRun again = Geomatch("demo --quick --tries 1,2 --seeds 2 --protocols gendexgrasp,gravity --keypoint-radius 0.015 "
                                "--ceiling 1 -o " + out.string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("shake test (gravity): approach and close, best of 1,2 tries (done before)"), std::string::npos)
      << again.output;
  EXPECT_EQ(again.output.find("eval: "), std::string::npos) << again.output;
  // A sampled first chain and the spread score change GeoMatch's tries only: the main table's grasps stay done.
  const CliRun other = Geomatch("demo --quick --tries 1,3 --seeds 2 --protocols gravity --keypoint-radius 0.015 "
                                "--first-chain sampled --spread 1.5 -o " + out.string());
  ASSERT_EQ(other.code, 0) << other.output;
  EXPECT_NE(other.output.find("shake test: GeoMatch (done before)"), std::string::npos) << other.output;
  EXPECT_EQ(other.output.find("best of 1,3 tries (done before)"), std::string::npos) << other.output;
  std::ifstream oin(out / "report.md");
  const std::string omd((std::istreambuf_iterator<char>(oin)), std::istreambuf_iterator<char>());
  EXPECT_NE(omd.find("every GeoMatch try is a sampled chain"), std::string::npos) << omd;
  EXPECT_EQ(md.find("every GeoMatch try is a sampled chain"), std::string::npos);
  EXPECT_NE(omd.find("scored with a one-sidedness weight of 1.5 (predict --spread)"), std::string::npos) << omd;
  EXPECT_EQ(md.find("one-sidedness weight"), std::string::npos);
  ExpectOneLineError(Geomatch("demo --quick --tries 1 --spread -2 -o " + (dir / "bad").string()), "--spread");
  ExpectOneLineError(Geomatch("demo --quick --tries 1 --spread nan -o " + (dir / "bad").string()), "--spread");
  EXPECT_FALSE(std::filesystem::exists(dir / "bad" / "dataset"));
  ExpectOneLineError(Geomatch("demo --quick --tries 1 --first-chain best -o " + (dir / "bad").string()), "--first-chain");
  ExpectOneLineError(Geomatch("demo --quick --ceiling 1 -o " + (dir / "bad").string()), "--ceiling");
  ExpectOneLineError(Geomatch("demo --quick --tries 1 --ceiling -1 -o " + (dir / "bad").string()), "--ceiling");
  ExpectOneLineError(Geomatch("demo --quick --tries 0 -o " + (dir / "bad").string()), "not a try count");
  ExpectOneLineError(Geomatch("demo --quick --tries 1 --protocols shaken -o " + (dir / "bad").string()), "shaken");
}

// Issue 26: onboarding a new hand from its URDF alone, at its smallest: a copied mimic gripper,
// suggested keypoints, a tiny data set, one epoch from scratch (no --model), one held-out
// object; then a rerun that redoes nothing it finished.
TEST(Cli, OnboardTakesANewMimicHandFromItsUrdfToAReportAndResumes) {
  TempDir dir;
  const std::filesystem::path source = std::filesystem::path(GEOMATCH_SOURCE_DIR) / "assets/hands/mimic_slider/mimic_slider.urdf";
  std::filesystem::copy(source, dir / "jaws.urdf");
  const auto out = dir / "onboard";
  const std::string args = "onboard " + (dir / "jaws.urdf").string() + " --per-object 2 --epochs 1 --ranks 0,5 " +
                           "--train-objects box,cylinder --test-objects sphere -j 2 -o " + out.string();
  const CliRun run = Geomatch(args);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("check jaws: 1 actuated joint(s), 1 coupled"), std::string::npos) << run.output;
  for (const char* f : {"keypoints.json", "contact_sheet.png", "dataset/manifest.json", "model/best.pt", "eval-tuned.json",
                        "snapshots/tuned-sphere.png", "report.md"}) {
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
  std::ifstream in(out / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("# Onboarding jaws"), std::string::npos) << md;
  EXPECT_NE(md.find("| trained | "), std::string::npos) << md;
  EXPECT_NE(md.find("1 actuated joint(s), 1 coupled (mimic)"), std::string::npos) << md;
  const auto first = std::filesystem::last_write_time(out / "eval-tuned.json");
  const CliRun again = Geomatch(args);
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("(done before)"), std::string::npos) << again.output;
  EXPECT_EQ(std::filesystem::last_write_time(out / "eval-tuned.json"), first);
  // A URDF that does not exist fails before any work, in one line.
  ExpectOneLineError(Geomatch("onboard nope.urdf -o " + (dir / "x").string()), "nope.urdf");
}

// Issue 47: a gripper as its maker published it, mimic limits contradicting the multiplier. It
// does not load until the documented choice is made beside its URDF; then it onboards, warned
// about, and its data set records the choice.
TEST(Cli, OnboardTakesAGripperWhoseMimicLimitsContradictItsMultiplier) {
  TempDir dir;
  std::filesystem::copy(
      std::filesystem::path(GEOMATCH_SOURCE_DIR) / "assets/hands/parallel_flip/parallel_flip.urdf",
      dir / "jaws.urdf");
  const auto out = dir / "onboard";
  const std::string args = "onboard " + (dir / "jaws.urdf").string() +
                           " --per-object 2 --epochs 1 --ranks 0 " +
                           "--train-objects box --test-objects sphere -j 2 -o " + out.string();
  ExpectOneLineError(
      Geomatch(args),
      "\"mimic_limits\": \"follow\" in the hand's profile (jaws.profile.json beside the URDF)");
  EXPECT_FALSE(std::filesystem::exists(out));
  dir.Write("jaws.profile.json", R"({"mimic_limits": "follow"})");
  const CliRun run = Geomatch(args);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find(
                "warning: joint 'right_jaw_joint' follows 'left_jaw_joint' x -1 over [-0.04, 0]"),
            std::string::npos)
      << run.output;
  const nlohmann::json manifest = ReadJsonFile(out / "dataset/manifest.json");
  EXPECT_EQ(manifest.at("hands").at("jaws").at("mimic_limits"), "follow");
  EXPECT_TRUE(std::filesystem::exists(out / "report.md"));
}

TEST(Cli, DataHandsLoadFromTheCommandLine) {
  GEOMATCH_REQUIRE_DATA(data);
  for (const auto& info : testing::kDataHands) {
    const CliRun run = Geomatch(std::string("hand-info ") + info.name + " --json --data " + data->string());
    ASSERT_EQ(run.code, 0) << run.output;
    const auto j = nlohmann::json::parse(run.output);
    EXPECT_EQ(j["num_dof"], info.dof);
    int wrist = 0;
    for (const auto& joint : j["joints"]) wrist += joint.value("wrist", false);
    EXPECT_EQ(wrist, std::string(info.name) == "shadowhand" ? 2 : 0) << info.name;
  }
  const CliRun text = Geomatch("hand-info shadowhand --data " + data->string());
  ASSERT_EQ(text.code, 0) << text.output;
  EXPECT_NE(text.output.find("WRJ1"), std::string::npos);
  EXPECT_NE(text.output.find("wrist (the shake test's refinement leaves it)"), std::string::npos);
  ExpectOneLineError(Geomatch("hands --data /no/such/folder"), "/no/such/folder");
}

// Contacts that gripper3 can reach exactly: its keypoints at a bent, moved pose.
std::string ReachableContactsJson() {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  Eigen::VectorXd joints = hand.RestJoints();
  joints.array() += 0.15;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(0.02, -0.01, 0.05);
  base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const auto p = KeypointPositions(hand, keypoints, LinkTransforms(hand, MakePose(hand, base, joints)));
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < p.rows(); ++i) rows.push_back({p(i, 0), p(i, 1), p(i, 2)});
  return nlohmann::json({{"hand", "gripper3"}, {"contacts", rows}}).dump();
}

TEST(Cli, IkSolvesContactsAndWritesARenderablePose) {
  TempDir dir;
  const auto contacts = dir.Write("contacts.json", ReachableContactsJson());
  const auto out = dir / "q.json";
  const CliRun run = Geomatch("ik --hand gripper3 --object sphere --contacts " + contacts.string() + " --out " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("ik gripper3: rms"), std::string::npos) << run.output;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["q"].size(), 15u);
  EXPECT_LT(j["ik"]["max_error_m"].get<double>(), 0.002);
  EXPECT_EQ(j["ik"]["keypoint_errors_m"].size(), 6u);
  EXPECT_GE(j["ik"]["starts"].get<int>(), 1);
  EXPECT_FALSE(j["ik"]["termination"].get<std::string>().empty());
  // The result is a pose file the renderer takes as it is.
  const auto png = dir / "ik.png";
  const CliRun render = Geomatch("render --hand gripper3 --q " + out.string() + " --size 160x120 -o " + png.string());
  EXPECT_EQ(render.code, 0) << render.output;
  EXPECT_TRUE(std::filesystem::exists(png));
}

// Issue 26: a new hand given only as a URDF file outside the project, with a four-bar linkage of
// mimic joints. Its files name it by path, relative to themselves, and ik -> eval -> render take
// them as they are.
TEST(Cli, AMimicHandGivenAsAUrdfPathRoundTripsThroughIkEvalAndRender) {
  TempDir dir;
  const std::filesystem::path source = std::filesystem::path(GEOMATCH_SOURCE_DIR) / "assets/hands/fourbar_gripper";
  std::filesystem::create_directories(dir / "hand");
  std::filesystem::copy(source / "meshes", dir / "hand/meshes", std::filesystem::copy_options::recursive);
  std::filesystem::copy(source / "fourbar_gripper.urdf", dir / "hand/my_gripper.urdf");
  const std::string urdf = (dir / "hand/my_gripper.urdf").string();
  const HandModel hand = LoadHand(urdf, std::nullopt);
  ASSERT_EQ(hand.NumDof(), 1);
  // The bundled four-bar keypoints, renamed for the new hand.
  std::ifstream kin(std::filesystem::path(GEOMATCH_SOURCE_DIR) / "assets/keypoints/fourbar_gripper.json");
  nlohmann::json kj = nlohmann::json::parse(kin);
  kj["hand"] = "my_gripper";
  const auto keypoint_file = dir.Write("hand/keypoints.json", kj.dump());
  // Contacts: the keypoints of the jaws squeezing the bundled box (as the shake test's own case).
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(0, 0, -0.09);
  const KeypointSet keypoints = LoadKeypoints(keypoint_file, hand);
  const auto p = KeypointPositions(hand, keypoints, LinkTransforms(hand, MakePose(hand, base, Eigen::VectorXd::Constant(1, 0.49))));
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < p.rows(); ++i) rows.push_back({p(i, 0), p(i, 1), p(i, 2)});
  const auto contacts = dir.Write("contacts.json", nlohmann::json({{"contacts", rows}}).dump());
  std::filesystem::create_directories(dir / "out");
  const auto pose = dir / "out/pose.json";
  const CliRun ik = Geomatch("ik --hand " + urdf + " --object box --keypoints " + keypoint_file.string() + " --contacts " +
                             contacts.string() + " -o " + pose.string());
  ASSERT_EQ(ik.code, 0) << ik.output;
  std::ifstream pin(pose);
  const auto pj = nlohmann::json::parse(pin);
  EXPECT_EQ(pj["hand"], "../hand/my_gripper.urdf");  // relative to the pose file: shorter
  EXPECT_EQ(pj["q"].size(), 10u);                     // 9 + the one actuated joint
  EXPECT_LT(pj["ik"]["max_error_m"].get<double>(), 0.002);
  // eval runs in the test's folder, not the pose file's: the recorded path resolves against the file.
  const CliRun eval = Geomatch("eval --grasps " + pose.string() + " -o " + (dir / "out/report.json").string());
  ASSERT_EQ(eval.code, 0) << eval.output;
  std::ifstream rin(dir / "out/report.json");
  const auto report = nlohmann::json::parse(rin);
  ASSERT_EQ(report["grasps"].size(), 1u);
  EXPECT_TRUE(report["grasps"][0]["success"].get<bool>()) << report["grasps"][0].dump();
  const auto png = dir / "out/pose.png";
  const CliRun render = Geomatch("render --hand " + urdf + " --q " + pose.string() + " --object box --size 160x120 -o " +
                                 png.string());
  EXPECT_EQ(render.code, 0) << render.output;
  EXPECT_TRUE(std::filesystem::exists(png));
}

TEST(Cli, IkRejectsBadInputWithoutWritingAnything) {
  TempDir dir;
  const auto out = dir / "q.json";
  const auto five = dir.Write("five.json", "{\"contacts\": [[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}");
  ExpectOneLineError(Geomatch("ik --hand gripper3 --contacts " + five.string() + " --out " + out.string()),
                     "five.json");
  const auto nan = dir.Write("nan.json", "{\"contacts\": [[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,NaN]]}");
  ExpectOneLineError(Geomatch("ik --hand gripper3 --contacts " + nan.string() + " --out " + out.string()), "nan.json");
  const auto good = dir.Write("good.json", ReachableContactsJson());
  ExpectOneLineError(Geomatch("ik --hand no_such_hand --contacts " + good.string() + " --out " + out.string()),
                     "no_such_hand");
  ExpectOneLineError(Geomatch("ik --hand gripper2 --contacts " + good.string() + " --out " + out.string()),
                     "'gripper3', not 'gripper2'");
  ExpectOneLineError(Geomatch("ik --hand gripper3 --penetration --contacts " + good.string() + " --out " + out.string()),
                     "--penetration needs --object");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// gripper2 around the bundled box: jaws squeezing (holds) and wide open (fails).
nlohmann::json TwoBoxGrasps() {
  auto grasp = [](double jaw) {
    return nlohmann::json{{"hand", "gripper2"}, {"object", "box"}, {"q", {0, 0, -0.06, 1, 0, 0, 0, 1, 0, jaw, jaw}}};
  };
  return {grasp(0.0148), grasp(0.0), grasp(0.0148), grasp(0.0)};
}

std::string TwoBoxGraspsJson() { return nlohmann::json{{"grasps", TwoBoxGrasps()}}.dump(); }

TEST(Cli, ShakeBenchTimesTheTestAndCountsFlipsAgainstAFinerStep) {
  TempDir dir;
  const auto grasps = dir.Write("grasps.json", TwoBoxGraspsJson());
  const auto out = dir / "bench.json";
  const CliRun run = Geomatch("shake-bench --grasps " + grasps.string() + " --fine 2 --contacts-per-sphere 1 -o " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  // Two distinct poses of gripper2 (the repeats are left out); the squeeze holds under all three
  // settings and the open jaws fail under all three.
  EXPECT_NE(run.output.find("| gripper2 | 2 |"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("| 0 | 0 | 1 / 1 / 1 |"), std::string::npos) << run.output;
  const nlohmann::json bench = ReadJsonFile(out);
  ASSERT_EQ(bench["grasps"].size(), 2u);
  EXPECT_EQ(bench["candidate"]["contacts_per_sphere"], 1);
  EXPECT_EQ(bench["reference_substeps"], 8);
  EXPECT_TRUE(bench["grasps"][0]["reference"]["held"].get<bool>());
  EXPECT_FALSE(bench["grasps"][1]["reference"]["held"].get<bool>());
  // The reference verdicts of an earlier run are reused, for the same grasps only.
  const CliRun again = Geomatch("shake-bench --grasps " + grasps.string() + " --fine 2 --per-hand 1 --reference " +
                                out.string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("| gripper2 | 1 |"), std::string::npos) << again.output;
  const auto other = dir.Write("other.json", nlohmann::json{{"grasps", {TwoBoxGrasps()[1]}}}.dump());
  ExpectOneLineError(Geomatch("shake-bench --grasps " + other.string() + " --fine 2 --reference " + out.string()),
                     "is not a shake-bench run of these grasps");
  ExpectOneLineError(Geomatch("shake-bench --grasps " + grasps.string() + " --fine 4 --reference " + out.string()),
                     "is not a shake-bench run of these grasps");
  EXPECT_NE(Geomatch("shake-bench --grasps " + grasps.string() + " --contacts-per-sphere 5").code, 0);
  ExpectOneLineError(Geomatch("shake-bench --grasps " + (dir / "missing.json").string()), "missing.json");
}

TEST(Cli, EvalReportsSuccessAndShardsMergeToTheWhole) {
  TempDir dir;
  const auto grasps = dir.Write("grasps.json", TwoBoxGraspsJson());
  const CliRun run = Geomatch("eval --grasps " + grasps.string() + " -j 2 -o " + (dir / "all.json").string());
  ASSERT_EQ(run.code, 0) << run.output;
  // Grasps 2 and 3 repeat 0 and 1: each pose is tested once (progress counts the tests), and
  // the copies get the first test's outcome.
  EXPECT_NE(run.output.find("2/2 grasps"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("2 grasps repeat an earlier pose"), std::string::npos) << run.output;
  std::ifstream in(dir / "all.json");
  const auto all = nlohmann::json::parse(in);
  for (int i = 2; i < 4; ++i) {
    EXPECT_EQ(all["grasps"][i]["index"], i);
    EXPECT_EQ(all["grasps"][i]["displacement_m"], all["grasps"][i - 2]["displacement_m"]);
  }
  EXPECT_DOUBLE_EQ(all["hands"]["gripper2"]["success_rate"].get<double>(), 50.0);
  ASSERT_EQ(all["grasps"].size(), 4u);
  EXPECT_TRUE(all["grasps"][0]["success"].get<bool>());
  EXPECT_FALSE(all["grasps"][1]["success"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(dir / "all.md"));
  // Two shards, merged, give the same outcomes as the whole batch.
  for (int i = 0; i < 2; ++i) {
    const CliRun shard = Geomatch("eval --grasps " + grasps.string() + " --shard " + std::to_string(i) + "/2 -j 1 -o " +
                                  (dir / ("s" + std::to_string(i) + ".json")).string());
    ASSERT_EQ(shard.code, 0) << shard.output;
  }
  const CliRun merge = Geomatch("eval --merge " + (dir / "s0.json").string() + " " + (dir / "s1.json").string() +
                                " -o " + (dir / "merged.json").string());
  ASSERT_EQ(merge.code, 0) << merge.output;
  std::ifstream min(dir / "merged.json");
  const auto merged = nlohmann::json::parse(min);
  ASSERT_EQ(merged["grasps"].size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(merged["grasps"][i]["success"], all["grasps"][i]["success"]);
    EXPECT_EQ(merged["grasps"][i]["displacement_m"], all["grasps"][i]["displacement_m"]);  // deterministic
  }
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " " + (dir / "s0.json").string() +
                              " -o " + (dir / "dup.json").string()),
                     "is also in");
  // A shard from another revision of the shake test is refused, not mixed in.
  EXPECT_EQ(merged["shake_test_revision"].get<int>(), kShakeTestRevision);
  nlohmann::json old_shard = nlohmann::json::parse(std::ifstream(dir / "s1.json"));
  old_shard["shake_test_revision"] = kShakeTestRevision - 1;
  const auto old_file = dir.Write("old.json", old_shard.dump());
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " " + old_file.string() + " -o " +
                              (dir / "mixed.json").string()),
                     "shake test revision");
  EXPECT_FALSE(std::filesystem::exists(dir / "mixed.json"));
  old_shard.erase("shake_test_revision");
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " " +
                              dir.Write("older.json", old_shard.dump()).string() + " -o " + (dir / "mixed.json").string()),
                     "records no shake test revision");
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " " + dir.Write("list.json", "[1, 2]").string() +
                              " -o " + (dir / "mixed.json").string()),
                     "not an evaluation report");
  // Issue 27, family 2: a missing shard, a shard with grasps removed, and shards of two batches
  // are refused, not merged into wrong success rates.
  EXPECT_EQ(merged["batch"]["size"].get<int>(), 4);
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " -o " + (dir / "mixed.json").string()),
                     "the shards hold 2 of the batch's 4 grasps");
  nlohmann::json trimmed = nlohmann::json::parse(std::ifstream(dir / "s1.json"));
  trimmed["grasps"].erase(trimmed["grasps"].begin());
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " " + dir.Write("trim.json", trimmed.dump()).string() +
                              " -o " + (dir / "mixed.json").string()),
                     "missing grasp 1");
  nlohmann::json other = nlohmann::json::parse(std::ifstream(dir / "s1.json"));
  other["batch"]["id"] = "0123456789abcdef";
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " " + dir.Write("other.json", other.dump()).string() +
                              " -o " + (dir / "mixed.json").string()),
                     "is a shard of another batch");
  other.erase("batch");
  ExpectOneLineError(Geomatch("eval --merge " + (dir / "s0.json").string() + " " + dir.Write("nobatch.json", other.dump()).string() +
                              " -o " + (dir / "mixed.json").string()),
                     "records no batch identity");
  EXPECT_FALSE(std::filesystem::exists(dir / "mixed.json"));
}

// Issue 27's families 5-7: a degenerate pose never reaches the physics, an output that cannot be
// written fails before any work, and counts that make no sense are refused.
TEST(Cli, BadPosesUnwritableOutputsAndNonsenseCountsFailBeforeAnyWork) {
  TempDir dir;
  const std::string rest = "[0,0,0.2, 1,0,0, 0,1,0, 0.01,0.01]";
  const std::string flat = "[0,0,0.2, 0,0,0, 0,1,0, 0.01,0.01]", huge = "[0,0,0.2, 1e300,0,0, 0,1,0, 0.01,0.01]",
                    parallel = "[0,0,0.2, 1,0,0, 2,0,0, 0.01,0.01]";
  for (const std::string& q : {flat, huge, parallel}) {
    const auto grasps = dir.Write("bad.json", R"({"grasps": [{"hand": "gripper2", "object": "box", "q": )" + rest +
                                                   R"(}, {"hand": "gripper2", "object": "box", "q": )" + q + "}]}");
    ExpectOneLineError(Geomatch("eval --grasps " + grasps.string() + " -j 1 -o " + (dir / "r.json").string()),
                       "grasp 1: hand 'gripper2': pose rotation");
    EXPECT_FALSE(std::filesystem::exists(dir / "r.json"));
  }
  const auto good = dir.Write("good.json", R"({"grasps": [{"hand": "gripper2", "object": "box", "q": )" + rest + "}]}");
  const auto plain = dir.Write("plain", "a regular file");
  const std::string through = (plain / "r.json").string();
  const auto t0 = std::chrono::steady_clock::now();
  ExpectOneLineError(Geomatch("eval --grasps " + good.string() + " -j 1 -o " + through), through);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);  // no physics ran
  ExpectOneLineError(Geomatch("baseline --hand gripper2 --object box -o " + through), through);
  ExpectOneLineError(Geomatch("synth --hand gripper2 --objects box -o " + (plain / "ds").string()), "plain");
  ExpectOneLineError(Geomatch("train --dataset " + dir.path().string() + " --epochs 0 -o " + (dir / "run").string()),
                     "--epochs");
  EXPECT_FALSE(std::filesystem::exists(dir / "run"));
  // One mesh file given as --objects is that object, not a list of names read from the file.
  const std::string mesh = std::string(GEOMATCH_SOURCE_DIR) + "/assets/objects/box.obj";
  const CliRun synth = Geomatch("synth --hand gripper2 --objects " + mesh + " --per-object 1 -j 1 -o " + (dir / "ds").string());
  EXPECT_EQ(synth.code, 0) << synth.output;
  EXPECT_NE(Geomatch("dataset info " + (dir / "ds").string()).output.find("box"), std::string::npos);
}

TEST(Cli, RenderDrawsAGraspAtATimeOfItsShakeTest) {
  // The open gripper lets the box drift: its state at the end of the test looks different from
  // its start; the same time renders the same picture twice (the test is deterministic).
  TempDir dir;
  const auto open = dir.Write("open.json", R"({"q": [0, 0, -0.06, 1, 0, 0, 0, 1, 0, 0, 0]})");
  auto render = [&](const std::string& time, const std::string& name) {
    const CliRun run = Geomatch("render --hand gripper2 --object box --q " + open.string() + " --shake-time " + time +
                                " --no-grid --size 320x240 --view front -o " + (dir / name).string());
    EXPECT_EQ(run.code, 0) << run.output;
    EXPECT_NE(run.output.find("shake test: failed: object moved"), std::string::npos) << run.output;
    return render::ReadPng(dir / name);
  };
  const render::Image start = render("0", "a.png"), again = render("0", "b.png"), end = render("8.3", "c.png");
  EXPECT_DOUBLE_EQ(render::FractionWithin(start, again, 0), 1.0);
  EXPECT_LT(render::FractionWithin(start, end, 8), 0.98);
  ExpectOneLineError(Geomatch("render --hand gripper2 --q " + open.string() + " --shake-time 1 -o " +
                              (dir / "x.png").string()),
                     "--shake-time needs --hand and --object");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

// The grasps file's records, sorted, without wall times: what must not depend on scheduling.
std::vector<std::string> RecordsWithoutTimes(const std::filesystem::path& file) {
  std::vector<std::string> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j["metrics"].erase("seconds");
    j["metrics"].erase("cpu_seconds");
    rows.push_back(j.dump());
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

TEST(Cli, SynthResumesAfterAKillWithTheSameRecordsAndEvalConfirmsThem) {
  TempDir dir;
  const std::string args = "synth --hand gripper2 --objects box,torus --per-object 3 -j 2 -o ";
  const auto whole = dir / "whole", killed = dir / "killed";
  const CliRun run = Geomatch(args + whole.string());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("gripper2: 6 grasps kept"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("6/6 grasps"), std::string::npos) << run.output;  // progress

  // Kill a second run as soon as it has committed something, tear its last line as a crash
  // mid-write would, and run the same command again.
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string command = std::string(GEOMATCH_CLI) + " " + args + killed.string() + " > /dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto file = killed / "grasps" / "gripper2.jsonl";
  for (int i = 0; i < 400 && !(std::filesystem::exists(file) && std::filesystem::file_size(file) > 0); ++i) ::usleep(10000);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  std::ofstream(file, std::ios::app) << R"({"hand":"gripper2","obj)";
  const CliRun resumed = Geomatch(args + killed.string());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("torn last record"), std::string::npos) << resumed.output;
  EXPECT_EQ(RecordsWithoutTimes(file), RecordsWithoutTimes(whole / "grasps" / "gripper2.jsonl"));

  // Every kept grasp holds when the physics test runs again.
  const CliRun eval = Geomatch("eval --dataset " + killed.string() + " -j 2 -o " + (dir / "r.json").string());
  ASSERT_EQ(eval.code, 0) << eval.output;
  std::ifstream in(dir / "r.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(report["hands"]["gripper2"]["success_rate"].get<double>(), 100.0);
  EXPECT_EQ(report["grasps"].size(), 6u);

  // What it holds, in numbers and in a picture.
  const CliRun info = Geomatch("dataset info " + killed.string());
  ASSERT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("gripper2           box                                   3"), std::string::npos)
      << info.output;
  const CliRun sheet = Geomatch("dataset sheet " + killed.string() + " --hand gripper2 --count 4 -o " +
                                (dir / "sheet.png").string());
  ASSERT_EQ(sheet.code, 0) << sheet.output;
  EXPECT_NE(sheet.output.find("4 gripper2 grasps on 2 object(s)"), std::string::npos) << sheet.output;
  EXPECT_GT(render::DistinctColors(render::ReadPng(dir / "sheet.png")), 50);
  ExpectOneLineError(Geomatch("dataset sheet " + killed.string() + " --hand barrett -o " + (dir / "x.png").string()),
                     "has no hand 'barrett'");

  // Its grasps' own contacts through GeoMatch's pose step (the ceiling of a perfect predictor).
  const std::string tc = "baseline --method true-contacts --hand gripper2 --object box -o " + (dir / "tc.json").string();
  const CliRun truth = Geomatch(tc + " --count 2 --eval --dataset " + killed.string());
  ASSERT_EQ(truth.code, 0) << truth.output;
  const CliRun refined = Geomatch("baseline --method true-contacts --hand gripper2 --object box --count 2 --refine --dataset " +
                                  killed.string() + " -o " + (dir / "tc-refined.json").string());
  ASSERT_EQ(refined.code, 0) << refined.output;
  EXPECT_NE(truth.output.find("2 true-contacts grasps for gripper2 on box"), std::string::npos) << truth.output;
  EXPECT_NE(truth.output.find("shake test: "), std::string::npos) << truth.output;
  std::ifstream tc_in(dir / "tc.json");
  const auto tc_file = nlohmann::json::parse(tc_in);
  EXPECT_EQ(tc_file["method"], "true-contacts");
  EXPECT_EQ(tc_file["grasps"].size(), 2u);
  std::ifstream refined_in(dir / "tc-refined.json");
  const auto refined_file = nlohmann::json::parse(refined_in);
  ASSERT_EQ(refined_file["grasps"].size(), 2u);
  EXPECT_EQ(refined_file["grasps"][0]["contacts"], tc_file["grasps"][0]["contacts"]);
  EXPECT_NE(refined_file["grasps"][0]["q"], tc_file["grasps"][0]["q"]);
  const std::string none = (dir / "none.json").string();
  ExpectOneLineError(Geomatch("baseline --method true-contacts --hand gripper2 --object box -o " + none), "needs --dataset");
  ExpectOneLineError(Geomatch("baseline --method true-contacts --hand gripper2 --object sphere --dataset " +
                              killed.string() + " -o " + none),
                     "has no object 'sphere'");
  ExpectOneLineError(Geomatch(tc + " --tries 1,2 --dataset " + killed.string()), "one chain per grasp");
  EXPECT_FALSE(std::filesystem::exists(none));
}

TEST(Cli, DatasetFromGraspsKeepsTheTrueContactGraspsThatHeld) {
  TempDir dir;
  const std::string ds = (dir / "ds").string(), tc = (dir / "tc.json").string();
  ASSERT_EQ(Geomatch("synth --hand gripper2 --objects box --per-object 3 -j 2 -o " + ds).code, 0);
  ASSERT_EQ(Geomatch("baseline --method true-contacts --hand gripper2 --object box --count 3 --dataset " + ds + " -o " + tc).code,
            0);
  const std::string paper = (dir / "paper.json").string(), gravity = (dir / "gravity.json").string();
  ASSERT_EQ(Geomatch("eval --grasps " + tc + " -j 2 -o " + paper).code, 0);
  ASSERT_EQ(Geomatch("eval --grasps " + tc + " --protocol gravity -j 2 -o " + gravity).code, 0);
  const auto held = [](const std::string& report) {
    std::vector<bool> v;
    const nlohmann::json j = ReadJsonFile(report);
    for (const auto& g : j["grasps"]) v.push_back(g["success"].get<bool>());
    return v;
  };
  const std::vector<bool> by_paper = held(paper), by_gravity = held(gravity);
  ASSERT_EQ(by_paper.size(), 3u);
  const int paper_kept = static_cast<int>(std::count(by_paper.begin(), by_paper.end(), true));
  int both_kept = 0;
  for (size_t i = 0; i < 3; ++i) both_kept += by_paper[i] && by_gravity[i];

  const std::string from = "dataset from-grasps --like " + ds + " --grasps " + tc + " --held " + paper;
  const CliRun one = Geomatch(from + " -o " + (dir / "one").string());
  ASSERT_EQ(one.code, 0) << one.output;
  EXPECT_NE(one.output.find("gripper2: " + std::to_string(paper_kept) + " of 3 kept"), std::string::npos) << one.output;
  const CliRun both = Geomatch(from + " --held " + gravity + " -o " + (dir / "both").string());
  ASSERT_EQ(both.code, 0) << both.output;
  EXPECT_NE(both.output.find("held under the gendexgrasp and gravity test"), std::string::npos) << both.output;
  EXPECT_NE(both.output.find("gripper2: " + std::to_string(both_kept) + " of 3 kept"), std::string::npos) << both.output;
  // The kept records are the true-contact poses, in the grasps file's order.
  const nlohmann::json poses = ReadJsonFile(tc)["grasps"];
  std::ifstream records(dir / "one" / "grasps" / "gripper2.jsonl");
  std::string line;
  for (size_t i = 0; std::getline(records, line); ++i) {
    const auto r = nlohmann::json::parse(line);
    EXPECT_EQ(r["q"], poses[i]["q"]);
    EXPECT_EQ(r["kept"].get<bool>(), by_paper[i]);
  }

  const std::string out = " -o " + (dir / "bad").string();
  const std::string other = (dir / "other.json").string(), shard = (dir / "shard.json").string();
  ASSERT_EQ(Geomatch("eval --dataset " + ds + " -j 2 -o " + other).code, 0);
  ASSERT_EQ(Geomatch("eval --grasps " + tc + " --shard 0/2 -j 1 -o " + shard).code, 0);
  ExpectOneLineError(Geomatch("dataset from-grasps --like " + ds + " --grasps " + tc + " --held " + other + out),
                     "is not an eval report of " + tc);
  ExpectOneLineError(Geomatch("dataset from-grasps --like " + ds + " --grasps " + tc + " --held " + shard + out),
                     "has 2 of the 3 grasps: merge its shards first");
  ExpectOneLineError(Geomatch(from + " --held " + paper + out), "is a second report of the gendexgrasp test");
  ExpectOneLineError(Geomatch(from + " -o " + (dir / "one").string()), "already exists");
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
}

TEST(Cli, ContactsSnapsTheKeypointsAndSaysHowFarEachWas) {
  TempDir dir;
  const auto out = dir / "c.json";
  const CliRun run = Geomatch("contacts --hand gripper3 --object sphere --direction 0 0 1 -o " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  const std::string tag = "keypoint distances to the surface, mm:";
  const size_t at = run.output.find(tag);
  ASSERT_NE(at, std::string::npos) << run.output;
  std::istringstream distances(run.output.substr(at + tag.size()));
  std::vector<double> mm;
  for (double d; mm.size() < 6 && distances >> d;) mm.push_back(d);
  ASSERT_EQ(mm.size(), 6u) << run.output;
  for (double d : mm) EXPECT_GE(d, 0.0);
  // The start pose backs the hand off the object: its keypoints are not all on the surface.
  EXPECT_GT(*std::max_element(mm.begin(), mm.end()), 1.0) << run.output;
  std::ifstream in(out);
  EXPECT_EQ(nlohmann::json::parse(in)["contacts"].size(), 6u);
}

TEST(Cli, SynthWithAKeypointRadiusRecordsItAndKeepsDataSetsApart) {
  TempDir dir;
  const auto out = dir / "ds";
  const CliRun run =
      Geomatch("synth --hand gripper3 --objects sphere --per-object 1 --keypoint-radius 0.012 -j 1 -o " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  std::ifstream in(out / "manifest.json");
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(in)["generator"]["keypoint_radius_m"].get<double>(), 0.012);
  // Grasps made without the radius do not go into the same data set.
  ExpectOneLineError(Geomatch("synth --hand gripper3 --objects sphere --per-object 1 -j 1 -o " + out.string()),
                     "other generator settings");
  const std::string negative = "synth --hand gripper3 --objects sphere --keypoint-radius -0.01 -o ";
  ExpectOneLineError(Geomatch(negative + (dir / "x").string()), "--keypoint-radius");
}

TEST(Cli, SynthRejectsBadInputWithoutWritingAnything) {
  TempDir dir;
  const auto out = dir / "ds";
  ExpectOneLineError(Geomatch("synth --hand gripper2 --objects box,no_such_thing -o " + out.string()), "no_such_thing");
  // A list longer than a file name may be (255 bytes) is still read as a list.
  std::string many = "box";
  for (int i = 0; i < 30; ++i) many += ",no_such_object_number_" + std::to_string(i);
  ExpectOneLineError(Geomatch("synth --hand gripper2 --objects " + many + " -o " + out.string()), "no_such_object_number_0");
  ExpectOneLineError(Geomatch("synth --hand nohand --objects box -o " + out.string()), "unknown hand 'nohand'");
  ExpectOneLineError(Geomatch("synth --hand gripper2 --objects box --per-object 0 -o " + out.string()), "--per-object");
  ExpectOneLineError(Geomatch("synth --hand gripper2 --objects box --shard 3/2 -o " + out.string()), "bad --shard");
  const auto empty = dir.Write("list.txt", "# nothing here\n\n");
  ExpectOneLineError(Geomatch("synth --hand gripper2 --objects " + empty.string() + " -o " + out.string()), "lists no objects");
  EXPECT_FALSE(std::filesystem::exists(out));
  ExpectOneLineError(Geomatch("eval --dataset " + out.string() + " -o " + (dir / "r.json").string()), "manifest.json");
}

TEST(Cli, TrainPredictAndEvalOnTheBundledHands) {
  TempDir dir;
  const auto ds = dir / "ds", run = dir / "run";
  ASSERT_EQ(Geomatch("synth --hand gripper2 --objects box,sphere,cylinder,torus --per-object 3 -o " + ds.string()).code, 0);
  const CliRun train = Geomatch("train --dataset " + ds.string() + " --preset cpu --epochs 2 -o " + run.string());
  ASSERT_EQ(train.code, 0) << train.output;
  EXPECT_NE(train.output.find("epoch   2"), std::string::npos) << train.output;
  EXPECT_NE(train.output.find("labels of 0 of 1 hand(s) from the cache"), std::string::npos) << train.output;
  // A second run reads the labels the first one cached in the data set.
  const CliRun again = Geomatch("train --dataset " + ds.string() + " --preset cpu --epochs 1 -o " + (dir / "run2").string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("labels of 1 of 1 hand(s) from the cache"), std::string::npos) << again.output;
  for (const char* f : {"best.pt", "last.pt", "log.csv", "loss.png"}) EXPECT_TRUE(std::filesystem::exists(run / f)) << f;
  EXPECT_TRUE(IsPng(run / "loss.png"));
  // Another seed trains another model (same data, same split).
  const CliRun seeded = Geomatch("train --dataset " + ds.string() + " --preset cpu --epochs 1 --seed 3 -o " +
                                 (dir / "run3").string());
  ASSERT_EQ(seeded.code, 0) << seeded.output;
  auto first_row = [](const std::filesystem::path& csv) {
    std::ifstream in(csv);
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    return row.substr(0, row.rfind(','));  // without the seconds
  };
  EXPECT_NE(first_row(dir / "run2" / "log.csv"), first_row(dir / "run3" / "log.csv"));
  // evaluate: the metrics of a checkpoint per hand on the split train held out (box, the first
  // of every fifth object by name), and on the training split.
  const CliRun evaluated = Geomatch("evaluate --model " + (run / "best.pt").string() + " --dataset " + ds.string());
  ASSERT_EQ(evaluated.code, 0) << evaluated.output;
  EXPECT_NE(evaluated.output.find("val split (3 grasps; objects box)"), std::string::npos) << evaluated.output;
  EXPECT_NE(evaluated.output.find("| gripper2 | 3 | "), std::string::npos) << evaluated.output;
  const CliRun on_train =
      Geomatch("evaluate --model " + (run / "best.pt").string() + " --dataset " + ds.string() + " --split train");
  ASSERT_EQ(on_train.code, 0) << on_train.output;
  EXPECT_NE(on_train.output.find("| gripper2 | 9 | "), std::string::npos) << on_train.output;
  ExpectOneLineError(Geomatch("evaluate --model " + (run / "best.pt").string() + " --dataset " + ds.string() +
                              " --split test"),
                     "--split");
  ExpectOneLineError(Geomatch("evaluate --model " + (run / "best.pt").string() + " --dataset " + ds.string() +
                              " --hands gripper3"),
                     "was not trained on hand 'gripper3'");
  {  // A data set labelled with other keypoints of the hand is not the model's to evaluate on.
    const HandModel hand = LoadHand("gripper2", std::nullopt);
    KeypointSet moved = LoadKeypoints(*DefaultKeypointFile(hand), hand);
    moved.keypoints[0].p_link.x() += 0.002;
    SaveKeypoints(dir / "moved.json", moved, hand);
    const auto other = dir / "other";
    ASSERT_EQ(Geomatch("synth --hand gripper2 --objects box --per-object 2 --keypoints " + (dir / "moved.json").string() +
                       " -o " + other.string())
                  .code,
              0);
    ExpectOneLineError(Geomatch("evaluate --model " + (run / "best.pt").string() + " --dataset " + other.string() +
                                " --split all"),
                       "was trained with other keypoints of 'gripper2'");
  }
  const auto grasps = dir / "grasps.json", maps = dir / "maps.json";
  const CliRun predict = Geomatch("predict --model " + (run / "best.pt").string() + " --hand gripper2 --object box " +
                                  "--topk 0,20 --eval --maps " + maps.string() + " -o " + grasps.string());
  ASSERT_EQ(predict.code, 0) << predict.output;
  EXPECT_NE(predict.output.find("predicted 2 grasps"), std::string::npos) << predict.output;
  EXPECT_NE(predict.output.find("shake test: "), std::string::npos) << predict.output;
  std::ifstream in(grasps);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["grasps"].size(), 2u);
  EXPECT_EQ(j["grasps"][0]["q"].size(), 11u);
  EXPECT_EQ(j["grasps"][1]["rank"], 20);
  std::ifstream min(maps);
  const auto m = nlohmann::json::parse(min);
  EXPECT_EQ(m["likelihood"].size(), 6u);
  EXPECT_EQ(m["points"].size(), m["likelihood"][0].size());
  EXPECT_EQ(m["grasps"][0]["marginals"].size(), 5u);
  // The predictions are a grasps file geomatch eval takes.
  EXPECT_EQ(Geomatch("eval --grasps " + grasps.string() + " -j 1 -o " + (dir / "r.json").string()).code, 0);
  {  // --tries: per rank, the best of the first k chains for each k; k = 1 is the plain grasp.
    const auto curve = dir / "curve.json";
    const CliRun tried = Geomatch("predict --model " + (run / "best.pt").string() +
                                  " --hand gripper2 --object box --topk 0,20 --tries 1,3 -o " + curve.string());
    ASSERT_EQ(tried.code, 0) << tried.output;
    std::ifstream cin(curve);
    const auto c = nlohmann::json::parse(cin)["grasps"];
    ASSERT_EQ(c.size(), 4u);
    for (size_t g = 0; g < 4; ++g) {
      EXPECT_EQ(c[g]["tries"], g % 2 ? 3 : 1) << g;
      EXPECT_EQ(c[g]["rank"], g < 2 ? 0 : 20) << g;
      EXPECT_LT(c[g]["candidate"].get<int>(), c[g]["tries"].get<int>()) << g;
    }
    EXPECT_EQ(c[0]["q"], j["grasps"][0]["q"]);
    EXPECT_EQ(c[2]["q"], j["grasps"][1]["q"]);
    ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() +
                                " --hand gripper2 --object box --tries 1,65 -o " + (dir / "x.json").string()),
                       "'65' is not a try count within 1..64");
  }
  // Bad models and mismatched hands are one-line errors.
  std::ofstream(dir / "bad.pt") << "garbage";
  ExpectOneLineError(Geomatch("predict --model " + (dir / "bad.pt").string() + " --hand gripper2 --object box -o " +
                              (dir / "x.json").string()),
                     "bad.pt: corrupt or not a checkpoint");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() + " --hand gripper3 --object box -o " +
                              (dir / "x.json").string()),
                     "was not trained on hand 'gripper3'");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() + " --hand gripper2 --object box --topk 5000 -o " +
                              (dir / "x.json").string()),
                     "--topk rank 5000");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() +
                              " --hand gripper2 --object box --unflagged-weight 2 -o " + (dir / "x.json").string()),
                     "--unflagged-weight");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() +
                              " --hand gripper2 --object box --candidates 0 -o " + (dir / "x.json").string()),
                     "--candidates");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() +
                              " --hand gripper2 --object box --candidates 2 --sample-top -1 -o " + (dir / "x.json").string()),
                     "--sample-top");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() +
                              " --hand gripper2 --object box --first-chain best -o " + (dir / "x.json").string()),
                     "--first-chain");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() +
                              " --hand gripper2 --object box --spread -1 -o " + (dir / "x.json").string()),
                     "--spread");
  ExpectOneLineError(Geomatch("predict --model " + (run / "best.pt").string() +
                              " --hand gripper2 --object box --spread nan -o " + (dir / "x.json").string()),
                     "--spread");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
  // The reach decoding and the IK weights change the grasps, not their number or form.
  const auto reached = dir / "reach.json";
  ASSERT_EQ(Geomatch("predict --model " + (run / "best.pt").string() + " --hand gripper2 --object box --topk 0,20 " +
                     "--reach --unflagged-weight 1 --candidates 3 --sample-top 4 -o " + reached.string())
                .code,
            0);
  std::ifstream rin(reached);
  const auto r = nlohmann::json::parse(rin);
  ASSERT_EQ(r["grasps"].size(), 2u);
  EXPECT_EQ(r["grasps"][0]["vertices"][0], j["grasps"][0]["vertices"][0]);  // keypoint 0: the same rank
  EXPECT_EQ(r["grasps"][1]["q"].size(), 11u);
  for (const auto& g : r["grasps"]) {
    EXPECT_GE(g["candidate"].get<int>(), 0);
    EXPECT_LT(g["candidate"].get<int>(), 3);
    EXPECT_LE(g["touch"]["directions"].get<int>(), 6);
    EXPECT_GE(g["touch"]["surround"].get<double>(), -1);
    EXPECT_LE(g["touch"]["surround"].get<double>(), 1);
  }
  // With every chain sampled (and the spread score), the one-try grasp keeps keypoint 0's rank and records its try.
  const auto sampled = dir / "sampled.json";
  ASSERT_EQ(Geomatch("predict --model " + (run / "best.pt").string() + " --hand gripper2 --object box --topk 0 " +
                     "--first-chain sampled --spread 1.5 --tries 1,2 -o " + sampled.string())
                .code,
            0);
  const nlohmann::json s = ReadJsonFile(sampled);
  ASSERT_EQ(s["grasps"].size(), 2u);
  EXPECT_EQ(s["grasps"][0]["tries"], 1);
  EXPECT_EQ(s["grasps"][0]["vertices"][0], j["grasps"][0]["vertices"][0]);
  // --refine ends the pose step with the synthesis energy's local solve: the same contacts, another pose.
  const auto refined = dir / "refined.json";
  const CliRun refine = Geomatch("predict --model " + (run / "best.pt").string() + " --hand gripper2 --object box --topk 0 " +
                                 "--first-chain sampled --spread 1.5 --tries 1,2 --refine -o " + refined.string());
  ASSERT_EQ(refine.code, 0) << refine.output;
  EXPECT_NE(refine.output.find("refinement "), std::string::npos) << refine.output;
  const nlohmann::json rf = ReadJsonFile(refined);
  ASSERT_EQ(rf["grasps"].size(), 2u);
  EXPECT_EQ(rf["grasps"][0]["contacts"], s["grasps"][0]["contacts"]);
  EXPECT_NE(rf["grasps"][0]["q"], s["grasps"][0]["q"]);
}

TEST(Cli, MultiDexPicklesImportAndExportThroughGeomatchLearn) {
  GEOMATCH_REQUIRE_DATA(root);
  TempDir dir;
  const std::string fixtures = std::string(GEOMATCH_SOURCE_DIR) + "/tests/fixtures/multidex/";
  const std::string data = " --data " + root->string();
  const CliRun import = Geomatch("dataset import --grasps " + fixtures + "multidex_small.pt --clouds " + fixtures +
                                 "object_point_clouds.pt -o " + (dir / "ds").string() + data);
  ASSERT_EQ(import.code, 0) << import.output;
  EXPECT_NE(import.output.find("imported 10 grasps on 2 objects"), std::string::npos) << import.output;
  const CliRun info = Geomatch("dataset info " + (dir / "ds").string());
  EXPECT_NE(info.output.find("barrett            fixture+box                           2         2"), std::string::npos)
      << info.output;
  const CliRun exp = Geomatch("dataset export " + (dir / "ds").string() + " --hands ezgripper -o " + (dir / "out").string());
  ASSERT_EQ(exp.code, 0) << exp.output;
  EXPECT_NE(exp.output.find("exported 6 kept grasps on 2 objects"), std::string::npos) << exp.output;
  const CliRun back = Geomatch("dataset import --grasps " + (dir / "out" / "multidex_grasps.pt").string() + " --clouds " +
                               (dir / "out" / "object_point_clouds.pt").string() + " -o " + (dir / "ds2").string() + data);
  ASSERT_EQ(back.code, 0) << back.output;
  EXPECT_NE(back.output.find("ezgripper: 6 grasps"), std::string::npos) << back.output;
  ExpectOneLineError(Geomatch("dataset import --grasps " + fixtures + "multidex_small.pt --clouds " + fixtures +
                              "one_entry.pt -o " + (dir / "ds3").string() + data),
                     "one_entry.pt: LibTorch cannot unpickle it");
  ExpectOneLineError(Geomatch("dataset import --grasps " + fixtures + "wrong_q_size.pt --clouds " + fixtures +
                              "object_point_clouds.pt -o " + (dir / "ds3").string() + data),
                     "wrong_q_size.pt: metadata[0]: q has 12 values");
  ExpectOneLineError(Geomatch("dataset import --grasps " + fixtures + "multidex_small.pt --clouds " + fixtures +
                              "object_point_clouds.pt -o " + (dir / "ds").string() + data),
                     "already exists");
  EXPECT_FALSE(std::filesystem::exists(dir / "ds3"));
}

TEST(Cli, LearnBenchReportsTheStepItsPartsItsShareOfThePeakAndInference) {
  // Only the report's shape is asserted: timings on a shared machine are the benchmark's to give.
  const CliRun run =
      Geomatch("learn-bench --preset cpu --batch 2 --steps 2", "-u OMP_WAIT_POLICY -u OPENBLAS_THREAD_TIMEOUT");
  ASSERT_EQ(run.code, 0) << run.output;
  for (const char* part : {"training step on cpu, preset cpu, batch 2", "% of the measured matmul peak",
                           "share of the peak per step ", "%, peak ",
                           "of which forward and loss ", " ms, backward ", " ms, optimiser ",
                           "inference, preset cpu: median "}) {
    EXPECT_NE(run.output.find(part), std::string::npos) << part << "\n" << run.output;
  }
  // The thread settings geomatch-learn gives itself, and a user's own value left as it is.
  EXPECT_NE(run.output.find("threads: OMP_WAIT_POLICY=PASSIVE, OPENBLAS_THREAD_TIMEOUT=4\n"), std::string::npos)
      << run.output;
  const CliRun own =
      Geomatch("learn-bench --preset cpu --batch 1 --steps 1", "-u OMP_WAIT_POLICY OPENBLAS_THREAD_TIMEOUT=8");
  ASSERT_EQ(own.code, 0) << own.output;
  EXPECT_NE(own.output.find("threads: OMP_WAIT_POLICY=PASSIVE, OPENBLAS_THREAD_TIMEOUT=8\n"), std::string::npos)
      << own.output;
}

TEST(Cli, EvalRejectsBadGraspsWithoutWritingAReport) {
  TempDir dir;
  const auto out = dir / "r.json";
  const auto short_q = dir.Write("g.json", R"({"grasps": [{"hand": "gripper2", "object": "box", "q": [0,0,0,1,0,0,0,1,0]}]})");
  ExpectOneLineError(Geomatch("eval --grasps " + short_q.string() + " -o " + out.string()), "hand 'gripper2' needs 11");
  const auto no_object = dir.Write("n.json", R"({"grasps": [{"hand": "gripper2", "q": [0,0,0,1,0,0,0,1,0,0,0]}]})");
  ExpectOneLineError(Geomatch("eval --grasps " + no_object.string() + " -o " + out.string()), "needs a \"object\" name");
  ExpectOneLineError(Geomatch("eval --grasps " + dir.Write("x.json", TwoBoxGraspsJson()).string() +
                              " --shard 2/2 -o " + out.string()),
                     "bad --shard");
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace geomatch
