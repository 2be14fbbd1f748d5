// geomatch keypoints suggest | check | sheet: keypoint files for hands, without the GUI.
#include <iostream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "scene/scene_builder.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/geometry/kd_tree.h"
#include "core/hand/keypoint_suggest.h"
#include "core/hand/kinematics.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace geomatch::app {
namespace {

void Check(const HandModel& hand, const std::filesystem::path& file) {
  const KeypointSet set = LoadKeypoints(file, hand);
  const auto T = LinkTransforms(hand, RestPose(hand));
  const PointCloud surface = HandCloudInWorld(SampleHandCloud(hand, RestPose(hand), 20000, 1), T);
  const KdTree tree(surface.points);
  const auto points = KeypointPositions(hand, set, T);
  std::cout << file.string() << ": " << set.keypoints.size() << " keypoints valid for " << hand.name() << "\n";
  for (int i = 0; i < points.rows(); ++i) {
    double d2 = 0;
    tree.NearestOne(points.row(i).transpose(), &d2);
    std::cout << "  " << i << "  " << set.keypoints[i].link << "  rest (" << points.row(i) << ")  "
              << "off surface " << std::sqrt(d2) * 1000 << " mm\n";
  }
  if (!set.palm_center) std::cout << "  warning: no palm_center (IK starts need one)\n";
}

render::Image Snapshot(render::Renderer& renderer, const HandModel& hand, const KeypointSet& set,
                       const std::string& view, int w, int h) {
  const auto T = LinkTransforms(hand, RestPose(hand));
  render::Scene scene;
  HandDrawable(hand).Draw(scene, T, 0.8f);
  const render::Bounds3f b = render::SceneBounds(scene);
  AddKeypointMarkers(scene, KeypointPositions(hand, set, T), 0.02f * (b.max - b.min).norm());
  scene.texts.push_back({hand.name() + " (" + view + ")", {10, 8}});
  render::OrbitCamera camera;
  camera.SetView(view);
  camera.Fit(render::SceneBounds(scene), float(w) / float(h));
  scene.camera = camera.ToCamera();
  return renderer.Render(scene, w, h);
}

}  // namespace

void AddKeypointsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("keypoints", "Suggest, check, or picture hand keypoint files");
  cmd->require_subcommand(1);
  // --data before or after the subcommand (geomatch keypoints --data D check ... or ... check --data D).
  std::string* parent_data = AddDataOption(cmd);
  auto data_of = [parent_data](CLI::App* sub) {
    std::string* own = AddDataOption(sub);
    return [parent_data, own] { return ResolveDataRoot(own->empty() ? *parent_data : *own); };
  };

  auto* suggest = cmd->add_subcommand("suggest", "Suggest 6 keypoints and a palm centre for a hand");
  static std::string hand_name, out, file;
  suggest->add_option("hand", hand_name, "hand name or URDF")->required();
  suggest->add_option("-o,--out", out, "write the keypoint JSON here (default: print it)");
  suggest->callback([root = data_of(suggest)] {
    const HandModel hand = LoadHand(hand_name, root());
    const KeypointSet set =
        SuggestKeypoints(hand, SampleHandCloud(hand, RestPose(hand), kHandCloudSize, kHandCloudSeed));
    if (out.empty()) {
      std::cout << KeypointsToJson(set, hand.name()).dump(2) << "\n";
    } else {
      SaveKeypoints(out, set, hand);
      std::cout << "suggested keypoints for " << hand.name() << " -> " << out << "\n";
    }
  });

  auto* check = cmd->add_subcommand("check", "Validate a keypoint file against a hand");
  check->add_option("hand", hand_name, "hand name or URDF")->required();
  check->add_option("file", file, "keypoint JSON")->required();
  check->callback([root = data_of(check)] { Check(LoadHand(hand_name, root()), file); });

  auto* sheet = cmd->add_subcommand("sheet", "Contact sheet: each hand at rest with numbered keypoints");
  static std::vector<std::string> hands, keypoint_files;
  sheet->add_option("hands", hands, "hand names or URDF files")->required();
  sheet->add_option("--keypoints", keypoint_files,
                    "keypoint file per hand, in the same order (default: each hand's own, e.g. assets/keypoints/<hand>.json)")
      ->check(CLI::ExistingFile);
  sheet->add_option("-o,--out", out, "output PNG")->required();
  sheet->callback([root_of = data_of(sheet)] {
    const DataRoot root = root_of();
    if (!keypoint_files.empty() && keypoint_files.size() != hands.size()) {
      throw Error("keypoints sheet: " + std::to_string(keypoint_files.size()) + " --keypoints files for " +
                  std::to_string(hands.size()) + " hands (give one per hand, or none)");
    }
    std::vector<std::pair<HandModel, KeypointSet>> items;
    for (size_t i = 0; i < hands.size(); ++i) {
      HandModel hand = LoadHand(hands[i], root);
      KeypointSet set = LoadKeypoints(KeypointFileFor(hand, keypoint_files.empty() ? "" : keypoint_files[i]), hand);
      items.emplace_back(std::move(hand), std::move(set));
    }
    // Two hands per row, each from two sides, so no keypoint hides behind a finger.
    const std::vector<std::string> views = {"iso", "back"};
    const int per_row = std::min<int>(2, static_cast<int>(items.size()));
    const int cols = per_row * static_cast<int>(views.size());
    const int rows = (static_cast<int>(items.size()) + per_row - 1) / per_row;
    const int w = 400, h = 340;
    auto context = render::CreateContext("osmesa", {w, h});
    render::Renderer renderer(*context);
    render::Image canvas{w * cols, h * rows, {}};
    canvas.rgba.assign(static_cast<size_t>(canvas.width) * canvas.height * 4, 255);
    for (size_t i = 0; i < items.size(); ++i) {
      for (size_t v = 0; v < views.size(); ++v) {
        const int col = int(i % per_row) * int(views.size()) + int(v);
        render::Blit(canvas, Snapshot(renderer, items[i].first, items[i].second, views[v], w, h), col * w,
                     int(i / per_row) * h);
      }
    }
    render::WritePng(out, canvas);
    std::cout << "contact sheet of " << items.size() << " hands -> " << out << "\n";
  });
}

}  // namespace geomatch::app
