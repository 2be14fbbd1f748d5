// geomatch onboard <hand> -o <dir>: a new hand, from nothing but its URDF, to grasps in one
// command. Its stages:
//   1. check the hand (hand-info's checks: couplings, aperture, joints that never touch) and
//      suggest keypoints (or take --keypoints), with a contact sheet to look at;
//   2. synthesise a small data set of the hand on the built-in training objects (geomatch synth);
//   3. zero-shot: with --model (a checkpoint of other hands), predict grasps of the new hand on the
//      held-out objects (predict --unseen-hand) and shake-test them;
//   4. fine-tune that model on the new data (train --init), or train from scratch without one;
//   5. predict and shake-test again with the tuned model, render the grasps, and write
//      <dir>/report.md: success before and after on the held-out objects, with pictures.
// Every step is one of the project's commands in a child process (logs in <dir>/logs); synthesis
// and training resume and finished steps are not redone, so rerunning after a kill loses nothing.
// The inspector opens the result: geomatch-inspector --hand <hand> --keypoints <dir>/keypoints.json.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/demo/demo.h"
#include "app/hand_info_parts.h"
#include "app/synth_causes.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/data/grasp_dataset.h"
#include "core/formats/grasps_file.h"
#include "core/formats/pose_file.h"
#include "core/hand/hand_checks.h"

namespace geomatch::app {
namespace {

struct OnboardArgs {
  std::string hand, out, keypoints, model, train_objects, test_objects, ranks = "0,10,20,30,50,75";
  int per_object = 10, epochs = 10, jobs = 0;
  std::string* collisions = nullptr;  // --collisions, handed on to synth
};

// The stages, in order: Check, Keypoints, Synthesise, Predict (zero-shot), Train, Predict
// (tuned), Report.
class OnboardJob {
 public:
  OnboardJob(const OnboardArgs& a, DataRoot root, const fs::path& self)
      : a_(a), root_(std::move(root)), out_(fs::absolute(a.out)) {
    // A URDF given by a relative path must still resolve from the child steps' files.
    hand_ = IsUrdfPath(a.hand) ? fs::absolute(a.hand).lexically_normal().string() : a.hand;
    model_ = LoadHand(hand_, root_);  // an unknown hand or a bad URDF fails before any work
    if (!a.collisions->empty()) {
      collisions_ = fs::absolute(*a.collisions).string();
      HandCollisionMatrix(model_, collisions_);  // a bad override, likewise
    }
    if (!a.model.empty() && !fs::exists(a.model)) ThrowFileError(a.model, "model not found");
    fs::create_directories(out_);
    if (a.train_objects.empty() || a.test_objects.empty()) {
      WriteBuiltinObjects(out_ / "objects", false, &train_, &test_);
    }
    if (!a.train_objects.empty()) train_ = ReadObjectList(a.train_objects);
    if (!a.test_objects.empty()) test_ = ReadObjectList(a.test_objects);
    if (root_) data_ = {"--data", root_->string()};
    jobs_ = std::to_string(a.jobs > 0 ? a.jobs : DefaultJobs());
    // Titled steps: check, keypoints, synth, train, and per model a prediction per object and a test.
    const int models = a.model.empty() ? 1 : 2;
    run_ = std::make_unique<Runner>(self, out_ / "logs", 4 + models * (static_cast<int>(test_.size()) + 1));
  }

