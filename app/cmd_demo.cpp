// geomatch demo: the main job, end to end. On the built-in default (the project's two hands and
// generated objects, no outside data, CPU only) it
//   1. writes the objects: a family of boxes, cylinders, spheres and a torus for training and
//      three shapes of other sizes held out from it;
//   2. synthesises a grasp data set for every hand on the training objects (geomatch synth);
//   3. trains the cpu preset on it (geomatch train);
//   4. predicts grasps on the held-out objects with IK (geomatch predict), and makes the two
//      baselines there (geomatch baseline --method random | approach);
//   5. runs the shake test on all of them (geomatch eval);
//   6. writes <out>/report.md and <out>/index.html: the success table (GeoMatch against both
//      baselines), per-object results, the loss curve, snapshots of every GeoMatch grasp and the
//      contact-likelihood heatmaps behind them.
// Every step is one of the project's own commands, run as a child process with its output in
// <out>/logs/; synthesis and training resume, so rerunning after an interruption loses nothing.
// `--real` runs the same job on the five GenDexGrasp hands and objects (GEOMATCH_DATA).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/eval/grasp_eval.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/geometry/primitives.h"

extern char** environ;

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string out = "geomatch-demo", hands, train_objects, test_objects, dataset, ranks = "0,10,20,30,50,75,100,150",
              new_hand;
  int per_object = 0, epochs = 0, jobs = 0, candidates = 1;
  bool real = false, quick = false, robustness = false, single = false, ablations = false;
};

struct Plan {
  std::vector<std::string> hands;
  std::vector<std::string> train, test;  // object names or mesh paths
  std::string dataset;                    // an existing data set to train on (else synthesised)
  int per_object = 0, epochs = 0;
  std::string ranks;  // of keypoint 0's vertex: one GeoMatch grasp each per hand and object
  int grasps = 0;     // per hand and object and method
};

// The paper's robustness inputs (Table 3): GeoMatch on edited clouds of the held-out objects.
struct Condition {
  std::string key, label;
  std::vector<std::string> predict_flags;
};
// Grasps per object of the new hand that its fine-tuning runs get, and their epochs.
std::vector<int> NewHandDataSizes(int per_object) {
  std::vector<int> sizes;
  for (int n : {2, 5, 10, 20}) {
    if (n <= per_object) sizes.push_back(n);
  }
  return sizes;
}
constexpr int kFineTuneEpochs = 15;

const std::vector<Condition>& RobustnessConditions() {
  static const std::vector<Condition> c = {{"noisy", "GeoMatch, noisy cloud", {"--noise", "0.001"}},
                                           {"partial", "GeoMatch, partial cloud", {"--partial"}},
                                           {"noisy-partial", "GeoMatch, noisy partial", {"--noise", "0.001", "--partial"}}};
  return c;
}

// A column beside the main three: GeoMatch with another model, or other predict flags, or both;
// or a baseline with other flags.
struct Variant {
  std::string key, label, group;     // grasps/eval file key ("geomatch-...", "random-..."), column, report section
  fs::path model;                    // checkpoint; empty: the hand's own single-hand model (model-<hand>/)
  std::vector<std::string> flags;    // extra predict (or baseline) flags
  std::string only_hand;             // if set, predicted for this hand only
  std::string baseline;              // if set, this baseline method instead of GeoMatch
};

// The built-in objects: generated primitives (metres), written once into <out>/objects.
void WriteBuiltinObjects(const fs::path& dir, bool quick, Plan* plan) {
  struct Shape {
    std::string name;
    TriMesh mesh;
    bool test;
  };
  std::vector<Shape> shapes = {
      {"box_4x4x8", MakeBox({0.04, 0.04, 0.08}), false},
      {"box_3x6x9", MakeBox({0.03, 0.06, 0.09}), false},
      {"cube_5", MakeBox({0.05, 0.05, 0.05}), false},
      {"cylinder_r25_l90", MakeCylinder(0.025, 0.09, 48), false},
      {"cylinder_r30_l60", MakeCylinder(0.03, 0.06, 48), false},
      {"sphere_r30", MakeSphere(0.03, 24, 48), false},
      {"sphere_r22", MakeSphere(0.022, 24, 48), false},
      {"torus_40_12", MakeTorus(0.04, 0.012, 48, 24), false},
      {"box_45x35x70", MakeBox({0.045, 0.035, 0.07}), true},
      {"cylinder_r20_l100", MakeCylinder(0.02, 0.10, 48), true},
      {"sphere_r26", MakeSphere(0.026, 24, 48), true},
  };
  fs::create_directories(dir);
  int train = 0, test = 0;
  for (const Shape& s : shapes) {
    if (quick && (s.test ? test >= 1 : train >= 2)) continue;
    const fs::path path = fs::absolute(dir / (s.name + ".obj"));
    if (!fs::exists(path)) WriteObj(path, s.mesh);
    (s.test ? plan->test : plan->train).push_back(path.string());
    ++(s.test ? test : train);
  }
}

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

