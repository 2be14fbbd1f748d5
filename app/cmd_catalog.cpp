// geomatch hands / geomatch objects: what names the other commands accept.
#include <iostream>

#include "app/cli_util.h"
#include "app/commands.h"

namespace geomatch::app {

void AddCatalogCommands(CLI::App& app) {
  auto* hands = app.add_subcommand("hands", "List the hand names (project assets, then data set)");
  std::string* hands_data = AddDataOption(hands);
  hands->callback([hands_data] {
    for (const auto& name : KnownHands(ResolveDataRoot(*hands_data))) std::cout << name << "\n";
  });
  auto* objects = app.add_subcommand("objects", "List the object names (project assets, then data set)");
  std::string* objects_data = AddDataOption(objects);
  objects->callback([objects_data] {
    for (const auto& name : KnownObjects(ResolveDataRoot(*objects_data))) std::cout << name << "\n";
  });
}

}  // namespace geomatch::app
