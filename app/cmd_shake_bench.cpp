// geomatch shake-bench: the physics test's speed and its step's accuracy on a sample of grasps.
// Each grasp runs three times, one after another in this process: this build's test, a candidate
// (the test with the solver settings given on the command line) and a reference with an N times
// finer step. The table gives per hand the median wall time of the first two and how many
// verdicts each flips against the reference. Timings are comparable within one run only.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/progress.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/data/grasp_dataset.h"
#include "core/eval/shake_batch.h"

namespace geomatch::app {
namespace {

struct BenchArgs {
  std::string grasps, protocol = "gendexgrasp", engine = "ode", out, reference;
  int per_hand = 12, fine = 8;
  int contacts_per_sphere = 0, contacts_per_body = -1, iterations = 0, substeps = 0;  // 0: as the test
  std::vector<std::string> set;  // candidate: key=value of any physics number
};

struct Run {
  bool held = false;
  double seconds = 0;
};

struct Row {  // one grasp
  int index = 0;
  std::string hand, object;
  Run test, candidate, reference;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Run RunOne(const GraspAssets& assets, const GraspEntry& g, const SimOptions& options) {
  const ShakeResult r = RunShakeTest(assets.sim.at(g.hand), assets.objects.at(g.object), g.q, options);
  return {r.success, r.seconds};
}

// The first `per_hand` grasps of each hand, in file order, each pose once.
std::vector<int> Sample(const std::vector<GraspEntry>& grasps, int per_hand) {
  std::map<std::string, int> taken;
  std::vector<int> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < grasps.size(); ++i) {
    const GraspEntry& g = grasps[i];
    if (taken[g.hand] >= per_hand || !seen.insert(PoseKey(g)).second) continue;
    ++taken[g.hand];
    out.push_back(static_cast<int>(i));
  }
  return out;
}

std::string Table(const std::vector<Row>& rows, const std::vector<std::string>& hands, double duration, int fine) {
  std::ostringstream md;
  char line[512];
  md << "| hand | grasps | test: median s | x real time | candidate: median s | x real time | speed-up (median) | "
        "flips vs " << fine << "x finer: test | candidate | held: test / candidate / finer |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> groups = hands;
  groups.push_back("all");
  for (const std::string& hand : groups) {
    std::vector<double> t, c, ratio;
    int flips_t = 0, flips_c = 0, held_t = 0, held_c = 0, held_r = 0, n = 0;
    for (const Row& r : rows) {
      if (hand != "all" && r.hand != hand) continue;
      ++n;
      t.push_back(r.test.seconds);
      c.push_back(r.candidate.seconds);
      ratio.push_back(r.test.seconds / std::max(1e-9, r.candidate.seconds));
      flips_t += r.test.held != r.reference.held;
      flips_c += r.candidate.held != r.reference.held;
      held_t += r.test.held;
      held_c += r.candidate.held;
      held_r += r.reference.held;
    }
    std::snprintf(line, sizeof line, "| %s | %d | %.3f | %.1f | %.3f | %.1f | %.2f | %d | %d | %d / %d / %d |\n",
                  hand.c_str(), n, Median(t), duration / std::max(1e-9, Median(t)), Median(c),
                  duration / std::max(1e-9, Median(c)), Median(ratio), flips_t, flips_c, held_t, held_c, held_r);
    md << line;
  }
  return md.str();
}

// "4 contacts per sphere, all per body, 40 iterations, 4 substeps"
std::string Describe(const SimOptions& o) {
  if (o.engine == Engine::kMujoco) {
    char text[96];
    std::snprintf(text, sizeof text, "MuJoCo, %.3g ms steps, %d iterations", 1000 * o.mujoco.timestep, o.mujoco.iterations);
    return text;
  }
  return std::to_string(o.contacts_per_sphere) + " contacts per sphere, " +
         (o.contacts_per_body > 0 ? std::to_string(o.contacts_per_body) : std::string("all")) + " per body, " +
         std::to_string(o.solver_iterations) + " iterations, " + std::to_string(o.substeps) + " substeps";
}

void RunBench(const BenchArgs& a, const DataRoot& root) {
  if (!a.out.empty()) PrepareOutput(a.out);
  const std::vector<GraspEntry> grasps = ReadGrasps(a.grasps);
  const std::vector<int> sample = Sample(grasps, a.per_hand);
  GraspAssets assets;
  std::vector<std::string> hands;
  for (int i : sample) {
    if (!assets.hands.count(grasps[i].hand)) hands.push_back(grasps[i].hand);
    LoadGraspAssets(grasps[i], i, a.grasps, true, root, ParseEngine(a.engine), &assets);
  }
  const std::string grasps_hash = HashText(ReadFileText(a.grasps));
  const SimOptions test = ProtocolOptions(ParseProtocol(a.protocol), ParseEngine(a.engine));
  const bool ode_candidate = a.contacts_per_sphere > 0 || a.contacts_per_body >= 0 || a.iterations > 0 || a.substeps > 0;
  if (ode_candidate && test.engine != Engine::kOde) {
    throw Error("--contacts-per-sphere, --contacts-per-body, --iterations and --substeps are ODE's: use them with --engine ode, "
                "or --set for MuJoCo's");
  }
  SimOptions candidate = test;
  for (const std::string& kv : a.set) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw Error("--set needs key=value, got '" + kv + "'");
    SetOption(candidate, kv.substr(0, eq), kv.substr(eq + 1));
  }
  const SimOptions reference = Finer(test, a.fine);
  std::string candidate_text = Describe(candidate);
  for (size_t k = 0; k < a.set.size(); ++k) candidate_text += (k ? ", " : "; ") + a.set[k];
  if (a.contacts_per_sphere > 0) candidate.contacts_per_sphere = a.contacts_per_sphere;
  if (a.contacts_per_body >= 0) candidate.contacts_per_body = a.contacts_per_body;
  if (a.iterations > 0) candidate.solver_iterations = a.iterations;
  if (a.substeps > 0) candidate.substeps = a.substeps;
  // An earlier run's reference verdicts, when they are of the same grasps, protocol and step.
  std::map<int, Run> earlier;
  if (!a.reference.empty()) {
    const nlohmann::json old = ReadJsonFile(a.reference);
    if (old.value("protocol", "") != a.protocol || old.value("engine", "ode") != a.engine ||
        old.value("reference_fine", old.value("reference_substeps", 0) / test.substeps) != a.fine ||
        old.value("shake_test_revision", 0) != kShakeTestRevision || old.value("grasps_file", "") != grasps_hash) {
      ThrowFileError(a.reference, "is not a shake-bench run of these grasps with this protocol, reference step and revision");
    }
    for (const nlohmann::json& g : old.at("grasps")) {
      earlier[g.at("index").get<int>()] = {g.at("reference").at("held").get<bool>(), g.at("reference").at("seconds").get<double>()};
    }
  }
  std::cerr << "shake-bench: " << sample.size() << " grasps of " << hands.size() << " hands, " << a.protocol
            << " protocol; candidate: " << candidate_text << "; reference: " << Describe(reference) << "\n";
  const auto reference_of = [&](const GraspEntry& g, int i) {
    const auto it = earlier.find(i);
    return it != earlier.end() ? it->second : RunOne(assets, g, reference);
  };
  std::vector<Row> rows;
  Progress progress("shake-bench", static_cast<int>(sample.size()), "grasps");
  progress.Update(0);
  nlohmann::json per_grasp = nlohmann::json::array();
  for (int i : sample) {
    const GraspEntry& g = grasps[i];
    Row r{i, g.hand, g.object, RunOne(assets, g, test), RunOne(assets, g, candidate), reference_of(g, i)};
    per_grasp.push_back({{"index", i}, {"hand", g.hand}, {"object", g.object},
                         {"test", {{"held", r.test.held}, {"seconds", r.test.seconds}}},
                         {"candidate", {{"held", r.candidate.held}, {"seconds", r.candidate.seconds}}},
                         {"reference", {{"held", r.reference.held}, {"seconds", r.reference.seconds}}}});
    rows.push_back(std::move(r));
    progress.Update(static_cast<int>(rows.size()));
  }
  const std::string table = Table(rows, hands, ProtocolDuration(test), a.fine);
  std::cout << "Shake test (revision " << kShakeTestRevision << ", " << a.protocol << " protocol, "
            << ProtocolDuration(test) << " s simulated: " << Describe(test) << ") against a candidate ("
            << candidate_text
            << ") and a " << a.fine << "x finer step, one after another in one process:\n\n"
            << table;
  if (!a.out.empty()) {
    WriteJsonFileAtomically(a.out, {{"protocol", a.protocol}, {"engine", a.engine},
                                    {"shake_test_revision", kShakeTestRevision}, {"reference_fine", a.fine},
                                    {"candidate", {{"contacts_per_sphere", candidate.contacts_per_sphere},
                                                   {"contacts_per_body", candidate.contacts_per_body},
                                                   {"solver_iterations", candidate.solver_iterations},
                                                   {"substeps", candidate.substeps}}},
                                    {"reference_substeps", reference.substeps}, {"grasps_file", grasps_hash},
                                    {"grasps", per_grasp}});
  }
}

}  // namespace