class Runner {
 public:
  Runner(fs::path self, fs::path logs, int steps) : self_(std::move(self)), logs_(std::move(logs)), steps_(steps) {
    fs::create_directories(logs_);
  }
  // Runs `geomatch <args>`: stdout to logs/<NN>-<name>.log, stderr (progress bars, errors) to
  // ours. Throws on failure, naming the step and its log.
  void Run(const std::string& title, const std::string& name, const std::vector<std::string>& args) {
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
  // A step of the plan that runs no command of its own (or several untitled ones).
  void Title(const std::string& title) { std::cerr << "[" << ++done_ << "/" << steps_ << "] " << title << "\n"; }
  const std::map<std::string, double>& seconds() const { return seconds_; }

 private:
  fs::path self_, logs_;
  int steps_, done_ = 0, count_ = 0;
  std::map<std::string, double> seconds_;
};

// Writes `grasps` as a {"grasps": [...]} file: the predictions and baselines of one method.
void JoinGrasps(const std::vector<fs::path>& files, const fs::path& out) {
  nlohmann::json all = nlohmann::json::array();
  for (const fs::path& f : files) {
    const nlohmann::json j = ReadJsonFile(f);  // kept alive for the loop
    for (const auto& g : j.at("grasps")) all.push_back(g);
  }
  WriteJsonFileAtomically(out, {{"grasps", all}}, -1);
}

struct MethodResult {
  std::string label;
  std::string group;  // "" for Table 1 (GeoMatch and the baselines), else the experiment's section
  std::map<std::string, HandSummary> per_hand;
  int grasps = 0, successes = 0;
};

MethodResult Summary(const std::string& label, const fs::path& report) {
  MethodResult m;
  m.label = label;
  const auto outcomes = ReadReportOutcomes(report);
  m.per_hand = Summarise(outcomes);
  for (const auto& o : outcomes) {
    ++m.grasps;
    m.successes += o.success;
  }
  return m;
}

std::string Percent(int a, int b) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << (b ? 100.0 * a / b : 0.0) << "% (" << a << "/" << b << ")";
  return s.str();
}

struct Snapshot {
  std::string hand, object, grasp_png, heatmap_png;
  int rank = 0;
};

