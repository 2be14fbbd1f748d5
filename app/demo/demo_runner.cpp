// The main job's runner: each step is one of the project's own commands in a child process.
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/cli_util.h"
#include "app/demo/demo.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/data/grasp_dataset.h"
#include "core/common/subprocess.h"
#include "core/sim/shake.h"

namespace geomatch::app {

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void Runner::Run(const std::string& title, const std::string& name, const std::vector<std::string>& args) {
  if (!title.empty()) Title(title);
  const fs::path log = logs_ / (std::to_string(1000 + count_++).substr(1) + "-" + name + ".log");
  const auto t0 = std::chrono::steady_clock::now();
  const ProgramExit exit = RunProgram(self_, args, log);
  if (!exit.ok()) {
    std::string command = Quote(self_.string());
    for (const std::string& a : args) command += " " + Quote(a);
    throw Error("step '" + name + "' failed (" + (exit.exited ? "exit " + std::to_string(exit.code) : std::string("killed")) +
                "); its output is in " + log.string() + "; command: " + command);
  }
  // Time per kind of step ("predict", "render", ...), for the report.
  seconds_[name.substr(0, name.find('-'))] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool Runner::RunOnce(const std::string& title, const std::string& name, const std::vector<std::string>& args,
                     const fs::path& output, const std::vector<fs::path>& inputs) {
  // The test's revision too: a step's physics verdicts are only as current as the build's test.
  std::string record = "shake test revision " + std::to_string(kShakeTestRevision) + "\n";
  for (const std::string& a : args) record += a + "\n";
  for (const fs::path& f : inputs) record += "input " + f.string() + " " + HashText(ReadFileText(f)) + "\n";
  const fs::path done = output.string() + ".done";
  if (fs::exists(output) && fs::exists(done) && ReadFileText(done) == record) {
    if (!title.empty()) Title(title + " (done before)");
    ++reused_;
    return false;
  }
  Run(title, name, args);
  WriteTextAtomically(done, record);
  return true;
}

void Runner::Title(const std::string& title) { std::cerr << "[" << ++done_ << "/" << steps_ << "] " << title << "\n"; }

}  // namespace geomatch::app
