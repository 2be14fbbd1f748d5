#pragma once
// Work spread over forked worker processes, one task in flight per worker, tasks and results
// as single text lines over pipes. Processes rather than threads: ODE's constraint solver draws
// from one process-wide random generator, so threads would make physics results depend on
// scheduling; a process per worker keeps every result a function of its task alone. The
// workers inherit everything the parent loaded before the pool started (fork), so nothing is
// loaded twice. A worker that dies takes only its current task with it (reported as lost) and
// is replaced.
#include <functional>
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace geomatch {

class ProcessPool {
 public:
  // `work` runs in the workers: one task line in, one result line out (no newlines inside).
  ProcessPool(int jobs, std::function<std::string(const std::string&)> work);
  ~ProcessPool();  // stops and reaps the workers
  ProcessPool(const ProcessPool&) = delete;
  ProcessPool& operator=(const ProcessPool&) = delete;

  // Queues a task; it goes to the next idle worker.
  void Submit(std::string task);
  struct Result {
    std::string task, result;
    bool lost = false;   // the worker died running it (result holds the reason)
  };
  // Waits for the next finished task; nullopt when nothing is queued or running.
  std::optional<Result> Next();
  int jobs() const { return static_cast<int>(workers_.size()); }
  int Pending() const;  // queued + running

 private:
  struct Worker {
    pid_t pid = -1;
    int to = -1, from = -1;  // task pipe (write end), result pipe (read end)
    std::string buffer;
    std::optional<std::string> task;  // in flight
  };
  void Start(Worker& w);
  void Stop(Worker& w);
  void Dispatch();
  std::function<std::string(const std::string&)> work_;
  std::vector<Worker> workers_;
  std::vector<std::string> queue_;  // FIFO (front = index head_)
  size_t head_ = 0;
};

}  // namespace geomatch
