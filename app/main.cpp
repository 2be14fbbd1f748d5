// geomatch: headless command-line tools of GeoMatch Studio.
#include <iostream>

#include "app/commands.h"
#include "core/common/error.h"

int main(int argc, char** argv) {
  CLI::App app{"GeoMatch Studio: multi-embodiment grasping tools (headless commands)", "geomatch"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "geomatch 0.1.0");
  geomatch::app::AddHandInfoCommand(app);
  geomatch::app::AddSampleCommand(app);
  geomatch::app::AddCatalogCommands(app);
  geomatch::app::AddDemoCommand(app);
  geomatch::app::AddMakeObjectCommand(app);
  geomatch::app::AddRenderCommand(app);
  geomatch::app::AddKeypointsCommand(app);
  geomatch::app::AddIkCommand(app);
  geomatch::app::AddContactsCommand(app);
  geomatch::app::AddEvalCommand(app);
  geomatch::app::AddSynthCommand(app);
  geomatch::app::AddDatasetCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const geomatch::Error& e) {
    std::cerr << "geomatch: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "geomatch: internal error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
