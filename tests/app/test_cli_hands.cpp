// Hands as their makers publish them (issue 47), through the geomatch executable: hand-info's
// self-collision matrix and its override, the --sweep pictures against their golden images,
// synth's rejection causes and recorded matrix, and onboard's message when nothing is kept.
// Regenerate the golden sweeps after an intended change of the pictures:
//   GEOMATCH_UPDATE_GOLDEN=1 build/tests/test_cli_hands --gtest_filter='*Golden*'
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/json_io.h"
#include "render/image.h"
#include "tests/app/cli_run.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::CliRun;
using testing::ExpectOneLineError;
using testing::Geomatch;
using testing::TempDir;

const std::filesystem::path kSource = GEOMATCH_SOURCE_DIR;

// Turns the knuckle pairs back on: the pairs the old heuristic checked (different fingers), which
// overlap at every pose, so every attempt is rejected for them.
std::string EnableKnuckles(const TempDir& dir) {
  return dir
      .Write("knuckles.srdf", R"(<robot name="quadhand">
  <enable_collisions link1="a1_knuckle" link2="a2_knuckle"/>
  <enable_collisions link1="b1_knuckle" link2="b2_knuckle"/>
</robot>)")
      .string();
}

nlohmann::json Json(const CliRun& run) {
  EXPECT_EQ(run.code, 0) << run.output;
  return nlohmann::json::parse(run.output);
}

TEST(CliHands, HandInfoPrintsTheCollisionMatrixGroupedByReason) {
  TempDir dir;
  const CliRun text = Geomatch("hand-info quadhand");
  ASSERT_EQ(text.code, 0) << text.output;
  EXPECT_NE(text.output.find("    default (8): a1_knuckle / a2_knuckle, a1_knuckle / a2_distal,"),
            std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("    adjacent (8): palm / a1_knuckle,"), std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("stable: no pair changed class after sample"), std::string::npos)
      << text.output;
  const nlohmann::json j = Json(Geomatch("hand-info quadhand --json"));
  const auto& m = j.at("collision_matrix");
  // Neighbours on one side: knuckles overlap, and the coarse spheres make the 6 mm between their
  // distal links a touch; the opposite fingers, which meet as the hand closes, stay checked.
  const auto& defaults = m.at("disabled").at("default");
  EXPECT_EQ(defaults.size(), 8u) << defaults;
  EXPECT_EQ(defaults.at(0), nlohmann::json::parse(R"(["a1_knuckle", "a2_knuckle"])"));
  for (const auto& pair : m.at("checked"))
    EXPECT_NE(pair[0].get<std::string>()[0], pair[1].get<std::string>()[0]) << pair;
  EXPECT_TRUE(m.at("stable").get<bool>());
  // The override turns them on; hand-info says which file did.
  const std::string srdf = EnableKnuckles(dir);
  const nlohmann::json overridden =
      Json(Geomatch("hand-info quadhand --json --collisions " + srdf));
  const auto& o = overridden.at("collision_matrix");
  EXPECT_EQ(o.at("disabled").at("default").size(), 6u);
  EXPECT_EQ(o.at("override"), srdf);
  EXPECT_NE(o.at("hash"), m.at("hash"));
  // A link the hand does not have is one line naming the file and the link.
  const auto bad = dir.Write(
      "bad.srdf", R"(<robot><disable_collisions link1="palm" link2="a3_distal"/></robot>)");
  ExpectOneLineError(Geomatch("hand-info quadhand --collisions " + bad.string()),
                     "bad.srdf: <disable_collisions> at line 1 names link 'a3_distal'");
  ExpectOneLineError(Geomatch("hand-info quadhand --collisions " + (dir / "none.srdf").string()),
                     "none.srdf");
}

void ExpectSweepMatchesGolden(const std::string& hand, const std::string& extra = "") {
  TempDir dir;
  const auto png = dir / "sweep.png";
  const CliRun run = Geomatch("hand-info " + hand + " --sweep " + png.string() + extra);
  ASSERT_EQ(run.code, 0) << run.output;
  const render::Image image = render::ReadPng(png);
  EXPECT_EQ(image.width, 5 * 320);
  EXPECT_GT(image.height, 2 * 280);  // the band of titles and alerts above the two rows
  const auto golden = kSource / "tests" / "golden" / ("sweep_" + hand + ".png");
  if (const char* dir_out = std::getenv("GEOMATCH_RENDER_OUT"); dir_out && *dir_out) {
    std::filesystem::create_directories(dir_out);
    std::filesystem::copy_file(png, std::filesystem::path(dir_out) / golden.filename(),
                               std::filesystem::copy_options::overwrite_existing);
  }
  if (const char* update = std::getenv("GEOMATCH_UPDATE_GOLDEN");
      update && std::string(update) == "1") {
    render::WritePng(golden, image);
    GTEST_SKIP() << "golden image rewritten: " << golden;
  }
  ASSERT_TRUE(std::filesystem::exists(golden))
      << golden << " is missing; see the header of this file";
  const double within = render::FractionWithin(image, render::ReadPng(golden), 2);
  EXPECT_GE(within, 0.99) << hand << ": only " << within * 100 << "% of channel values within 2";
}

