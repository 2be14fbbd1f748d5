// geomatch: headless command-line tools of GeoMatch Studio.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "app/cli_util.h"
#include "app/command_table.h"
#include "app/commands.h"
#include "core/common/error.h"

namespace {

// The network's commands live in geomatch-learn (the only program linked with LibTorch,
// app/command_table.h); the commands here hand over to it, so users need to know one name.
int RunLearn(int argc, char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path learn = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "geomatch-learn";
  if (!std::filesystem::exists(learn)) {
    std::cerr << "geomatch: error: " << learn.string() << " not found (build the geomatch-learn target)\n";
    return 1;
  }
  std::vector<char*> args = {const_cast<char*>(learn.c_str())};
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  geomatch::app::SetLearnEnvironment();  // here, so geomatch-learn need not start twice
  ::execv(learn.c_str(), args.data());
  std::cerr << "geomatch: error: cannot run " << learn.string() << ": " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using geomatch::app::kLearnCommands;
  if (const geomatch::app::LearnCommand* c = geomatch::app::FindLearnCommand(argc, argv)) {
    // A top-level name may differ in geomatch-learn (learn-bench is its bench); the table's
    // literals stay alive for exec.
    if (c->name.find(' ') == std::string_view::npos) argv[1] = const_cast<char*>(c->learn.data());
    return RunLearn(argc, argv);
  }
  CLI::App app{"GeoMatch Studio: multi-embodiment grasping tools (headless commands)", "geomatch"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "geomatch 0.1.0");
  geomatch::app::AddHandInfoCommand(app);
  geomatch::app::AddSampleCommand(app);
  geomatch::app::AddCatalogCommands(app);
  geomatch::app::AddDemoCommand(app);
  geomatch::app::AddOnboardCommand(app);
  geomatch::app::AddMakeObjectCommand(app);
  geomatch::app::AddRenderCommand(app);
  geomatch::app::AddKeypointsCommand(app);
  geomatch::app::AddIkCommand(app);
  geomatch::app::AddContactsCommand(app);
  geomatch::app::AddEvalCommand(app);
  geomatch::app::AddShakeBenchCommand(app);
  geomatch::app::AddSynthCommand(app);
  geomatch::app::AddDatasetCommand(app);
  geomatch::app::AddBaselineCommand(app);
  geomatch::app::AddGraspsCommand(app);
  // Listed for --help; run by geomatch-learn (see RunLearn). Nested ones (dataset import) are
  // listed by their parent command.
  for (const geomatch::app::LearnCommand& c : kLearnCommands) {
    if (!c.listed || c.name.find(' ') != std::string_view::npos) continue;
    app.add_subcommand(std::string(c.name), std::string(c.help) + " (runs geomatch-learn " + std::string(c.learn) + ")");
  }
  // CLI11 answers an unknown word with "A subcommand is required": name the word instead.
  if (argc > 1 && argv[1][0] != '-') {
    const auto named = app.get_subcommands([&](const CLI::App* c) { return c->check_name(argv[1]); });
    if (named.empty()) {
      std::cerr << "geomatch: error: unknown command '" << argv[1] << "' (see --help)\n";
      return 1;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return geomatch::app::ReportParseError(app, e, "geomatch");
  } catch (const geomatch::Error& e) {
    std::cerr << "geomatch: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "geomatch: internal error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
