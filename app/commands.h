#pragma once
// Each subcommand registers itself on the CLI11 app; its callback throws geomatch::Error on bad
// input, which main() turns into one line on stderr and exit code 1.
#include <CLI/CLI.hpp>

namespace geomatch::app {

void AddHandInfoCommand(CLI::App& app);
void AddSampleCommand(CLI::App& app);
void AddCatalogCommands(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddOnboardCommand(CLI::App& app);
void AddMakeObjectCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddKeypointsCommand(CLI::App& app);
void AddIkCommand(CLI::App& app);
void AddContactsCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddShakeBenchCommand(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddDatasetCommand(CLI::App& app);
void AddBaselineCommand(CLI::App& app);
void AddGraspsCommand(CLI::App& app);

}  // namespace geomatch::app
