// geomatch eval: the physics test (PROTOCOL "Evaluation protocol") over a file of grasps, in
// parallel worker processes, with progress, sharding and merging of shard reports.
//
// Workers are forked processes, not threads: ODE's constraint solver draws from one
// process-wide random generator, so threads would make results depend on scheduling; a
// process per worker keeps every grasp's result a function of the grasp alone.
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <thread>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/eval/grasp_eval.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake_test.h"

namespace geomatch::app {
namespace {

struct EvalArgs {
  std::string grasps, out, markdown, shard = "0/1";
  std::vector<std::string> merge;
  int jobs = 0;
};

struct Loaded {
  std::map<std::string, std::unique_ptr<HandModel>> hands;
  std::map<std::string, HandCollision> collision;
  std::map<std::string, HandCloud> cloud;
  std::map<std::string, SimObject> objects;
};

GraspOutcome Evaluate(const Loaded& l, const GraspSpec& g, int index) {
  const HandModel& hand = *l.hands.at(g.hand);
  const ShakeResult r = RunShakeTest(hand, l.collision.at(g.hand), l.cloud.at(g.hand), l.objects.at(g.object), g.q);
  GraspOutcome o;
  o.index = index;
  o.hand = g.hand;
  o.object = g.object;
  o.success = r.success;
  o.blew_up = r.blew_up;
  o.failure = r.failure;
  o.displacement = r.displacement;
  o.initial_penetration = r.initial_penetration;
  o.contacts = r.contacts_after_settle;
  o.seconds = r.seconds;
  o.q = g.q;
  return o;
}

std::string Clock(double seconds) {
  const int s = static_cast<int>(std::lround(seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%d:%02d", s / 60, s % 60);
  return text;
}

class Progress {
 public:
  explicit Progress(int total) : total_(total), tty_(isatty(2)), start_(std::chrono::steady_clock::now()) {}
  void Update(int done, int ok) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int percent = total_ ? 100 * done / total_ : 100;
    if (!tty_ && percent < next_percent_ && done < total_) return;
    next_percent_ = percent + 10;
    const double eta = done ? elapsed / done * (total_ - done) : 0;
    constexpr int kWidth = 30;
    const int bar = total_ ? kWidth * done / total_ : kWidth;
    std::fprintf(stderr, "%seval [%s%s] %d/%d grasps, %d held, %s elapsed, ETA %s%s", tty_ ? "\r" : "",
                 std::string(bar, '#').c_str(), std::string(kWidth - bar, '.').c_str(), done, total_, ok,
                 Clock(elapsed).c_str(), Clock(eta).c_str(), tty_ ? "" : "\n");
    if (tty_ && done == total_) std::fprintf(stderr, "\n");
  }

 private:
  int total_;
  bool tty_;
  int next_percent_ = 0;
  std::chrono::steady_clock::time_point start_;
};

// Runs `indices` over `jobs` forked workers; results come back as JSON lines on pipes.
std::vector<GraspOutcome> RunWorkers(const Loaded& loaded, const std::vector<GraspSpec>& grasps,
                                     const std::vector<int>& indices, int jobs) {
  jobs = std::max(1, std::min<int>(jobs, indices.size()));
  struct Worker {
    pid_t pid;
    int fd;
    std::string buffer;
    std::vector<int> todo;
    size_t received = 0;
  };
  std::vector<Worker> workers(jobs);
  for (size_t k = 0; k < indices.size(); ++k) workers[k % jobs].todo.push_back(indices[k]);
  std::fflush(stdout);
  std::fflush(stderr);
  for (Worker& w : workers) {
    int fds[2];
    if (::pipe(fds) != 0) throw Error("cannot create a pipe for the workers");
    w.pid = ::fork();
    if (w.pid < 0) throw Error("cannot start a worker process");
    if (w.pid == 0) {
      ::close(fds[0]);
      FILE* out = ::fdopen(fds[1], "w");
      for (int i : w.todo) {
        std::string line;
        try {
          line = ToJson(Evaluate(loaded, grasps[i], i)).dump();
        } catch (const std::exception& e) {
          GraspOutcome o;
          o.index = i;
          o.hand = grasps[i].hand;
          o.object = grasps[i].object;
          o.failure = std::string("evaluation error: ") + e.what();
          o.q = grasps[i].q;
          line = ToJson(o).dump();
        }
        std::fprintf(out, "%s\n", line.c_str());
        std::fflush(out);
      }
      std::fclose(out);
      ::_exit(0);
    }
    ::close(fds[1]);
    w.fd = fds[0];
  }
  std::vector<GraspOutcome> outcomes;
  Progress progress(static_cast<int>(indices.size()));
  int ok = 0;
  progress.Update(0, 0);
  int open = jobs;
  while (open > 0) {
    std::vector<pollfd> fds;
    std::vector<Worker*> who;
    for (Worker& w : workers) {
      if (w.fd >= 0) {
        fds.push_back({w.fd, POLLIN, 0});
        who.push_back(&w);
      }
    }
    ::poll(fds.data(), fds.size(), -1);
    for (size_t k = 0; k < fds.size(); ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = *who[k];
      char chunk[65536];
      const ssize_t n = ::read(w.fd, chunk, sizeof chunk);
      if (n <= 0) {
        ::close(w.fd);
        w.fd = -1;
        --open;
        continue;
      }
      w.buffer.append(chunk, n);
      for (size_t nl; (nl = w.buffer.find('\n')) != std::string::npos;) {
        outcomes.push_back(OutcomeFromJson(nlohmann::json::parse(w.buffer.substr(0, nl))));
        w.buffer.erase(0, nl + 1);
        ++w.received;
        ok += outcomes.back().success;
        progress.Update(static_cast<int>(outcomes.size()), ok);
      }
    }
  }
  for (Worker& w : workers) {
    int status = 0;
    ::waitpid(w.pid, &status, 0);
    // A worker that died (a crash inside the physics engine) fails its remaining grasps, loudly.
    for (size_t k = w.received; k < w.todo.size(); ++k) {
      GraspOutcome o;
      o.index = w.todo[k];
      o.hand = grasps[o.index].hand;
      o.object = grasps[o.index].object;
      o.blew_up = true;
      o.failure = "worker process died (status " + std::to_string(status) + ")";
      o.q = grasps[o.index].q;
      outcomes.push_back(o);
    }
  }
  std::sort(outcomes.begin(), outcomes.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  return outcomes;
}

std::pair<int, int> ParseShard(const std::string& text) {
  int i = -1, n = -1;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || n < 1 || i < 0 || i >= n) {
    throw Error("bad --shard '" + text + "' (want i/N with 0 <= i < N)");
  }
  return {i, n};
}

void WriteReports(const EvalArgs& a, const std::vector<GraspOutcome>& outcomes, const std::string& shard) {
  WriteJsonFileAtomically(a.out, ReportJson(outcomes, shard));
  std::filesystem::path md = a.markdown;
  if (md.empty()) md = std::filesystem::path(a.out).replace_extension(".md");
  WriteTextAtomically(md, ReportMarkdown(outcomes));
  std::cout << ReportMarkdown(outcomes) << "report -> " << a.out << ", " << md.string() << "\n";
}

void RunEval(const EvalArgs& a, const DataRoot& root) {
  if (!a.merge.empty()) {
    std::vector<GraspOutcome> all;
    std::map<int, std::string> seen;
    for (const std::string& file : a.merge) {
      for (GraspOutcome& o : ReadReportOutcomes(file)) {
        if (seen.count(o.index)) ThrowFileError(file, "grasp " + std::to_string(o.index) + " is also in " + seen[o.index]);
        seen[o.index] = file;
        all.push_back(std::move(o));
      }
    }
    std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.index < y.index; });
    WriteReports(a, all, "merged from " + std::to_string(a.merge.size()) + " reports");
    return;
  }
  if (a.grasps.empty()) throw Error("eval needs --grasps (or --merge reports...)");
  const auto [shard_i, shard_n] = ParseShard(a.shard);
  const std::vector<GraspSpec> grasps = ReadGrasps(a.grasps);
  Loaded loaded;
  std::vector<int> indices;
  for (size_t i = 0; i < grasps.size(); ++i) {
    const GraspSpec& g = grasps[i];
    if (static_cast<int>(i % shard_n) != shard_i) continue;
    indices.push_back(static_cast<int>(i));
    if (!loaded.hands.count(g.hand)) {
      auto hand = std::make_unique<HandModel>(LoadHand(g.hand, root));
      loaded.collision[g.hand] = MakeHandCollision(*hand);
      loaded.cloud[g.hand] = SampleHandCloud(*hand, RestPose(*hand), kHandCloudSize, kHandCloudSeed);
      loaded.hands[g.hand] = std::move(hand);
    }
    const HandModel& hand = *loaded.hands[g.hand];
    if (g.q.size() != PoseSize(hand)) {
      ThrowFileError(a.grasps, "grasp " + std::to_string(i) + " has " + std::to_string(g.q.size()) + " values, hand '" +
                                   g.hand + "' needs " + std::to_string(PoseSize(hand)));
    }
    if (!loaded.objects.count(g.object)) {
      loaded.objects.emplace(g.object, MakeSimObject(g.object, LoadMesh(ResolveObject(g.object, root))));
    }
  }
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::cerr << "eval: " << indices.size() << " of " << grasps.size() << " grasps (shard " << a.shard << ") on "
            << std::min<int>(jobs, indices.size()) << " worker(s)\n";
  const auto outcomes = RunWorkers(loaded, grasps, indices, jobs);
  WriteReports(a, outcomes, a.shard);
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  static EvalArgs a;
  auto* cmd = app.add_subcommand("eval", "physics shake test of many grasps: success, diversity, penetration");
  std::string* data = AddDataOption(cmd);
  auto* grasps = cmd->add_option("--grasps", a.grasps, "grasps JSON {\"grasps\": [{hand, object, q}, ...]}");
  cmd->add_option("-j,--jobs", a.jobs, "worker processes (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_option("--shard", a.shard, "evaluate grasps i, i+N, ... only (split a batch across machines)")
      ->capture_default_str();
  cmd->add_option("--merge", a.merge, "merge shard reports instead of evaluating")->excludes(grasps);
  cmd->add_option("--markdown", a.markdown, "Markdown table (default: --out with .md)");
  cmd->add_option("-o,--out", a.out, "report JSON")->required();
  cmd->callback([data] { RunEval(a, ResolveDataRoot(*data)); });
}

}  // namespace geomatch::app
