#include "core/common/process_pool.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/common/error.h"

namespace geomatch {
namespace {

bool WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

// The worker's loop: tasks from `in`, results to `out`, until the parent closes `in`.
[[noreturn]] void WorkerMain(int in, int out, const std::function<std::string(const std::string&)>& work) {
  std::string buffer;
  char chunk[4096];
  for (;;) {
    const size_t nl = buffer.find('\n');
    if (nl == std::string::npos) {
      const ssize_t n = ::read(in, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) ::_exit(0);
      buffer.append(chunk, static_cast<size_t>(n));
      continue;
    }
    const std::string task = buffer.substr(0, nl);
    buffer.erase(0, nl + 1);
    std::string result = work(task);
    for (char& c : result) {
      if (c == '\n') c = ' ';
    }
    if (!WriteAll(out, result + "\n")) ::_exit(1);
  }
}

}  // namespace

ProcessPool::ProcessPool(int jobs, std::function<std::string(const std::string&)> work) : work_(std::move(work)) {
  if (jobs < 1) throw Error("a process pool needs at least one worker");
  ::signal(SIGPIPE, SIG_IGN);  // a dead worker's pipe reports an error instead of killing us
  workers_.resize(jobs);
  for (Worker& w : workers_) Start(w);
}

ProcessPool::~ProcessPool() {
  for (Worker& w : workers_) Stop(w);
}

void ProcessPool::Start(Worker& w) {
  int tasks[2], results[2];
  if (::pipe(tasks) != 0 || ::pipe(results) != 0) throw Error("cannot create pipes for a worker process");
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(std::string("cannot start a worker process: ") + std::strerror(errno));
  if (pid == 0) {
    // A worker never outlives the process that started it: an orphan would hold what it inherited
    // (a data set's grasps-file lock) until its task ended.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);  // the parent died before the line above
    ::close(tasks[1]);
    ::close(results[0]);
    // Other workers' pipe ends are not ours to hold open.
    for (Worker& other : workers_) {
      if (other.to >= 0) ::close(other.to);
      if (other.from >= 0) ::close(other.from);
    }
    WorkerMain(tasks[0], results[1], work_);
  }
  ::close(tasks[0]);
  ::close(results[1]);
  w.pid = pid;
  w.to = tasks[1];
  w.from = results[0];
  w.buffer.clear();
  w.task.reset();
}

void ProcessPool::Stop(Worker& w) {
  if (w.to >= 0) ::close(w.to);
  if (w.from >= 0) ::close(w.from);
  w.to = w.from = -1;
  if (w.pid > 0) {
    if (w.task) ::kill(w.pid, SIGKILL);  // still busy: its result is not wanted any more
    int status = 0;
    ::waitpid(w.pid, &status, 0);
  }
  w.pid = -1;
}

void ProcessPool::Submit(std::string task) {
  for (char& c : task) {
    if (c == '\n') c = ' ';
  }
  queue_.push_back(std::move(task));
  Dispatch();
}

int ProcessPool::Pending() const {
  int running = 0;
  for (const Worker& w : workers_) running += w.task.has_value();
  return running + static_cast<int>(queue_.size() - head_);
}

void ProcessPool::Dispatch() {
  for (Worker& w : workers_) {
    if (head_ >= queue_.size()) break;
    if (w.task) continue;
    w.task = queue_[head_++];
    if (!WriteAll(w.to, *w.task + "\n")) {
      // Dead before it could take the task: Next() reports the loss when it reads the EOF.
    }
  }
  if (head_ == queue_.size()) {
    queue_.clear();
    head_ = 0;
  }
}

std::optional<ProcessPool::Result> ProcessPool::Next() {
  for (;;) {
    Dispatch();
    std::vector<pollfd> fds;
    std::vector<Worker*> who;
    for (Worker& w : workers_) {
      if (w.task) {
        fds.push_back({w.from, POLLIN, 0});
        who.push_back(&w);
      }
    }
    if (fds.empty()) return std::nullopt;
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw Error(std::string("waiting for the workers failed: ") + std::strerror(errno));
    }
    for (size_t k = 0; k < fds.size(); ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = *who[k];
      char chunk[65536];
      const ssize_t n = ::read(w.from, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        // The worker died with a task in flight: report it lost and start a fresh worker.
        Result lost{*w.task, "", true};
        w.task.reset();
        int status = 0;
        if (w.to >= 0) ::close(w.to);
        ::close(w.from);
        w.to = w.from = -1;
        ::waitpid(w.pid, &status, 0);
        w.pid = -1;
        lost.result = WIFSIGNALED(status) ? "worker killed by signal " + std::to_string(WTERMSIG(status))
                                          : "worker exited with status " + std::to_string(WEXITSTATUS(status));
        Start(w);
        return lost;
      }
      w.buffer.append(chunk, static_cast<size_t>(n));
      const size_t nl = w.buffer.find('\n');
      if (nl == std::string::npos) continue;
      Result r{*w.task, w.buffer.substr(0, nl), false};
      w.buffer.erase(0, nl + 1);
      w.task.reset();
      return r;
    }
  }
}

}  // namespace geomatch
