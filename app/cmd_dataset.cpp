// geomatch dataset info | sheet | from-grasps (import | export are in learn_dataset.cpp): what a grasp data set
// (geomatch synth) holds, in numbers and in pictures, and a data set made of grasps that held.
#include <algorithm>
#include <iostream>
#include <map>

#include "app/cli_util.h"
#include "app/command_table.h"
#include "app/commands.h"
#include "scene/contact_sheet.h"
#include "scene/scene_builder.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/data/dataset_from_grasps.h"
#include "core/data/grasp_dataset.h"
#include "core/eval/grasp_eval.h"
#include "core/eval/report_merge.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/hand_ref.h"
#include "core/hand/keypoints.h"
#include "core/hand/kinematics.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace geomatch::app {
namespace {

void Info(const std::string& dir) {
  const GraspDataset d = GraspDataset::Open(dir);
  const Manifest& m = d.manifest();
  std::cout << dir << ": data set " << m.id << ", " << m.hands.size() << " hand(s), " << m.objects.size()
            << " object(s), " << d.records().size() << " attempts\n";
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> counts;  // (hand, object) -> kept, attempts
  for (const GraspRecord& r : d.records()) {
    auto& c = counts[{r.hand, r.object}];
    c.first += r.kept;
    ++c.second;
  }
  std::printf("%-18s %-32s %6s %9s\n", "hand", "object", "kept", "attempts");
  for (const auto& [key, c] : counts) {
    std::printf("%-18s %-32s %6d %9d\n", key.first.c_str(), key.second.c_str(), c.first, c.second);
  }
}

// One tile: the object and the hand at the grasp, framed on the object and the keypoints (a
// whole forearm would make the grasp itself tiny).
render::Image Tile(render::Renderer& renderer, const HandModel& hand, const KeypointSet& keypoints,
                   const std::shared_ptr<const render::MeshGeometry>& object, const render::Bounds3f& object_bounds,
                   const GraspRecord& r, const std::string& view, int w, int h) {
  render::Scene scene;
  AddObject(scene, object);
  const auto T = LinkTransforms(hand, r.q);
  HandDrawable(hand).Draw(scene, T, 0.9f);
  render::Bounds3f frame = object_bounds;
  const auto points = KeypointPositions(hand, keypoints, T);
  for (int i = 0; i < points.rows(); ++i) frame.Extend(Eigen::Vector3d(points.row(i).transpose()).cast<float>());
  scene.camera = FramingCamera(frame, view, float(w) / float(h));
  scene.grid = false;
  scene.texts.push_back({r.object + " #" + std::to_string(r.attempt), {8, 6}});
  return renderer.Render(scene, w, h);
}

void Sheet(const std::string& dir, const std::string& hand_name, int count, const std::string& view,
           const std::string& out, const DataRoot& root) {
  if (count < 1 || count > 200) throw Error("--count must be within 1..200");
  const GraspDataset d = GraspDataset::Open(dir);
  if (!d.manifest().hands.count(hand_name)) ThrowFileError(dir, "has no hand '" + hand_name + "'");
  const HandModel hand = LoadHand(hand_name, root);
  const KeypointSet keypoints =
      KeypointsFromJson(d.manifest().hands.at(hand_name).keypoints, hand, dir + " manifest");
  // Grasps spread over the objects: the first of every object, then the second, ...
  std::map<std::string, std::vector<const GraspRecord*>> by_object;
  for (const GraspRecord* r : d.Kept(hand_name)) by_object[r->object].push_back(r);
  if (by_object.empty()) ThrowFileError(dir, "has no kept grasps of '" + hand_name + "'");
  std::vector<const GraspRecord*> chosen;
  for (size_t k = 0; static_cast<int>(chosen.size()) < count; ++k) {
    bool any = false;
    for (const auto& [object, records] : by_object) {
      if (k < records.size() && static_cast<int>(chosen.size()) < count) {
        chosen.push_back(records[k]);
        any = true;
      }
    }
    if (!any) break;
  }
  const int w = 320, h = 280;
  SheetCanvas canvas(static_cast<int>(chosen.size()), 4, w, h);
  auto context = render::CreateContext("osmesa", {w, h});
  render::Renderer renderer(*context);
  std::map<std::string, std::pair<std::shared_ptr<const render::MeshGeometry>, render::Bounds3f>> meshes;
  for (size_t i = 0; i < chosen.size(); ++i) {
    const GraspRecord& r = *chosen[i];
    if (!meshes.count(r.object)) {
      const TriMesh mesh = LoadMesh(ResolveObject(d.manifest().objects.at(r.object).source, root));
      render::Bounds3f b;
      b.min = mesh.vertices.colwise().minCoeff().transpose().cast<float>();
      b.max = mesh.vertices.colwise().maxCoeff().transpose().cast<float>();
      meshes[r.object] = {ToGeometry(mesh), b};
    }
    const auto& [geometry, bounds] = meshes[r.object];
    canvas.Place(static_cast<int>(i),
                 Tile(renderer, hand, keypoints, geometry, bounds, r, view, w, h));
  }
  render::WritePng(out, canvas.image());
  std::cout << "contact sheet of " << chosen.size() << " " << hand_name << " grasps on " << by_object.size()
            << " object(s) -> " << out << "\n";
}

struct FromGraspsArgs {
  std::string like, grasps, out;
  std::vector<std::string> held;
};

// One report's verdicts on every grasp of `grasps` (read from `grasps_file`, whose batch identity is
// `batch`), refusing a report of other grasps or a shard.
GraspVerdicts ReportVerdicts(const std::string& report_file, const std::vector<GraspEntry>& grasps,
                             const std::string& grasps_file, const BatchId& batch) {
  const EvalReport report = ReadReport(report_file);
  CheckReportCoversBatch(report, batch, report_file, grasps_file);
  GraspVerdicts v;
  // A verdict of another engine is another test (an ODE one keeps its protocol's name alone).
  v.protocol = report.engine == "ode" ? report.protocol : report.protocol + "@" + report.engine;
  v.held.assign(grasps.size(), false);
  for (const GraspOutcome& o : report.grasps) v.held[o.index] = o.success;
  return v;
}

void FromGrasps(const FromGraspsArgs& a, const DataRoot& root) {
  PrepareOutput(a.out, true);
  if (std::filesystem::exists(a.out)) ThrowFileError(a.out, "already exists; write the data set into a new folder");
  const GraspDataset like = GraspDataset::Open(a.like);
  const GraspsFile file = ReadGraspsFile(a.grasps);
  const BatchId batch = MakeBatchId(file.grasps, a.grasps);  // hashes every pose: once
  std::vector<GraspVerdicts> verdicts;
  for (const std::string& report : a.held) {
    verdicts.push_back(ReportVerdicts(report, file.grasps, a.grasps, batch));
    for (size_t k = 0; k + 1 < verdicts.size(); ++k) {
      if (verdicts[k].protocol == verdicts.back().protocol) {
        ThrowFileError(report, "is a second report of the " + verdicts.back().protocol + " test");
      }
    }
  }
  // The data set's names for each grasp's hand and object; a URDF hand is loaded for its name.
  std::map<std::string, std::string> hand_names;
  std::vector<GraspKeys> keys;
  for (const GraspEntry& g : file.grasps) {
    if (!hand_names.count(g.hand)) {
      hand_names[g.hand] = like.manifest().hands.count(g.hand) ? g.hand : LoadHand(ResolveHandRef(g.hand, a.grasps), root).name();
    }
    keys.push_back({hand_names[g.hand], ObjectKey(g.object)});
  }
  nlohmann::json provenance = {{"file", std::filesystem::path(a.grasps).filename().string()},
                               {"batch", batch.id}};
  if (file.method) provenance["method"] = *file.method;
  if (file.model) provenance["model"] = *file.model;
  const auto counts = WriteDatasetFromGrasps(like, file.grasps, keys, verdicts, a.grasps, provenance, a.out);
  std::string protocols;
  for (const GraspVerdicts& v : verdicts) protocols += (protocols.empty() ? "" : " and ") + v.protocol;
  std::cout << "data set " << a.out << ": the grasps of " << a.grasps << " that held under the " << protocols
            << " test, with the hands and clouds of " << a.like << "\n";
  for (const auto& [hand, c] : counts) std::cout << "  " << hand << ": " << c.kept << " of " << c.grasps << " kept\n";
}

}  // namespace

void AddDatasetCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("dataset", "Summarise or picture a grasp data set (geomatch synth)");
  cmd->require_subcommand(1);
  static std::string dir, hand, view = "iso", out;
  static int count = 16;
  auto* info = cmd->add_subcommand("info", "kept grasps and attempts per hand and object");
  info->add_option("dir", dir, "data-set folder")->required();
  info->callback([] { Info(dir); });
  auto* sheet = cmd->add_subcommand("sheet", "contact sheet of kept grasps of one hand");
  sheet->add_option("dir", dir, "data-set folder")->required();
  sheet->add_option("--hand", hand, "hand")->required();
  sheet->add_option("--count", count, "grasps on the sheet")->capture_default_str();
  sheet->add_option("--view", view, "front, back, side, left, top, iso")->capture_default_str();
  sheet->add_option("-o,--out", out, "output PNG")->required();
  std::string* data = AddDataOption(sheet);
  sheet->callback([data] { Sheet(dir, hand, count, view, out, ResolveDataRoot(*data)); });
  static FromGraspsArgs fg;
  auto* from = cmd->add_subcommand("from-grasps",
                                   "a data set of the grasps that held: a grasps file, its eval reports, and the data set "
                                   "whose hands and clouds it uses (true contacts through the pose step -> training data)");
  from->add_option("--like", fg.like, "data set whose hands (keypoints) and object clouds the grasps use")->required();
  from->add_option("--grasps", fg.grasps, "grasps file (e.g. baseline --method true-contacts, then grasps join)")->required();
  from->add_option("--held", fg.held, "eval report of that grasps file; with several (one per protocol) a grasp is kept "
                                      "when it held in every one")
      ->required();
  from->add_option("-o,--out", fg.out, "new data-set folder")->required();
  std::string* from_data = AddDataOption(from);
  from->callback([from_data] { FromGrasps(fg, ResolveDataRoot(*from_data)); });
  // Listed for --help; run by geomatch-learn (LibTorch reads the pickles), see main.cpp.
  for (const char* sub : {"import", "export"}) {  // listed here, run by geomatch-learn (main.cpp)
    cmd->add_subcommand(sub, std::string(LearnHelp(std::string("dataset ") + sub)) + " (runs geomatch-learn)");
  }
}

}  // namespace geomatch::app
