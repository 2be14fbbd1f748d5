#include "app/render_sheet.h"

#include <iostream>
#include <map>
#include <memory>

#include "scene/grasp_sheet.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/eval/report_merge.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

struct LoadedHand {
  std::unique_ptr<HandModel> model;
  std::unique_ptr<HandDrawable> drawable;
};

// The grasps to draw, in file order: every one, or the failed ones; at most `count`.
std::vector<int> Chosen(const GraspsFile& file,
                        const std::vector<std::optional<GraspOutcome>>& outcomes,
                        const SheetRequest& r) {
  std::vector<int> chosen;
  for (int i = 0;
       i < static_cast<int>(file.grasps.size()) && static_cast<int>(chosen.size()) < r.count; ++i) {
    if (!r.failures || !outcomes[i]->success) chosen.push_back(i);
  }
  if (chosen.empty())
    ThrowFileError(r.report, "no grasp failed: --failures leaves nothing to draw");
  return chosen;
}

std::string ShortObjectName(const std::string& object) {
  const fs::path p(object);
  return p.has_extension() || object.find('/') != std::string::npos ? p.stem().string() : object;
}

}  // namespace

void RenderSheet(const SheetRequest& r, const DataRoot& data) {
  if (r.count < 1 || r.count > 200) throw Error("--count must be within 1..200");
  if (r.columns < 1 || r.columns > 16) throw Error("--columns must be within 1..16");
  if (r.failures && r.report.empty())
    throw Error("--failures needs --report: which grasps failed is in the report");
  const fs::path out(r.out);
  if (out.extension() != ".png") ThrowFileError(out, "output must be a .png file");
  PrepareOutput(out);
  const GraspsFile file = ReadGraspsFile(r.grasps);
  std::vector<std::optional<GraspOutcome>> outcomes(file.grasps.size());
  if (!r.report.empty()) {
    const EvalReport report = ReadReport(r.report);
    CheckReportCoversBatch(report, MakeBatchId(file.grasps, r.grasps), r.report, r.grasps);
    for (const GraspOutcome& o : report.grasps) outcomes[o.index] = o;
  }
  const std::vector<int> chosen = Chosen(file, outcomes, r);

  std::map<std::string, LoadedHand> hands;  // by resolved reference
  std::map<std::string, std::shared_ptr<const render::MeshGeometry>> objects;
  std::vector<SheetGrasp> sheet;
  int held = 0, failed = 0;
  for (const int i : chosen) {
    const GraspEntry& g = file.grasps[i];
    const std::string ref = ResolveHandRef(g.hand, r.grasps);
    LoadedHand& hand = hands[ref];
    if (!hand.model) {
      hand.model = std::make_unique<HandModel>(LoadHand(ref, data));
      hand.drawable = std::make_unique<HandDrawable>(*hand.model);
    }
    if (!objects.count(g.object))
      objects[g.object] = ToGeometry(LoadMesh(ResolveObject(g.object, data)));
    SheetGrasp s;
    s.index = i;
    s.hand_name = hand.model->name();
    s.object_name = ShortObjectName(g.object);
    s.hand = hand.drawable.get();
    s.object = objects[g.object];
    s.outcome = outcomes[i];
    try {
      s.links = LinkTransforms(*hand.model, g.q);
    } catch (const Error& e) {
      ThrowFileError(r.grasps, "grasp " + std::to_string(i) + ": " + e.what());
    }
    if (s.outcome) (s.outcome->success ? held : failed)++;
    sheet.push_back(std::move(s));
  }
  SheetStyle style;
  style.columns = r.columns;
  auto context = render::CreateContext(r.backend, {style.tile_width, style.tile_height});
  render::Renderer renderer(*context);
  const render::Image image = RenderGraspSheet(renderer, sheet, style);
  render::WritePng(out, image);
  std::cout << "sheet of " << sheet.size() << " of " << file.grasps.size() << " grasps";
  if (!r.report.empty()) std::cout << " (" << held << " held, " << failed << " failed)";
  std::cout << " " << image.width << "x" << image.height << " -> " << out.string() << "\n";
}

}  // namespace geomatch::app