void WriteReport(const fs::path& out, const Plan& plan, const std::vector<MethodResult>& methods,
                 const std::vector<Snapshot>& snaps, const std::map<std::string, double>& seconds, double total) {
  std::ostringstream md, html;
  md << "# GeoMatch main job\n\n"
     << "Hands: " << plan.hands.size() << "; ";
  if (plan.dataset.empty()) {
    md << "training objects: " << plan.train.size() << " (" << plan.per_object << " synthesised grasps each per hand)";
  } else {
    md << "trained on the existing data set " << plan.dataset;
  }
  md << "; held-out objects: ";
  for (size_t i = 0; i < plan.test.size(); ++i) md << (i ? ", " : "") << ObjectKey(plan.test[i]);
  md << ". " << plan.grasps << " grasps per hand, object and method (GeoMatch: keypoint 0 at ranks " << plan.ranks
     << " of P_F). Success = the object held through the six pushes of the shake test (PROTOCOL.md).\n\n";
  // One table per experiment: Table 1 (GeoMatch and the baselines), then each experiment's
  // columns beside plain GeoMatch, in Markdown and HTML.
  std::vector<std::string> groups = {""};
  for (const auto& m : methods) {
    if (std::find(groups.begin(), groups.end(), m.group) == groups.end()) groups.push_back(m.group);
  }
  std::ostringstream tables_html;
  for (const std::string& group : groups) {
    std::vector<const MethodResult*> columns;
    for (const auto& m : methods) {
      if (m.group == group || (&m == &methods[0] && !group.empty())) columns.push_back(&m);
    }
    const std::string title = group.empty() ? "Success on held-out objects" : group;
    md << "## " << title << "\n\n| hand |";
    tables_html << "<h2>" << title << "</h2><table><tr><th>hand</th>";
    for (const auto* m : columns) {
      md << " " << m->label << " |";
      tables_html << "<th>" << m->label << "</th>";
    }
    md << "\n|---|";
    for (size_t i = 0; i < columns.size(); ++i) md << "---|";
    md << "\n";
    tables_html << "</tr>";
    for (const std::string& h : plan.hands) {
      md << "| " << h << " |";
      tables_html << "<tr><td>" << h << "</td>";
      for (const auto* m : columns) {
        const auto it = m->per_hand.find(h);
        const std::string cell = it == m->per_hand.end() ? "-" : Percent(it->second.successes, it->second.grasps);
        md << " " << cell << " |";
        tables_html << "<td>" << cell << "</td>";
      }
      md << "\n";
      tables_html << "</tr>";
    }
    md << "| **all** |";
    tables_html << "<tr><th>all</th>";
    for (const auto* m : columns) {
      md << " **" << Percent(m->successes, m->grasps) << "** |";
      tables_html << "<th>" << Percent(m->successes, m->grasps) << "</th>";
    }
    md << "\n\n";
    tables_html << "</tr></table>";
  }
  md << "## Per object (GeoMatch)\n\n| hand | object | held |\n|---|---|---|\n";
  for (const auto& [hand, s] : methods[0].per_hand) {
    for (const auto& [object, c] : s.per_object) md << "| " << hand << " | " << ObjectKey(object) << " | " << c.first << "/" << c.second << " |\n";
  }
  md << "\n## Training\n\n![loss curve](model/loss.png)\n\n## GeoMatch grasps\n\n"
     << "Each row: the grasp from keypoint 0's top-ranked vertex (hand, object and the six "
        "keypoints), and the contact likelihood P_F of keypoint 0 on the object cloud.\n\n";
  for (const Snapshot& s : snaps) {
    md << "### " << s.hand << " on " << s.object << "\n\n![grasp](" << s.grasp_png << ") ![P_F keypoint 0](" << s.heatmap_png
       << ")\n\n";
  }
  md << "## Time\n\n| step (all of its kind) | seconds |\n|---|---|\n";
  for (const auto& [step, t] : seconds) md << "| " << step << " | " << std::lround(t) << " |\n";
  md << "| total | " << std::lround(total) << " |\n";
  WriteTextAtomically(out / "report.md", md.str());

  html << "<!doctype html><html><head><meta charset='utf-8'><title>GeoMatch main job</title><style>"
       << "body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse}"
       << "td,th{border:1px solid #ccc;padding:4px 10px}img{max-width:49%}</style></head><body>"
       << "<h1>GeoMatch main job</h1>" << tables_html.str();
  html << "<h2>Training</h2><img src='model/loss.png'><h2>GeoMatch grasps</h2>";
  for (const Snapshot& s : snaps) {
    html << "<h3>" << s.hand << " on " << s.object << "</h3><img src='" << s.grasp_png << "'><img src='" << s.heatmap_png
         << "'>";
  }
  html << "<p>Full tables: <a href='report.md'>report.md</a>; logs in <code>logs/</code>.</p></body></html>\n";
  WriteTextAtomically(out / "index.html", html.str());
}

