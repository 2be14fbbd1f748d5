// geomatch-learn: the commands that need the network (LibTorch), in their own executable so the
// other commands start without LibTorch's ~0.5 s and 160 MB. `geomatch train|predict ...` run
// this program (app/command_table.h); each command is its own cmd_*.cpp here.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <thread>
#include <torch/torch.h>

#include "app/cli_util.h"
#include "app/learn/learn_commands.h"
#include "core/common/error.h"

int main(int argc, char** argv) {
  using namespace geomatch::app;
  // libgomp has read its settings by now; with new ones, start again (once: the variable is set).
  if (SetLearnEnvironment()) ::execv("/proc/self/exe", argv);
  // glibc serves blocks over 32 MiB (and smaller ones at first) with fresh mmap pages and unmaps
  // them on free, so every large tensor paid a page fault per 4 KiB: the paper preset's
  // [16384, 512] products ran at 35 GFLOP/s instead of 160. Keep freed memory for reuse instead.
  ::mallopt(M_MMAP_MAX, 0);
  ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
  ::mallopt(M_TOP_PAD, 256 << 20);
  CLI::App app{"GeoMatch Studio: train the GeoMatch network and predict grasps (LibTorch)", "geomatch-learn"};
  app.require_subcommand(1);
  AddTrainCommand(app);
  AddContactMetricsCommand(app);
  AddPredictCommand(app);
  AddBenchCommand(app);
  AddMultiDexCommands(app);
  // Debian's LibTorch starts with one intra-op thread on this machine; use every core unless
  // told otherwise (measured: the paper-preset training step runs on 1 thread by default).
  if (!std::getenv("OMP_NUM_THREADS")) torch::set_num_threads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return geomatch::app::ReportParseError(app, e, "geomatch-learn");
  } catch (const geomatch::Error& e) {
    std::cerr << "geomatch-learn: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "geomatch-learn: internal error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
