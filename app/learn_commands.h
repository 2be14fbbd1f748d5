#pragma once
// Subcommands of geomatch-learn that live outside learn_main.cpp.
#include <CLI/CLI.hpp>

namespace geomatch::app {

// `dataset import` and `dataset export` (MultiDex pickles).
void AddMultiDexCommands(CLI::App& app);

}  // namespace geomatch::app
