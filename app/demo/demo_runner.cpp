// The main job's runner: each step is one of the project's own commands in a child process.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <iostream>

#include "app/demo/demo.h"
#include "core/common/error.h"

extern char** environ;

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
  std::vector<std::string> all = {self_.string()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, self_.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error("demo: cannot run " + self_.string() + ": " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string command;
    for (const std::string& a : all) command += (command.empty() ? "" : " ") + Quote(a);
    throw Error("step '" + name + "' failed (" +
                (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : std::string("killed")) +
                "); its output is in " + log.string() + "; command: " + command);
  }
  // Time per kind of step ("predict", "render", ...), for the report.
  seconds_[name.substr(0, name.find('-'))] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Runner::Title(const std::string& title) { std::cerr << "[" << ++done_ << "/" << steps_ << "] " << title << "\n"; }

}  // namespace geomatch::app
