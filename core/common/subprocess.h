#pragma once
// Runs another program and waits for it, its standard output (and, if asked, its standard error)
// into a log file. The demo's steps and geomatch.predict use it.
#include <filesystem>
#include <string>
#include <vector>

namespace geomatch {

struct ProgramExit {
  bool exited = false;  // false: killed by a signal
  int code = 0;         // the exit status when exited
  bool ok() const { return exited && code == 0; }
};

// `program` with a folder is run as it is, a bare name is searched on PATH. Throws
// geomatch::Error when it cannot be started; a failing program is reported, not thrown.
ProgramExit RunProgram(const std::filesystem::path& program, const std::vector<std::string>& args,
                       const std::filesystem::path& log, bool stderr_to_log = false);

}  // namespace geomatch
