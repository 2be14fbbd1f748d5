#include "app/cli_util.h"

#include <deque>

#include "core/common/data_paths.h"

namespace geomatch::app {

std::string* AddDataOption(CLI::App* command) {
  static std::deque<std::string> storage;  // one slot per subcommand, alive for the process
  std::string* slot = &storage.emplace_back();
  command->add_option("--data", *slot, "data-set folder (GenDexGrasp layout); default $GEOMATCH_DATA");
  return slot;
}

DataRoot ResolveDataRoot(const std::string& flag) { return DataDir(flag); }

}  // namespace geomatch::app
