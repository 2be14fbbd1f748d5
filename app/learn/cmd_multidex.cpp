// geomatch dataset import | export: MultiDex's PyTorch pickles to and from our data-set folder.
// Part of geomatch-learn because only LibTorch reads and writes torch.save files; the conversion
// itself is core/data/multidex.h and this file includes no LibTorch header.
#include <chrono>
#include <iostream>

#include "app/cli_util.h"
#include "app/command_table.h"
#include "app/learn/learn_commands.h"
#include "core/common/error.h"
#include "core/model/multidex_pickle.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

struct ImportArgs {
  std::string grasps, clouds, out;
};

void RunImport(const ImportArgs& a, const DataRoot& root) {
  const auto t0 = std::chrono::steady_clock::now();
  const MultiDexSet set = ReadMultiDex(a.grasps, a.clouds);
  const ImportReport report = ImportMultiDex(set, a.grasps, HashFile(a.grasps) + HashFile(a.clouds), root, a.out);
  for (const auto& [hand, n] : report.grasps_per_hand) std::cout << "  " << hand << ": " << n << " grasps\n";
  std::cout << "imported " << set.grasps.size() << " grasps on " << report.objects << " objects into " << a.out
            << " (normals: " << report.mesh_normals << " from meshes, " << report.estimated_normals
            << " estimated from the cloud) in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
}

struct ExportArgs {
  std::string dir, out, hands;
};

void RunExport(const ExportArgs& a) {
  const GraspDataset dataset = GraspDataset::Open(a.dir);
  const MultiDexSet set = ExportMultiDex(dataset, SplitList(a.hands));
  const fs::path out(a.out);
  fs::create_directories(out);
  const fs::path grasps = out / "multidex_grasps.pt", clouds = out / "object_point_clouds.pt";
  WriteMultiDex(set, grasps, clouds);
  std::cout << "exported " << set.grasps.size() << " kept grasps on " << set.clouds.size() << " objects -> "
            << grasps.string() << ", " << clouds.string() << "\n";
}

}  // namespace

void AddMultiDexCommands(CLI::App& app) {
  auto* dataset = app.add_subcommand("dataset", "MultiDex import and export of grasp data sets");
  dataset->require_subcommand(1);
  static ImportArgs i;
  auto* import = dataset->add_subcommand("import", std::string(LearnHelp("dataset import")));
  import->add_option("--grasps", i.grasps, "MultiDex grasps file {'info', 'metadata'} (.pt)")->required();
  import->add_option("--clouds", i.clouds, "object_point_clouds.pt {object: Tensor[N, 3]}")->required();
  import->add_option("-o,--out", i.out, "new data-set folder")->required();
  std::string* data = AddDataOption(import);
  import->callback([data] { RunImport(i, ResolveDataRoot(*data)); });
  static ExportArgs e;
  auto* exp = dataset->add_subcommand("export", std::string(LearnHelp("dataset export")));
  exp->add_option("dir", e.dir, "data-set folder")->required();
  exp->add_option("--hands", e.hands, "these hands only (a,b)");
  exp->add_option("-o,--out", e.out, "folder for multidex_grasps.pt and object_point_clouds.pt")->required();
  exp->callback([] { RunExport(e); });
}

}  // namespace geomatch::app