void AddShakeBenchCommand(CLI::App& app) {
  static BenchArgs a;
  auto* cmd = app.add_subcommand(
      "shake-bench", "time the physics test on a sample of grasps, and count the verdicts its step flips against a finer one");
  std::string* data = AddDataOption(cmd);
  cmd->add_option("--grasps", a.grasps, "grasps JSON (predict, baseline or grasps output)")->required();
  cmd->add_option("--per-hand", a.per_hand, "the first N distinct grasps of each hand")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  AddProtocolOption(cmd, &a.protocol, "physics test: gendexgrasp (the default) or gravity");
  AddEngineOption(cmd, &a.engine);
  cmd->add_option("--fine", a.fine, "the reference's step is this many times finer")
      ->capture_default_str()->check(CLI::Range(2, 64));
  cmd->add_option("--contacts-per-sphere", a.contacts_per_sphere, "candidate: deepest contacts kept per hand sphere (1-4)")
      ->check(CLI::Range(1, 4));
  cmd->add_option("--contacts-per-body", a.contacts_per_body, "candidate: at most this many contacts per hand body (0: all)")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--iterations", a.iterations, "candidate: QuickStep iterations")->check(CLI::Range(1, 1000));
  cmd->add_option("--substeps", a.substeps, "candidate: ODE steps per protocol step")->check(CLI::Range(1, 256));
  cmd->add_option("--set", a.set,
                  "candidate: key=value of any number of the test (e.g. mujoco.impratio=10, friction=3; "
                  "docs/PROTOCOL.md lists them)");
  cmd->add_option("-o,--out", a.out, "per-grasp verdicts and times as JSON");
  cmd->add_option("--reference", a.reference, "take the reference verdicts from an earlier run's -o file (same grasps)");
  cmd->callback([data] { RunBench(a, ResolveDataRoot(*data)); });
}

}  // namespace geomatch::app
