#pragma once
// Running the geomatch executable from a test (GEOMATCH_CLI): its status and output, and the
// README's promise for bad input (one line, "error", status 1).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

namespace geomatch::testing {

struct CliRun {
  int code;
  std::string output;  // stdout and stderr together
};

// `environment`: assignments (NAME=value ...) the command runs with.
inline CliRun Geomatch(const std::string& args, const std::string& environment = "") {
  const std::string prefix = environment.empty() ? "" : "env " + environment + " ";
  const std::string command = prefix + std::string(GEOMATCH_CLI) + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// A failed command prints exactly one line that names `needle`, and exits with status 1.
inline void ExpectOneLineError(const CliRun& run, const std::string& needle) {
  EXPECT_EQ(run.code, 1) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_NE(run.output.find("error"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(needle), std::string::npos) << run.output;
}

}  // namespace geomatch::testing
