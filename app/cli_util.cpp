#include "app/cli_util.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>
#include <utility>

#include "core/common/error.h"
#include "core/common/input_file.h"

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

std::string ReadFileText(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec) ? ReadInputFile(path, kMaxBinaryInputBytes) : std::string();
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

void AddEngineOption(CLI::App* command, std::string* engine) {
  command
      ->add_option("--engine", *engine,
                   "physics engine of the test: ode (the default; the paper's tables) or mujoco (docs/PROTOCOL.md, "
                   "\"The MuJoCo engine\")")
      ->check(CLI::IsMember({"ode", "mujoco"}))
      ->capture_default_str();
}

void AddPenetrationFieldOption(CLI::App* command, std::string* field) {
  command
      ->add_option("--penetration-field", *field,
                   "IK's penetration term reads the object's distance on a grid (fast) or by a tree search of its surface samples (exact, slow)")
      ->check(CLI::IsMember({"grid", "tree"}))
      ->capture_default_str();
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string JoinList(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ",") + item;
  return out;
}

std::vector<size_t> ParseTries(const std::string& text, const std::string& option) {
  std::vector<size_t> tries;
  for (const std::string& item : SplitList(text)) {
    size_t used = 0;
    int k = 0;
    try {
      k = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || k < 1 || k > 64) {
      throw Error("bad " + option + " '" + text + "': '" + item + "' is not a try count within 1..64");
    }
    tries.push_back(static_cast<size_t>(k));
  }
  if (tries.empty()) throw Error(option + " needs at least one try count (like 1,2,4,8,16)");
  std::sort(tries.begin(), tries.end());
  tries.erase(std::unique(tries.begin(), tries.end()), tries.end());
  return tries;
}

std::string ObjectKey(const std::string& name) {
  return name.find('/') != std::string::npos || std::filesystem::path(name).has_extension()
             ? std::filesystem::path(name).stem().string()
             : name;
}

bool SetLearnEnvironment() {
  bool changed = false;
  for (const auto& [name, value] : {std::pair{"OMP_WAIT_POLICY", "PASSIVE"}, std::pair{"OPENBLAS_THREAD_TIMEOUT", "4"}}) {
    if (std::getenv(name)) continue;
    ::setenv(name, value, 1);
    changed = true;
  }
  return changed;
}

// Object names from a list file (one per line, '#' comments), a comma-separated list, or one mesh file.
std::vector<std::string> ReadObjectList(const std::string& text) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  auto add = [&](std::string name) {
    const auto b = name.find_first_not_of(" \t\r"), e = name.find_last_not_of(" \t\r");
    if (b == std::string::npos) return;
    name = name.substr(b, e - b + 1);
    if (name.empty() || name[0] == '#') return;
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  };
  std::error_code ec;  // a long a,b,c list is no file name (ENAMETOOLONG), not an error
  std::string ext = fs::path(text).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const bool mesh_ext = ext == ".obj" || ext == ".stl" || ext == ".ply" || ext == ".off" || ext == ".dae";
  if (mesh_ext && text.find(',') == std::string::npos && fs::is_regular_file(text, ec)) {
    return {text};  // one mesh file is one object, not a list of names
  }
  if (fs::is_regular_file(text, ec)) {
    std::ifstream in(text);
    for (std::string line; std::getline(in, line);) add(line.substr(0, line.find('#')));
    if (names.empty()) ThrowFileError(text, "lists no objects");
  } else {
    std::stringstream in(text);
    for (std::string name; std::getline(in, name, ',');) add(name);
    if (names.empty()) throw Error("--objects: no object names in '" + text + "' (a list file or a,b,c)");
  }
  return names;
}

}  // namespace geomatch::app
