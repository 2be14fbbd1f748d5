// The grasp sheet (render --sheet) against its golden image, its captions, and the scene as glTF
// read back with assimp: the same triangles, one node per mesh and marker, one material per
// colour, and a clear error for a path that cannot be written.
#include <gtest/gtest.h>

#include <assimp/material.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>
#include <cstdlib>

#include "scene/grasp_sheet.h"
#include "core/common/error.h"
#include "core/formats/grasps_file.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "render/gltf_export.h"
#include "render/renderer.h"
#include "tests/render/osmesa_suite.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using render::Image;
namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(GEOMATCH_SOURCE_DIR); }

GraspOutcome Outcome(bool success, const std::string& cause) {
  GraspOutcome o;
  o.success = success;
  o.cause = cause;
  return o;
}

// Four bundled-hand grasps (tests/fixtures/sheet_grasps.json: baseline --method random, seed 0)
// with one verdict of each kind.
std::vector<GraspOutcome> FixtureOutcomes() {
  GraspOutcome held = Outcome(true, "");
  held.epsilon = 0.0312;
  held.trials_held = 7;
  held.trials_count = 10;
  GraspOutcome push = Outcome(false, "push");
  push.lost_at = 3;
  push.displacement[3] = 0.031;
  GraspOutcome deep = Outcome(false, "penetration");
  deep.initial_penetration = 0.012;
  return {held, push, deep, Outcome(false, "blow-up")};
}

TEST(GraspSheet, CaptionsSayTheCauseInAFewWords) {
  const auto o = FixtureOutcomes();
  EXPECT_EQ(app::OutcomeCaption(o[0]), "held");
  EXPECT_EQ(app::OutcomeMeasures(o[0]), "eps 0.031  p 0.70 (7/10)");
  EXPECT_EQ(app::OutcomeCaption(o[1]), "push -y 3.1 cm");
  EXPECT_EQ(app::OutcomeMeasures(o[1]), "");
  EXPECT_EQ(app::OutcomeCaption(o[2]), "penetration 12 mm");
  EXPECT_EQ(app::OutcomeCaption(o[3]), "blow-up");
  GraspOutcome gravity = Outcome(false, "trial");
  gravity.lost_at = 4;
  gravity.displacement[4] = 0.04;
  EXPECT_EQ(app::OutcomeCaption(gravity), "gravity +z 4.0 cm");
}

using SheetTest = render_test::OsMesaSuite;

struct Fixture {
  std::map<std::string, HandModel> hands;
  std::map<std::string, app::HandDrawable> drawables;
  std::vector<app::SheetGrasp> sheet;
  explicit Fixture(bool verdicts) {
    const GraspsFile file =
        ReadGraspsFile(SourceDir() / "tests" / "fixtures" / "sheet_grasps.json");
    const auto outcomes = FixtureOutcomes();
    for (size_t i = 0; i < file.grasps.size(); ++i) {
      const GraspEntry& g = file.grasps[i];
      if (!hands.count(g.hand)) {
        hands.emplace(g.hand, LoadHand(g.hand, std::nullopt));
        drawables.emplace(g.hand, app::HandDrawable(hands.at(g.hand)));
      }
      app::SheetGrasp s;
      s.index = static_cast<int>(i);
      s.hand_name = g.hand;
      s.object_name = g.object;
      s.hand = &drawables.at(g.hand);
      s.links = LinkTransforms(hands.at(g.hand), g.q);
      s.object = app::ToGeometry(LoadMesh(ResolveObject(g.object, std::nullopt)));
      if (verdicts) s.outcome = outcomes[i % outcomes.size()];
      sheet.push_back(std::move(s));
    }
  }
};

void Keep(const Image& image, const std::string& name) {
  if (const char* dir = std::getenv("GEOMATCH_RENDER_OUT"); dir && *dir) {
    fs::create_directories(dir);
    render::WritePng(fs::path(dir) / (name + ".png"), image);
  }
}