  void Run() {
    const auto t0 = std::chrono::steady_clock::now();
    Check();
    Keypoints();
    std::vector<std::string> synth = {"synth", "--hand", hand_, "--keypoints", keypoints_.string()};
    synth.insert(synth.end(), {"--objects", JoinList(train_), "--per-object",
                               std::to_string(a_.per_object), "-j", jobs_});
    synth.insert(synth.end(), {"-o", (out_ / "dataset").string()});
    if (!collisions_.empty()) synth.insert(synth.end(), {"--collisions", collisions_});
    run_->Run("synthesise " + std::to_string(a_.per_object) + " grasps per object on " +
                  std::to_string(train_.size()) + " training objects",
              "synth", With(synth));
    RequireKeptGrasps();
    if (!a_.model.empty()) results_.push_back(PredictAndTest("zero-shot", fs::absolute(a_.model), true));
    Train();
    results_.push_back(PredictAndTest(a_.model.empty() ? "trained" : "fine-tuned", out_ / "model" / "best.pt", false));
    Report(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }

 private:
  struct Result {
    std::string label;
    MethodResult summary;
    std::vector<std::string> pictures;  // snapshots/..., one per held-out object
  };

  std::vector<std::string> With(std::vector<std::string> args) const {
    args.insert(args.end(), data_.begin(), data_.end());
    return args;
  }
  // A step done once: an earlier run with the same arguments wrote its output (Runner::RunOnce).
  void RunOnce(const std::string& title, const std::string& name, const std::vector<std::string>& args,
               const fs::path& output) {
    run_->RunOnce(title, name, With(args), output);
  }

  void Check();
  void Keypoints();
  void RequireKeptGrasps() const;
  void Train();
  Result PredictAndTest(const std::string& label, const fs::path& model, bool zero_shot);
  void Report(double seconds) const;

  const OnboardArgs& a_;
  DataRoot root_;
  fs::path out_, keypoints_;
  std::string hand_, collisions_;
  HandModel model_;
  std::vector<std::string> train_, test_, data_, warnings_;
  HandCheck check_;
  std::string jobs_;
  std::unique_ptr<Runner> run_;
  std::vector<Result> results_;
};

// hand-info's checks; the warnings go to the terminal now and into the report.
void OnboardJob::Check() {
  run_->Title("check " + model_.name() + ": " + std::to_string(model_.NumDof()) + " actuated joint(s), " +
              std::to_string(model_.NumCoupled()) + " coupled");
  check_ = CheckHand(model_, a_.keypoints.empty() ? std::nullopt : std::optional(LoadKeypoints(a_.keypoints, model_)));
  for (const std::string& w : check_.warnings) std::cerr << "  warning: " << w << "\n";
}

// --keypoints as given, else a suggestion (kept across reruns, so a person may edit it).
void OnboardJob::Keypoints() {
  if (!a_.keypoints.empty()) {
    keypoints_ = fs::absolute(a_.keypoints);
    run_->Title("keypoints from " + keypoints_.string());
  } else {
    keypoints_ = out_ / "keypoints.json";
    RunOnce("suggest keypoints -> " + keypoints_.string(), "keypoints-suggest",
            {"keypoints", "suggest", hand_, "-o", keypoints_.string()}, keypoints_);
  }
  RunOnce("", "contact-sheet",
          {"keypoints", "sheet", hand_, "--keypoints", keypoints_.string(), "-o", (out_ / "contact_sheet.png").string()},
          out_ / "contact_sheet.png");
}

// Nothing to train on is the hand's or the keypoints' problem: say so before training fails,
// naming the leading cause of the rejections (the link pair where there is one) and what to change.
void OnboardJob::RequireKeptGrasps() const {
  int kept = 0, attempts = 0;
  CauseCounts causes;
  const GraspDataset dataset = GraspDataset::Open(out_ / "dataset");
  for (const GraspRecord& r : dataset.records()) {
    if (r.hand != model_.name()) continue;
    ++attempts;
    if (r.kept) {
      ++kept;
    } else {
      ++causes[RejectionCause(r)];
    }
  }
  if (kept > 0) return;
  std::string why;
  if (!causes.empty()) {
    const auto [cause, n] = Ranked(causes).front();
    why = ": most were rejected for " + cause + " (" + std::to_string(n) + " of " +
          std::to_string(attempts) + "); " + AdviceFor(cause);
  }
  throw Error("synthesis kept none of " + std::to_string(attempts) + " grasps of " + model_.name() +
              why + " (logs: " + (out_ / "logs").string() + "; keypoints: " + keypoints_.string() +
              "), then rerun");
}

void OnboardJob::Train() {
  std::vector<std::string> args = {"train", "--dataset", (out_ / "dataset").string(), "--preset", "cpu", "--hands",
                                   model_.name(), "--epochs", std::to_string(a_.epochs)};
  if (!a_.model.empty()) args.insert(args.end(), {"--init", fs::absolute(a_.model).string()});
  args.insert(args.end(), {"-o", (out_ / "model").string()});
  run_->Run(a_.model.empty() ? "train the cpu preset on the new hand's data (no --model: no zero-shot)"
                             : "fine-tune " + a_.model + " on the new hand's data",
            "train", With(args));
}

// Grasps of every held-out object with `model`, joined, shake-tested, the first one rendered.
OnboardJob::Result OnboardJob::PredictAndTest(const std::string& label, const fs::path& model, bool zero_shot) {
  Result result{label, {}, {}};
  const std::string key = label == "zero-shot" ? "zero-shot" : "tuned";
  fs::create_directories(out_ / "grasps");
  fs::create_directories(out_ / "snapshots");
  GraspsFile all;
  const fs::path joined = out_ / ("grasps-" + key + ".json"), report = out_ / ("eval-" + key + ".json");
  for (const std::string& o : test_) {
    const std::string stem = key + "-" + ObjectKey(o);
    const fs::path grasps = out_ / "grasps" / (stem + ".json");
    std::vector<std::string> args = {"predict", "--model", model.string(), "--hand", hand_, "--keypoints",
                                     keypoints_.string(), "--object", o, "--topk", a_.ranks, "-o", grasps.string()};
    if (zero_shot) args.push_back("--unseen-hand");
    RunOnce(label + ": predict on " + ObjectKey(o), "predict-" + stem, args, grasps);
    GraspsFile file = ReadGraspsFile(grasps);
    const fs::path pose = out_ / "grasps" / (stem + ".rank0.pose.json"), png = out_ / "snapshots" / (stem + ".png");
    WritePose(pose, model_, file.grasps.at(0).q);
    RunOnce("", "render-" + stem,
            {"render", "--hand", hand_, "--object", o, "--q", pose.string(), "--keypoints", keypoints_.string(), "--view",
             "iso,front", "--size", "800x400", "-o", png.string()},
            png);
    result.pictures.push_back("snapshots/" + png.filename().string());
    for (GraspEntry& g : file.grasps) {
      g.hand = RebaseHandRef(g.hand, grasps, joined);  // a URDF path, relative to the file it is in
      all.grasps.push_back(std::move(g));
    }
  }
  WriteGraspsFile(joined, all, -1);
  RunOnce(label + ": shake test of " + std::to_string(all.grasps.size()) + " grasps", "eval-" + key,
          {"eval", "--grasps", joined.string(), "-j", jobs_, "-o", report.string()}, report);
  result.summary = Summary(label, report);
  return result;
}

void OnboardJob::Report(double seconds) const {
  std::ostringstream md;
  md << "# Onboarding " << model_.name() << "\n\n"
     << "URDF: `" << model_.urdf_path().string() << "`; " << model_.NumDof() << " actuated joint(s), " << check_.coupled
     << " coupled (mimic). Keypoints: `" << keypoints_.string() << "`.\n\n";
  if (std::isfinite(check_.min_aperture_m)) {
    md << std::fixed << std::setprecision(1) << "Aperture: " << 1000 * check_.min_aperture_m << " to "
       << 1000 * check_.max_aperture_m << " mm.\n\n";
  }
  for (const std::string& w : check_.warnings) md << "- warning: " << w << "\n";
  md << "\n![keypoints](contact_sheet.png)\n\n";
  md << "## Success on " << test_.size() << " held-out object(s)\n\n| model | held | grasps | success |\n|---|---|---|---|\n";
  for (const Result& r : results_) {
    md << "| " << r.label << " | " << r.summary.successes << " | " << r.summary.grasps << " | "
       << Percent(r.summary.successes, r.summary.grasps) << " |\n";
  }
  md << "\nTraining data: " << a_.per_object << " synthesised grasps per object on " << train_.size()
     << " objects; " << a_.epochs << " epochs of the cpu preset" << (a_.model.empty() ? "" : ", from " + a_.model)
     << ". Took " << std::lround(seconds) << " s.\n\n";
  for (const Result& r : results_) {
    md << "### " << r.label << "\n\n";
    for (const std::string& p : r.pictures) md << "![" << p << "](" << p << ")\n";
    md << "\n";
  }
  WriteTextAtomically(out_ / "report.md", md.str());
  std::cout << "\n";
  for (const Result& r : results_) {
    std::cout << "  " << std::left << std::setw(12) << r.label << Percent(r.summary.successes, r.summary.grasps) << " of "
              << r.summary.grasps << " grasps held\n";
  }
  std::cout << "report: " << (out_ / "report.md").string() << "; inspect: geomatch-inspector --hand " << hand_
            << " --keypoints " << keypoints_.string() << "\n";
}

}  // namespace

void AddOnboardCommand(CLI::App& app) {
  static OnboardArgs a;
  auto* cmd = app.add_subcommand(
      "onboard", "A new hand end to end: check it, suggest keypoints, synthesise data, zero-shot and fine-tuned grasps");
  cmd->add_option("hand", a.hand, "hand name or URDF file")->required();
  cmd->add_option("-o,--out", a.out, "folder (created; rerunning resumes)")->required();
  cmd->add_option("--keypoints", a.keypoints, "keypoint JSON (default: suggest one into <out>/keypoints.json)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", a.model, "checkpoint of other hands: zero-shot first, then fine-tuned (default: train anew)");
  cmd->add_option("--train-objects", a.train_objects, "synthesis objects (a,b or a list file; default: the built-in training shapes)");
  cmd->add_option("--test-objects", a.test_objects, "held-out objects (a,b or a list file; default: the built-in held-out shapes)");
  cmd->add_option("--per-object", a.per_object, "synthesised grasps per object")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--epochs", a.epochs, "training epochs")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--ranks", a.ranks, "keypoint-0 ranks of the predicted grasps (one each per object)")->capture_default_str();
  cmd->add_option("-j,--jobs", a.jobs, "worker processes (default: all cores)")->check(CLI::Range(1, 256));
  a.collisions = AddCollisionsOption(cmd);
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] { OnboardJob(a, ResolveDataRoot(*data), SelfExecutable("onboard")).Run(); });
}

}  // namespace geomatch::app