void RunDemo(const DemoArgs& a, const std::string& data_flag) {
  const auto t0 = std::chrono::steady_clock::now();
  const DataRoot root = ResolveDataRoot(data_flag);
  if (a.real && !root) throw Error("--real needs the GenDexGrasp data (--data or GEOMATCH_DATA)");
  const fs::path out = fs::absolute(a.out);
  Plan plan;
  plan.hands = SplitList(a.hands);
  plan.dataset = a.dataset;
  if (plan.hands.empty()) {
    plan.hands = a.real ? std::vector<std::string>{"ezgripper", "barrett", "robotiq_3finger", "allegro", "shadowhand"}
                        : std::vector<std::string>{"gripper2", "gripper3"};
  }
  if (!a.train_objects.empty() || !a.test_objects.empty()) {
    plan.train = SplitList(a.train_objects);
    plan.test = SplitList(a.test_objects);
    if (plan.test.empty()) throw Error("--test-objects is needed with --train-objects");
    if (plan.train.empty() && a.dataset.empty()) throw Error("--train-objects (or --dataset) is needed with --test-objects");
  } else if (a.real) {
    const nlohmann::json split = ReadJsonFile(*root / "split_train_validate_objects.json");
    const auto train = split.at("train").get<std::vector<std::string>>();
    const auto test = split.at("validate").get<std::vector<std::string>>();
    plan.train.assign(train.begin(), train.begin() + std::min<size_t>(train.size(), a.quick ? 2 : 10));
    plan.test.assign(test.begin(), test.begin() + std::min<size_t>(test.size(), a.quick ? 1 : 4));
  }
  for (const std::string& h : plan.hands) LoadHand(h, root);  // unknown hands fail before any work
  fs::create_directories(out);
  if (plan.train.empty() && plan.test.empty()) WriteBuiltinObjects(out / "objects", a.quick, &plan);
  plan.per_object = a.per_object > 0 ? a.per_object : (a.quick ? 2 : 40);
  plan.epochs = a.epochs > 0 ? a.epochs : (a.quick ? 1 : 30);
  if (!a.new_hand.empty() &&
      (std::find(plan.hands.begin(), plan.hands.end(), a.new_hand) == plan.hands.end() || plan.hands.size() < 2)) {
    throw Error("--new-hand '" + a.new_hand + "' must be one of the (at least two) hands of the run");
  }
  plan.ranks = a.quick ? "0,20" : a.ranks;
  plan.grasps = static_cast<int>(SplitList(plan.ranks).size());
  if (plan.grasps == 0) throw Error("--ranks needs at least one rank");
  for (const std::string& o : plan.test) ResolveObject(o, root);
  for (const std::string& o : plan.train) ResolveObject(o, root);

  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("demo: cannot find its own executable (/proc/self/exe)");
  const int synth_steps = a.dataset.empty() ? static_cast<int>(plan.hands.size()) : 0;
  // The experiments' GeoMatch columns (Tables 2 and 3, the new hand), each trained model's folder.
  const bool single = a.single && plan.hands.size() > 1;
  const fs::path main_model = out / "model" / "best.pt";
  std::vector<Variant> variants;
  if (single) {
    variants.push_back(
        {"geomatch-single", "GeoMatch, trained on the hand alone", "Single- vs multi-embodiment (Table 2)", {}, {}, "", ""});
  }
  for (const Condition& c : a.robustness ? RobustnessConditions() : std::vector<Condition>{}) {
    variants.push_back({"geomatch-" + c.key, c.label, "Robustness to the input cloud (Table 3)", main_model,
                        c.predict_flags, "", ""});
  }
  if (a.ablations) {
    const std::string group = "Ablations of decoding and IK";
    variants.push_back({"geomatch-reach", "GeoMatch, AR contacts within the hand's keypoint reach", group,
                        main_model, {"--reach"}, "", ""});
    variants.push_back({"geomatch-weight1", "GeoMatch, unflagged keypoints weighted 1 in IK", group,
                        main_model, {"--unflagged-weight", "1"}, "", ""});
  }
  if (a.candidates > 1) {
    const std::string n = std::to_string(a.candidates);
    const std::string group = "Best of " + n + " tries by touch (predict/baseline --candidates " + n + ")";
    variants.push_back({"geomatch-best" + n, "GeoMatch, best of " + n + " AR chains", group, main_model,
                        {"--candidates", n}, "", ""});
    variants.push_back({"random-best" + n, "random contacts + IK, best of " + n, group, {}, {"--candidates", n}, "", "random"});
    variants.push_back(
        {"approach-best" + n, "approach and close, best of " + n, group, {}, {"--candidates", n}, "", "approach"});
  }
  const fs::path new_hand_base = out / ("model-without-" + a.new_hand);
  const std::vector<int> new_hand_sizes = a.new_hand.empty() ? std::vector<int>{} : NewHandDataSizes(plan.per_object);
  auto tuned_model = [&](int n) { return out / ("model-" + a.new_hand + "-n" + std::to_string(n)); };
  if (!a.new_hand.empty()) {
    const std::string group = "New hand " + a.new_hand + ": a model of the other hands, then fine-tuned on a few of its grasps";
    variants.push_back({"geomatch-new-0", "without it (zero-shot)", group, new_hand_base / "best.pt", {"--unseen-hand"},
                        a.new_hand, ""});
    for (int n : new_hand_sizes) {
      variants.push_back({"geomatch-new-" + std::to_string(n), "fine-tuned on " + std::to_string(n) + " per object", group,
                          tuned_model(n) / "best.pt", {}, a.new_hand, ""});
    }
  }
  const int trainings = 1 + (single ? static_cast<int>(plan.hands.size()) : 0) +
                        (a.new_hand.empty() ? 0 : 1 + static_cast<int>(new_hand_sizes.size()));
  Runner run(self, out / "logs",
             synth_steps + trainings + static_cast<int>(plan.hands.size()) + 3 + static_cast<int>(variants.size()) + 1);
  std::vector<std::string> data;
  if (root) data = {"--data", root->string()};
  auto with_data = [&](std::vector<std::string> args) {
    args.insert(args.end(), data.begin(), data.end());
    return args;
  };
  const std::string jobs = std::to_string(a.jobs > 0 ? a.jobs : DefaultJobs());

  // 2. Data set.
  const fs::path dataset = a.dataset.empty() ? out / "dataset" : fs::path(a.dataset);
  if (a.dataset.empty()) {
    std::string list;
    for (const std::string& o : plan.train) list += (list.empty() ? "" : ",") + o;
    for (const std::string& h : plan.hands) {
      run.Run("synthesise " + std::to_string(plan.per_object) + " grasps per object for " + h + " on " +
                  std::to_string(plan.train.size()) + " objects",
              "synth-" + h,
              with_data({"synth", "--hand", h, "--objects", list, "--per-object", std::to_string(plan.per_object), "-j",
                         jobs, "-o", dataset.string()}));
    }
  }
  // 3. Model.
  std::string hands;
  for (const std::string& h : plan.hands) hands += (hands.empty() ? "" : ",") + h;
  run.Run("train the cpu preset for " + std::to_string(plan.epochs) + " epochs", "train",
          with_data({"train", "--dataset", dataset.string(), "--preset", "cpu", "--hands", hands, "--epochs",
                     std::to_string(plan.epochs), "-o", (out / "model").string()}));
  // Table 2: the same training on each hand's grasps alone (model-<hand>/).
  if (single) {
    for (const std::string& h : plan.hands) {
      run.Run("train the cpu preset on " + h + " alone (single-embodiment model)", "train-" + h,
              with_data({"train", "--dataset", dataset.string(), "--preset", "cpu", "--hands", h, "--epochs",
                         std::to_string(plan.epochs), "-o", (out / ("model-" + h)).string()}));
    }
  }
  // The new-hand story: a model of the other hands, then fine-tuned on a few grasps per object of
  // the new one (its keypoints annotated, its data small): model-without-<H>/, model-<H>-n<N>/.
  if (!a.new_hand.empty()) {
    std::string others;
    for (const std::string& h : plan.hands) {
      if (h != a.new_hand) others += (others.empty() ? "" : ",") + h;
    }
    run.Run("train the cpu preset without " + a.new_hand + " (" + others + ")", "train-without-" + a.new_hand,
            with_data({"train", "--dataset", dataset.string(), "--preset", "cpu", "--hands", others, "--epochs",
                       std::to_string(plan.epochs), "-o", new_hand_base.string()}));
    for (int n : new_hand_sizes) {
      run.Run("fine-tune on " + std::to_string(n) + " grasps per object of " + a.new_hand, "finetune-" + std::to_string(n),
              with_data({"train", "--dataset", dataset.string(), "--preset", "cpu", "--hands", a.new_hand, "--per-object",
                         std::to_string(n), "--init", (new_hand_base / "last.pt").string(), "--epochs",
                         std::to_string(kFineTuneEpochs), "-o", tuned_model(n).string()}));
    }
  }
  // 4. Grasps on the held-out objects: GeoMatch and both baselines, plan.grasps per hand and object.
  std::map<std::string, std::vector<fs::path>> files;  // method -> grasps files
  std::vector<Snapshot> snaps;
  fs::create_directories(out / "grasps");
  fs::create_directories(out / "snapshots");
  for (const std::string& h : plan.hands) {
    run.Title(h + ": predict, baselines and snapshots on " + std::to_string(plan.test.size()) + " held-out object(s)");
    for (const std::string& o : plan.test) {
      const std::string stem = h + "-" + ObjectKey(o);
      const fs::path pred = out / "grasps" / (stem + ".geomatch.json"), maps = out / "grasps" / (stem + ".maps.json");
      auto predict = [&](const fs::path& model, const std::vector<std::string>& extra, const fs::path& grasps) {
        std::vector<std::string> args = {"predict", "--model", model.string(), "--hand", h, "--object", o, "--topk", plan.ranks};
        args.insert(args.end(), extra.begin(), extra.end());
        args.insert(args.end(), {"-o", grasps.string()});
        return with_data(args);
      };
      run.Run("", "predict-" + stem, predict(main_model, {"--maps", maps.string()}, pred));
      files["geomatch"].push_back(pred);
      for (const Variant& v : variants) {
        if (!v.only_hand.empty() && v.only_hand != h) continue;
        const fs::path grasps = out / "grasps" / (stem + "." + v.key + ".json");
        if (!v.baseline.empty()) {
          std::vector<std::string> args = {"baseline", "--method", v.baseline, "--hand", h, "--object", o, "--count",
                                           std::to_string(plan.grasps), "-o", grasps.string()};
          args.insert(args.end(), v.flags.begin(), v.flags.end());
          run.Run("", v.key + "-" + stem, with_data(args));
          files[v.key].push_back(grasps);
          continue;
        }
        const fs::path model = v.model.empty() ? out / ("model-" + h) / "best.pt" : v.model;
        run.Run("", "predict-" + v.key.substr(std::string("geomatch-").size()) + "-" + stem, predict(model, v.flags, grasps));
        files[v.key].push_back(grasps);
      }
      for (const char* method : {"random", "approach"}) {
        const fs::path b = out / "grasps" / (stem + "." + method + ".json");
        run.Run("", std::string(method) + "-" + stem,
                with_data({"baseline", "--method", method, "--hand", h, "--object", o, "--count",
                           std::to_string(plan.grasps), "-o", b.string()}));
        files[method].push_back(b);
      }
      // Snapshots: the rank-0 grasp and keypoint 0's likelihood map.
      const nlohmann::json p = ReadJsonFile(pred);
      const fs::path pose = out / "grasps" / (stem + ".rank0.pose.json");
      WriteJsonFileAtomically(pose, {{"hand", h}, {"q", p.at("grasps").at(0).at("q")}});
      const nlohmann::json m = ReadJsonFile(maps);
      PointCloud cloud;
      const auto& pts = m.at("points");
      cloud.points.resize(static_cast<Eigen::Index>(pts.size()), 3);
      for (size_t v = 0; v < pts.size(); ++v) {
        for (int c = 0; c < 3; ++c) cloud.points(static_cast<Eigen::Index>(v), c) = pts[v][c].get<double>();
      }
      const fs::path ply = out / "grasps" / (stem + ".cloud.ply"), values = out / "grasps" / (stem + ".pf0.txt");
      WritePointCloud(ply, cloud);
      std::ostringstream text;
      for (const auto& x : m.at("likelihood").at(0)) text << x.get<double>() << "\n";
      WriteTextAtomically(values, text.str());
      Snapshot s{h, ObjectKey(o), "snapshots/" + stem + ".grasp.png", "snapshots/" + stem + ".pf0.png", 0};
      std::vector<std::string> render = {"render", "--hand", h, "--object", o, "--q", pose.string(), "--view",
                                         "iso,front", "--size", "800x400", "-o", (out / s.grasp_png).string()};
      if (const auto keypoints = DefaultKeypointFile(LoadHand(h, root))) {
        render.insert(render.end(), {"--keypoints", keypoints->string()});
      }
      run.Run("", "render-" + stem, with_data(render));
      run.Run("", "heatmap-" + stem,
              with_data({"render", "--object", o, "--cloud", ply.string(), "--scalar", values.string(), "--scalar-title",
                         "P_F keypoint 0", "--view", "iso,top", "--size", "800x400", "-o",
                         (out / s.heatmap_png).string()}));
      snaps.push_back(s);
    }
  }
  // 5. Shake tests.
  std::vector<MethodResult> methods;
  struct Column {
    std::string method, label, group;
  };
  std::vector<Column> labels = {
      {"geomatch", "GeoMatch", ""}, {"random", "random contacts + IK", ""}, {"approach", "approach and close", ""}};
  for (const Variant& v : variants) labels.push_back({v.key, v.label, v.group});
  for (const auto& [method, label, group] : labels) {
    const fs::path joined = out / ("grasps-" + method + ".json"), report = out / ("eval-" + method + ".json");
    JoinGrasps(files[method], joined);
    run.Run("shake test: " + label, "eval-" + method,
            with_data({"eval", "--grasps", joined.string(), "-j", jobs, "-o", report.string()}));
    methods.push_back(Summary(label, report));
    methods.back().group = group;
  }
  // 6. Report.
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WriteReport(out, plan, methods, snaps, run.seconds(), total);
  run.Title("report");
  std::cout << "\nsuccess on " << plan.test.size() << " held-out object(s), " << plan.grasps
            << " grasps per hand and object:\n";
  size_t width = 0;
  for (const MethodResult& m : methods) width = std::max(width, m.label.size());
  for (const MethodResult& m : methods) {
    std::cout << "  " << std::left << std::setw(static_cast<int>(width + 2)) << m.label << Percent(m.successes, m.grasps)
              << "\n";
  }
  std::cout << "report: " << (out / "index.html").string() << " and report.md (" << std::lround(total) << " s)\n";
}

}  // namespace