TEST_F(SheetTest, GoldenSheetOfBundledHandsWithVerdicts) {
  const Fixture f(true);
  ASSERT_EQ(f.sheet.size(), 4u);
  app::SheetStyle style;
  style.columns = 2;
  const Image image = app::RenderGraspSheet(*renderer_, f.sheet, style);
  EXPECT_EQ(image.width, 2 * style.tile_width);
  EXPECT_EQ(image.height, 2 * style.tile_height);
  Keep(image, "grasp_sheet");
  const fs::path golden = SourceDir() / "tests" / "golden" / "grasp_sheet.png";
  if (const char* update = std::getenv("GEOMATCH_UPDATE_GOLDEN");
      update && std::string(update) == "1") {
    render::WritePng(golden, image);
    GTEST_SKIP() << "golden image rewritten: " << golden;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; GEOMATCH_UPDATE_GOLDEN=1 writes it";
  const double within = render::FractionWithin(image, render::ReadPng(golden), 2);
  EXPECT_GE(within, 0.99) << "only " << within * 100 << "% of channel values within 2";
  // The badges: the held tile's top-right corner is green, the others' red.
  auto badge = [&](int tile) {
    const int x = (tile % 2 + 1) * style.tile_width - 12, y = (tile / 2) * style.tile_height + 12;
    return image.Pixel(x, y);
  };
  EXPECT_GT(badge(0)[1], badge(0)[0] + 40) << "held badge not green";
  for (int tile = 1; tile < 4; ++tile)
    EXPECT_GT(badge(tile)[0], badge(tile)[1] + 60) << "tile " << tile;
}

TEST_F(SheetTest, WithoutAReportTheThumbnailsHaveNoBadge) {
  const Fixture f(false);
  const Image image = app::RenderGraspSheet(*renderer_, f.sheet);
  EXPECT_EQ(image.width, 4 * app::SheetStyle().tile_width);
  const uint8_t* corner = image.Pixel(app::SheetStyle().tile_width - 12, 12);
  EXPECT_LT(std::abs(corner[0] - corner[1]), 20) << "a badge where no report was given";
  Keep(image, "grasp_sheet_no_report");
}

// A hand at a grasp, the object and two contact markers.
render::Scene GraspScene() {
  const GraspsFile file = ReadGraspsFile(SourceDir() / "tests" / "fixtures" / "sheet_grasps.json");
  const HandModel hand = LoadHand(file.grasps[0].hand, std::nullopt);
  render::Scene scene;
  app::AddObject(scene,
                 app::ToGeometry(LoadMesh(ResolveObject(file.grasps[0].object, std::nullopt))));
  app::HandDrawable(hand).Draw(scene, LinkTransforms(hand, file.grasps[0].q));
  for (int k = 0; k < 2; ++k) {
    render::MarkerDraw m;
    m.position = Eigen::Vector3f(0.01f * k, 0, 0.02f);
    m.radius = 0.003f;
    m.color = Eigen::Vector4f(1, 0.5f, 0, 1);
    scene.markers.push_back(m);
  }
  return scene;
}

void ExpectReadsBack(const fs::path& path, const render::Scene& scene) {
  const render::GltfSummary want = render::SummarizeGltf(scene);
  EXPECT_EQ(want.nodes, static_cast<int>(scene.meshes.size() + scene.markers.size()));
  Assimp::Importer importer;
  const aiScene* read = importer.ReadFile(path.string(), 0);
  ASSERT_NE(read, nullptr) << importer.GetErrorString();
  size_t triangles = 0;
  for (unsigned m = 0; m < read->mNumMeshes; ++m) triangles += read->mMeshes[m]->mNumFaces;
  EXPECT_EQ(triangles, want.triangles);
  int nodes = 0;
  std::vector<std::string> names;
  std::function<void(const aiNode*)> walk = [&](const aiNode* n) {
    nodes += n->mNumMeshes > 0;
    if (n->mNumMeshes > 0) names.push_back(n->mName.C_Str());
    for (unsigned c = 0; c < n->mNumChildren; ++c) walk(n->mChildren[c]);
  };
  walk(read->mRootNode);
  EXPECT_EQ(nodes, want.nodes);
  EXPECT_NE(std::find(names.begin(), names.end(), "object"), names.end());
  // Three colours: the object, two shades of link, the markers' orange (assimp may add a default).
  EXPECT_GE(static_cast<int>(read->mNumMaterials), want.materials);
  bool orange = false;
  for (unsigned k = 0; k < read->mNumMaterials; ++k) {
    aiColor4D c;
    if (read->mMaterials[k]->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS)
      orange = orange || (c.r == 1 && c.g == 0.5f);
  }
  EXPECT_TRUE(orange) << "the markers' colour is not among the materials";
}

TEST(Gltf, ReadsBackWithTheScenesTrianglesNodesAndMaterials) {
  testing::TempDir dir;
  const render::Scene scene = GraspScene();
  EXPECT_EQ(render::SummarizeGltf(scene).materials, 4);
  for (const char* name : {"scene.gltf", "scene.glb"}) {
    SCOPED_TRACE(name);
    render::ExportGltf(scene, dir / name);
    ExpectReadsBack(dir / name, scene);
  }
  EXPECT_TRUE(fs::exists(dir / "scene.bin"));
  // Nothing of the temporary folders is left.
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 3u);
}

TEST(Gltf, APathThatCannotBeWrittenIsAClearError) {
  testing::TempDir dir;
  const render::Scene scene = GraspScene();
  const fs::path blocked =
      dir.Write("file", "x") / "scene.gltf";  // a file where a folder should be
  try {
    render::ExportGltf(scene, blocked);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(blocked.string() + ": "), std::string::npos) << e.what();
  }
  EXPECT_THROW(render::ExportGltf(scene, dir / "scene.obj"), Error);
}

}  // namespace
}  // namespace geomatch
