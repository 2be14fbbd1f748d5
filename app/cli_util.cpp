#include "app/cli_util.h"

#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "core/common/error.h"

#include "core/common/data_paths.h"

namespace geomatch::app {

int ReportParseError(const CLI::App& app, const CLI::ParseError& e, const char* program) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
  std::cerr << program << ": error: " << e.what() << " (see --help)\n";
  return 1;
}

std::string* AddDataOption(CLI::App* command) {
  static std::deque<std::string> storage;  // one slot per subcommand, alive for the process
  std::string* slot = &storage.emplace_back();
  command->add_option("--data", *slot, "data-set folder (GenDexGrasp layout); default $GEOMATCH_DATA");
  return slot;
}

DataRoot ResolveDataRoot(const std::string& flag) { return DataDir(flag); }

std::pair<int, int> ParseShard(const std::string& text) {
  int i = -1, n = -1;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || n < 1 || i < 0 || i >= n) {
    throw Error("bad --shard '" + text + "' (want i/N with 0 <= i < N)");
  }
  return {i, n};
}

int DefaultJobs() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::filesystem::path SelfExecutable(const std::string& command) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error(command + ": cannot find its own executable (/proc/self/exe)");
  return self;
}

void AddProtocolOption(CLI::App* command, std::string* protocol, const std::string& help) {
  command->add_option("--protocol", *protocol, help)->check(CLI::IsMember({"gendexgrasp", "gravity"}))->capture_default_str();
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string ObjectKey(const std::string& name) {
  return name.find('/') != std::string::npos || std::filesystem::path(name).has_extension()
             ? std::filesystem::path(name).stem().string()
             : name;
}

bool SetLearnEnvironment() {
  if (std::getenv("OMP_WAIT_POLICY")) return false;
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  return true;
}

}  // namespace geomatch::app