void AddDemoCommand(CLI::App& app) {
  static DemoArgs a;
  auto* cmd = app.add_subcommand(
      "demo", "Main job: synthesise, train, predict on held-out objects, shake-test against baselines, report");
  cmd->add_option("-o,--out", a.out, "report folder (resumes what is there)")->capture_default_str();
  cmd->add_option("--hands", a.hands, "hands (a,b); default: the built-in gripper2,gripper3, or the five with --real");
  cmd->add_option("--train-objects", a.train_objects, "training objects (a,b; names or meshes)");
  cmd->add_option("--test-objects", a.test_objects, "held-out objects (a,b)");
  cmd->add_option("--dataset", a.dataset, "train on this existing data set instead of synthesising one");
  cmd->add_option("--per-object", a.per_object, "synthesised grasps per hand and object (default 40; quick 2)");
  cmd->add_option("--epochs", a.epochs, "training epochs (default 30; quick 1)");
  cmd->add_option("--ranks", a.ranks, "keypoint-0 ranks of the GeoMatch grasps (one each; baselines make as many)")
      ->capture_default_str();
  cmd->add_option("--new-hand", a.new_hand,
                  "leave this hand out of a second model, then fine-tune that on 2, 5, 10, 20 of its grasps per object");
  cmd->add_flag("--single", a.single,
                "also train one model per hand on its grasps alone and compare it (single- vs multi-embodiment, Table 2)");
  cmd->add_flag("--robustness", a.robustness,
                "also predict from noisy (1 mm), partial (table-top cut) and noisy partial clouds (Table 3)");
  cmd->add_flag("--ablations", a.ablations,
                "also predict with AR contacts kept within the hand's keypoint reach (predict --reach) and with "
                "every keypoint weighted 1 in IK (--unflagged-weight 1), and report them beside");
  cmd->add_option("--candidates", a.candidates,
                  "also report every method with each grasp the best-touching of N tries (N AR chains for GeoMatch, "
                  "N draws for the baselines)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("-j,--jobs", a.jobs, "worker processes for synthesis and the shake tests (default: all cores)");
  cmd->add_flag("--real", a.real, "the five GenDexGrasp hands on its objects (needs --data or GEOMATCH_DATA)");
  cmd->add_flag("--quick", a.quick, "a minimal run (2 objects, 2 grasps, 1 epoch) that checks the pipeline");
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] { RunDemo(a, *data); });
}

}  // namespace geomatch::app
