#pragma once
// Small helpers shared by the subcommands.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "core/data/catalog.h"

namespace geomatch::app {

// Adds --data DIR (default: $GEOMATCH_DATA) to a subcommand; returns the storage.
std::string* AddDataOption(CLI::App* command);
// What a command-line parse error returns: --help and --version print as CLI11 does (exit 0);
// any other error is one line, "<program>: error: <what> (see --help)", and exit 1, like the
// project's other errors.
int ReportParseError(const CLI::App& app, const CLI::ParseError& e, const char* program);
// The data-set root named by --data or GEOMATCH_DATA (throws if it does not exist).
DataRoot ResolveDataRoot(const std::string& flag);
// "i/N" of --shard: this is part i (0-based) of N.
std::pair<int, int> ParseShard(const std::string& text);
// Object names from a list file (one per line, '#' comments), a comma-separated list, or one
// mesh file (that object); duplicates dropped. Throws for a list with no names.
std::vector<std::string> ReadObjectList(const std::string& text);
// "a,b,c" -> {"a", "b", "c"} (empty items dropped).
std::vector<std::string> SplitList(const std::string& text);
// {"a", "b", "c"} -> "a,b,c": a list option's value.
std::string JoinList(const std::vector<std::string>& items);
// --tries "1,2,4,8,16": try counts, each within 1..64, sorted and without repeats (throws naming
// `option` for anything else). Their largest is how many chains or draws a grasp gets.
std::vector<size_t> ParseTries(const std::string& text, const std::string& option = "--tries");
// The key a data set files an object under: a mesh path's stem, else the name itself.
std::string ObjectKey(const std::string& name_or_mesh);
// A file's bytes ("" when it is missing; geomatch::Error when it is no regular file or too large).
std::string ReadFileText(const std::filesystem::path& path);
// Default worker count: all cores.
int DefaultJobs();
// This program's own executable (the main job and onboarding run their steps as its children);
// throws geomatch::Error naming `command` when /proc/self/exe cannot be read.
std::filesystem::path SelfExecutable(const std::string& command);
// Adds --protocol gendexgrasp|gravity (the physics test, core/sim/shake.h) to a command.
void AddProtocolOption(CLI::App* command, std::string* protocol, const std::string& help);
// Adds --engine ode|mujoco (which engine runs the physics test, core/sim/sim_world.h).
void AddEngineOption(CLI::App* command, std::string* engine);
// --penetration-field grid|tree: what IK's penetration term reads, the object's distance on a
// grid (the default, fast) or SurfaceDistance's tree search (exact at every point, as before).
void AddPenetrationFieldOption(CLI::App* command, std::string* field);
// geomatch-learn's thread settings, which libgomp and OpenBLAS read once, when they load; each
// unless the user set it:
//   OMP_WAIT_POLICY=PASSIVE: LibTorch's OpenMP threads sleep after each parallel region instead
//     of spinning on the cores that OpenBLAS's own threads need for the matrix products
//     (measured: paper-preset training step 0.38 -> 0.15 s per sample, inference 430 -> 134 ms);
//   OPENBLAS_THREAD_TIMEOUT=4: OpenBLAS's idle threads sleep after 2^4 cycles instead of 2^28
//     (about 0.1 s) of sched_yield, which took the cores from LibTorch's elementwise operators
//     between the products (measured: the step's median 1.085 -> 1.009 s, six runs each).
// Returns true if it changed the environment.
bool SetLearnEnvironment();

}  // namespace geomatch::app