// Five poses from the lower to the upper limits: the flipped gripper's jaws open symmetrically
// (the multiplier followed), the four-bar's pads stay parallel, the four-finger hand closes.
TEST(CliHands, SweepPicturesMatchTheirGoldenImages) {
  ExpectSweepMatchesGolden("parallel_flip");
  ExpectSweepMatchesGolden("fourbar_gripper");
  ExpectSweepMatchesGolden("quadhand");
}

// A hand built to fail: the knuckle pairs turned back on overlap in every attempt. Synth counts
// the cause per object (summary line, table, JSON); onboard stops naming it and the way on.
TEST(CliHands, RejectionsReachTheUserWithTheirCauseAndLinkPair) {
  TempDir dir;
  const std::string srdf = EnableKnuckles(dir);
  const auto ds = dir / "ds";
  const CliRun synth = Geomatch(
      "synth --hand quadhand --objects sphere,box --per-object 1 --max-attempts 3 -j 2 "
      "--collisions " +
      srdf + " -o " + ds.string());
  ASSERT_EQ(synth.code, 0) << synth.output;
  EXPECT_NE(synth.output.find("quadhand: rejected 6 links overlap: "), std::string::npos)
      << synth.output;
  EXPECT_NE(synth.output.find("rejected (most frequent first)"), std::string::npos) << synth.output;
  const nlohmann::json summary = ReadJsonFile(ds / "summary-quadhand.json");
  int overlaps = 0;
  for (const auto& [cause, n] : summary.at("rejections").items()) {
    EXPECT_EQ(cause.rfind("links overlap: ", 0), 0u) << cause;
    EXPECT_NE(cause.find("_knuckle"), std::string::npos) << cause;
    overlaps += n.get<int>();
  }
  EXPECT_EQ(overlaps, 6);
  EXPECT_EQ(summary.at("objects").at("sphere").at("rejections").size() > 0, true);
  const CliRun onboard =
      Geomatch("onboard quadhand --train-objects sphere --per-object 1 -j 2 --collisions " + srdf +
               " -o " + (dir / "onboard").string());
  EXPECT_EQ(onboard.code, 1) << onboard.output;
  const std::string last = onboard.output.substr(onboard.output.rfind("error"));
  EXPECT_NE(last.find("most were rejected for links overlap: "), std::string::npos) << last;
  EXPECT_NE(last.find("_knuckle"), std::string::npos) << last;
  EXPECT_NE(last.find("--collisions"), std::string::npos) << last;
}

// Synth records the matrix: the hash hand-info prints is in the data set's hand entry, the
// generator settings name the method, and resuming with another matrix, or a data set made
// before the matrix existed, is refused.
TEST(CliHands, SynthRecordsTheMatrixAndRefusesToMixMatrices) {
  TempDir dir;
  const auto ds = dir / "ds";
  const std::string args =
      "synth --hand quadhand --objects sphere --per-object 1 --max-attempts 1 -j 1 -o " +
      ds.string();
  ASSERT_EQ(Geomatch(args).code, 0);
  const nlohmann::json manifest = ReadJsonFile(ds / "manifest.json");
  const nlohmann::json info = Json(Geomatch("hand-info quadhand --json"));
  EXPECT_EQ(manifest.at("hands").at("quadhand").at("collision_matrix"),
            info.at("collision_matrix").at("hash"));
  EXPECT_EQ(manifest.at("generator").at("self_collision").at("matrix_version"), 1);
  ExpectOneLineError(Geomatch(args + " --collisions " + EnableKnuckles(dir)),
                     "another self-collision matrix");
  nlohmann::json before = manifest;
  before["generator"].erase("self_collision");
  WriteJsonFileAtomically(ds / "manifest.json", before);
  ExpectOneLineError(Geomatch(args), "was made with other generator settings");
}

}  // namespace
}  // namespace geomatch
