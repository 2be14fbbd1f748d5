// geomatch grasps join | import | export: several grasps files (predict or baseline runs, one per
// hand and object, e.g. the tasks of a cluster job array) as one, for eval --shard and the
// inspector; and grasps of other tools, keyed by joint name, into a grasps file and back.
#include <iostream>
#include <map>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/formats/grasps_file.h"
#include "core/formats/joint_grasps_file.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

void Join(const std::vector<std::string>& inputs, const std::string& out) {
  std::vector<fs::path> files(inputs.begin(), inputs.end());
  for (const auto& f : files) {
    std::error_code ec;  // `out` need not exist yet
    if (fs::equivalent(f, out, ec)) {
      throw Error("grasps join: " + out + " is also an input: write the joined file elsewhere");
    }
  }
  const GraspsFile all = JoinGraspsFiles(files, out);
  WriteGraspsFile(out, all, -1);
  std::cout << "joined " << all.grasps.size() << " grasps from " << files.size() << " file(s) -> "
            << out << "\n";
}

void Import(const fs::path& joints_file, const fs::path& out, const DataRoot& data) {
  PrepareOutput(out);
  const JointGraspsFile file = ReadJointGraspsFile(joints_file);
  const HandModel hand = LoadHand(ResolveHandRef(file.hand, joints_file), data);
  const std::string ref = HandRefFor(hand, out);
  GraspsFile grasps;
  grasps.method = "import";
  for (size_t i = 0; i < file.grasps.size(); ++i) {
    grasps.grasps.push_back(JointGraspToEntry(
        hand, ref, file.grasps[i], joints_file.string() + ": grasp " + std::to_string(i)));
  }
  WriteGraspsFile(out, grasps);
  std::cout << "imported " << grasps.grasps.size() << " " << hand.name() << " grasps from "
            << joints_file.string() << " -> " << out.string() << "\n";
}

void Export(const fs::path& grasps_file, const fs::path& out, const DataRoot& data) {
  PrepareOutput(out);
  const GraspsFile grasps = ReadGraspsFile(grasps_file);
  const std::string hand_ref = ResolveHandRef(grasps.grasps.front().hand, grasps_file);
  for (size_t i = 0; i < grasps.grasps.size(); ++i) {
    if (ResolveHandRef(grasps.grasps[i].hand, grasps_file) != hand_ref) {
      ThrowFileError(grasps_file, "grasp " + std::to_string(i) + " is of hand '" +
                                      grasps.grasps[i].hand + "', grasp 0 of '" +
                                      grasps.grasps.front().hand +
                                      "': a joint-name file holds one hand's grasps");
    }
  }
  const HandModel hand = LoadHand(hand_ref, data);
  JointGraspsFile file{HandRefFor(hand, out), {}};
  for (size_t i = 0; i < grasps.grasps.size(); ++i) {
    try {
      file.grasps.push_back(EntryToJointGrasp(hand, grasps.grasps[i]));
    } catch (const Error& e) {
      ThrowFileError(grasps_file, "grasp " + std::to_string(i) + ": " + e.what());
    }
  }
  WriteJointGraspsFile(out, file);
  std::cout << "exported " << file.grasps.size() << " " << hand.name()
            << " grasps by joint name -> " << out.string() << "\n";
}

}  // namespace

void AddGraspsCommand(CLI::App& app) {
  auto* grasps = app.add_subcommand("grasps", "Work with grasps files (join, import, export)");
  grasps->require_subcommand(1);
  auto* join = grasps->add_subcommand("join", "Join grasps files into one, in the order given");
  static std::vector<std::string> inputs;
  static std::string out;
  join->add_option("files", inputs, "grasps files (predict, baseline, grasps join)")->required();
  join->add_option("-o,--out", out, "the joined grasps file")->required();
  join->callback([] { Join(inputs, out); });

  static std::string joints_in, import_out;
  auto* import = grasps->add_subcommand(
      "import", "A grasps file from grasps of another tool, keyed by joint name");
  import
      ->add_option("--joints", joints_in,
                   "joint-name grasps file (docs/FORMATS.md, \"Joint-name grasps\")")
      ->required();
  import->add_option("-o,--out", import_out, "the grasps file to write")->required();
  std::string* import_data = AddDataOption(import);
  import->callback([import_data] { Import(joints_in, import_out, ResolveDataRoot(*import_data));
});

static std::string export_in, export_out;
static bool joints_format = false;
auto* exp =
    grasps->add_subcommand("export", "A grasps file's poses for other tools, keyed by joint name");
exp->add_flag("--joints", joints_format,
              "write the joint-name grasps file (the one format, for now)")
    ->required();
exp->add_option("--grasps", export_in, "grasps file of one hand")->required();
exp->add_option("-o,--out", export_out, "the joint-name file to write")->required();
std::string* export_data = AddDataOption(exp);
exp->callback([export_data] { Export(export_in, export_out, ResolveDataRoot(*export_data)); });
}

}  // namespace geomatch::app
