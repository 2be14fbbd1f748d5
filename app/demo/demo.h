#pragma once
// The main job's parts (geomatch demo, app/demo/): its plan, the variant columns of the paper's
// other experiments, the child-process runner, and the report. cmd_demo.cpp runs the stages.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "app/demo/demo_tries.h"
#include "core/data/catalog.h"
#include "core/eval/grasp_eval.h"

namespace geomatch::app {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string out = "geomatch-demo", hands, train_objects, test_objects, dataset, ranks = "0,10,20,30,50,75,100,150",
              new_hand;
  std::string tries, protocols = "gendexgrasp,gravity";  // the comparison at equal effort (demo_tries.h)
  std::string first_chain = "argmax";  // of GeoMatch's tries there (predict --first-chain)
  std::string engine = "ode";          // of every physics test (eval, synth --engine)
  int per_object = 0, epochs = 0, jobs = 0, candidates = 1, seeds = 3;
  int ceiling = 0;  // with --tries: held grasps per hand and held-out object whose own contacts set the ceiling
  int train_per_object = 0;  // train on the first N kept grasps per hand and object only (0: all)
  double keypoint_radius = 0;  // synth --keypoint-radius (m): training grasps whose keypoints touch
  double spread = 0;           // of GeoMatch's tries in the comparison (predict --spread)
  bool real = false, quick = false, robustness = false, single = false, ablations = false;
};

struct Plan {
  std::vector<std::string> hands;
  std::vector<std::string> train, test;  // object names or mesh paths
  std::string dataset;                    // an existing data set to train on (else synthesised)
  int per_object = 0, epochs = 0;
  double keypoint_radius = 0;  // of the synthesis (m; 0: contacts anywhere on a finger)
  bool sampled_first = false;  // GeoMatch's tries in the comparison are all sampled chains
  double spread = 0;           // and score the AR steps with this one-sidedness weight
  std::string ranks;  // of keypoint 0's vertex: one GeoMatch grasp each per hand and object
  int grasps = 0;     // per hand and object and method
};

// The paper's robustness inputs (Table 3): GeoMatch on edited clouds of the held-out objects.
struct Condition {
  std::string key, label;
  std::vector<std::string> predict_flags;
};
// Grasps per object of the new hand that its fine-tuning runs get, and their epochs.
std::vector<int> NewHandDataSizes(int per_object);
inline constexpr int kFineTuneEpochs = 15;
const std::vector<Condition>& RobustnessConditions();

// A column beside the main three: GeoMatch with another model, or other predict flags, or both;
// or a baseline with other flags.
struct Variant {
  std::string key, label, group;     // grasps/eval file key ("geomatch-...", "random-..."), column, report section
  fs::path model;                    // checkpoint; empty: the hand's own single-hand model (model-<hand>/)
  std::vector<std::string> flags;    // extra predict (or baseline) flags
  std::string only_hand;             // if set, predicted for this hand only
  std::string baseline;              // if set, this baseline method instead of GeoMatch
};

// The built-in objects (boxes, cylinders, spheres, a torus; three of other sizes held out), written
// once as OBJ into `dir`; their absolute paths go to train and test. `quick`: two and one.
void WriteBuiltinObjects(const fs::path& dir, bool quick, std::vector<std::string>* train, std::vector<std::string>* test);

// What the run does: hands, objects (writing the built-in ones under out/objects), sizes.
// Throws geomatch::Error before any work for unknown hands or objects and inconsistent flags.
Plan MakePlan(const DemoArgs& a, const DataRoot& root, const fs::path& out);

// The models the experiments train and the columns they add.
struct Experiments {
  bool single = false;               // Table 2: model-<hand>/ per hand
  fs::path main_model;               // out/model/best.pt
  fs::path new_hand_base;            // out/model-without-<H>/
  std::vector<int> new_hand_sizes;   // fine-tuning data per object
  std::vector<Variant> variants;
  fs::path TunedModel(const fs::path& out, const std::string& hand, int n) const;
  int Trainings(const Plan& plan, const DemoArgs& a) const;
};
Experiments MakeExperiments(const DemoArgs& a, const Plan& plan, const fs::path& out);

std::string Quote(const std::string& s);

// Runs the job's steps as child processes of this executable, numbered, logged and timed.
class Runner {
 public:
  Runner(fs::path self, fs::path logs, int steps) : self_(std::move(self)), logs_(std::move(logs)), steps_(steps) {
    fs::create_directories(logs_);
  }
  // Runs `geomatch <args>`: stdout to logs/<NN>-<name>.log, stderr (progress bars, errors) to
  // ours. Throws on failure, naming the step and its log.
  void Run(const std::string& title, const std::string& name, const std::vector<std::string>& args);
  // Run, unless a run with the same arguments and the same `inputs` (by content) already wrote
  // `output`: the step's record, <output>.done, says what made it. Outputs are written
  // atomically, so a step killed half way is redone. Returns whether it ran.
  bool RunOnce(const std::string& title, const std::string& name, const std::vector<std::string>& args,
               const fs::path& output, const std::vector<fs::path>& inputs = {});
  int reused() const { return reused_; }
  // A step of the plan that runs no command of its own (or several untitled ones).
  void Title(const std::string& title);
  const std::map<std::string, double>& seconds() const { return seconds_; }

 private:
  fs::path self_, logs_;
  int steps_, done_ = 0, count_ = 0, reused_ = 0;
  std::map<std::string, double> seconds_;
};

struct MethodResult {
  std::string label;
  std::string group;  // "" for Table 1 (GeoMatch and the baselines), else the experiment's section
  std::map<std::string, HandSummary> per_hand;
  int grasps = 0, successes = 0;
};
MethodResult Summary(const std::string& label, const fs::path& report);
std::string Percent(int a, int b);

struct Snapshot {
  std::string hand, object, grasp_png, heatmap_png;
  int rank = 0;
};

// out/report.md and out/index.html, with the comparison against tries when `curve` is enabled.
void WriteReport(const fs::path& out, const Plan& plan, const std::vector<MethodResult>& methods,
                 const std::vector<Snapshot>& snaps, const std::map<std::string, double>& seconds, double total,
                 const TriesCurve& curve, const CurveResults& curve_results);

}  // namespace geomatch::app
