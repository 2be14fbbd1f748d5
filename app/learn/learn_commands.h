#pragma once
// The subcommands of geomatch-learn (app/command_table.h lists them for `geomatch`), one file
// each; main.cpp registers them.
#include <CLI/CLI.hpp>

namespace geomatch::app {

void AddTrainCommand(CLI::App& app);           // cmd_train.cpp
void AddPredictCommand(CLI::App& app);         // cmd_predict.cpp
void AddContactMetricsCommand(CLI::App& app);  // cmd_contact_metrics.cpp
void AddBenchCommand(CLI::App& app);           // cmd_bench.cpp
void AddMultiDexCommands(CLI::App& app);       // cmd_multidex.cpp: dataset import | export

}  // namespace geomatch::app
