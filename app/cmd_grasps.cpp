// geomatch grasps join: several grasps files (predict or baseline runs, one per hand and object,
// e.g. the tasks of a cluster job array) as one, for eval --shard and the inspector.
#include <iostream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/common/error.h"
#include "core/formats/grasps_file.h"

namespace geomatch::app {

void AddGraspsCommand(CLI::App& app) {
  auto* grasps = app.add_subcommand("grasps", "Work with grasps files (join)");
  grasps->require_subcommand(1);
  auto* join = grasps->add_subcommand("join", "Join grasps files into one, in the order given");
  static std::vector<std::string> inputs;
  static std::string out;
  join->add_option("files", inputs, "grasps files (predict, baseline, grasps join)")->required();
  join->add_option("-o,--out", out, "the joined grasps file")->required();
  join->callback([] {
    std::vector<std::filesystem::path> files(inputs.begin(), inputs.end());
    for (const auto& f : files) {
      std::error_code ec;  // `out` need not exist yet
      if (std::filesystem::equivalent(f, out, ec)) {
        throw Error("grasps join: " + out + " is also an input: write the joined file elsewhere");
      }
    }
    const GraspsFile all = JoinGraspsFiles(files, out);
    WriteGraspsFile(out, all, -1);
    std::cout << "joined " << all.grasps.size() << " grasps from " << files.size() << " file(s) -> " << out << "\n";
  });
}

}  // namespace geomatch::app
