// The main job's plan: hands, objects and sizes, and the experiments' models and columns.
#include <algorithm>

#include "app/cli_util.h"
#include "app/demo/demo.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/primitives.h"

namespace geomatch::app {

// The built-in objects: generated primitives (metres), written once into <out>/objects.
void WriteBuiltinObjects(const fs::path& dir, bool quick, std::vector<std::string>* train_objects,
                         std::vector<std::string>* test_objects) {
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
    (s.test ? test_objects : train_objects)->push_back(path.string());
    ++(s.test ? test : train);
  }
}

namespace {

// The columns of Tables 2 and 3, the ablations and the best-of-N comparison.
std::vector<Variant> ExperimentVariants(const DemoArgs& a, bool single, const fs::path& main_model) {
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
  return variants;
}

}  // namespace

std::vector<int> NewHandDataSizes(int per_object) {
  std::vector<int> sizes;
  for (int n : {2, 5, 10, 20}) {
    if (n <= per_object) sizes.push_back(n);
  }
  return sizes;
}
const std::vector<Condition>& RobustnessConditions() {
  static const std::vector<Condition> c = {{"noisy", "GeoMatch, noisy cloud", {"--noise", "0.001"}},
                                           {"partial", "GeoMatch, partial cloud", {"--partial"}},
                                           {"noisy-partial", "GeoMatch, noisy partial", {"--noise", "0.001", "--partial"}}};
  return c;
}


Plan MakePlan(const DemoArgs& a, const DataRoot& root, const fs::path& out) {
  Plan plan;
  plan.hands = SplitList(a.hands);
  plan.dataset = a.dataset;
  if (plan.hands.empty()) {
    plan.hands = a.real ? std::vector<std::string>{"ezgripper", "barrett", "robotiq_3finger", "allegro", "shadowhand"}
                        : std::vector<std::string>{"gripper2", "gripper3"};
  }
  if (!a.train_objects.empty() || !a.test_objects.empty()) {
    if (!a.train_objects.empty()) plan.train = ReadObjectList(a.train_objects);
    if (!a.test_objects.empty()) plan.test = ReadObjectList(a.test_objects);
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
  if (plan.train.empty() && plan.test.empty()) WriteBuiltinObjects(out / "objects", a.quick, &plan.train, &plan.test);
  plan.per_object = a.per_object > 0 ? a.per_object : (a.quick ? 2 : 40);
  plan.epochs = a.epochs > 0 ? a.epochs : (a.quick ? 1 : 30);
  plan.keypoint_radius = a.keypoint_radius;
  plan.sampled_first = a.first_chain == "sampled";
  plan.spread = a.spread;
  if (!a.new_hand.empty() &&
      (std::find(plan.hands.begin(), plan.hands.end(), a.new_hand) == plan.hands.end() || plan.hands.size() < 2)) {
    throw Error("--new-hand '" + a.new_hand + "' must be one of the (at least two) hands of the run");
  }
  plan.ranks = a.quick ? "0,20" : a.ranks;
  plan.grasps = static_cast<int>(SplitList(plan.ranks).size());
  if (plan.grasps == 0) throw Error("--ranks needs at least one rank");
  for (const std::string& o : plan.test) ResolveObject(o, root);
  for (const std::string& o : plan.train) ResolveObject(o, root);

  return plan;
}

fs::path Experiments::TunedModel(const fs::path& out, const std::string& hand, int n) const {
  return out / ("model-" + hand + "-n" + std::to_string(n));
}

int Experiments::Trainings(const Plan& plan, const DemoArgs& a) const {
  return 1 + (single ? static_cast<int>(plan.hands.size()) : 0) +
         (a.new_hand.empty() ? 0 : 1 + static_cast<int>(new_hand_sizes.size()));
}

Experiments MakeExperiments(const DemoArgs& a, const Plan& plan, const fs::path& out) {
  Experiments e;
  // The experiments' GeoMatch columns (Tables 2 and 3, the new hand), each trained model's folder.
  e.single = a.single && plan.hands.size() > 1;
  e.main_model = out / ("model" + ModelTag(a)) / "best.pt";
  e.variants = ExperimentVariants(a, e.single, e.main_model);
  e.new_hand_base = out / ("model-without-" + a.new_hand);
  if (a.new_hand.empty()) return e;
  e.new_hand_sizes = NewHandDataSizes(plan.per_object);
  const std::string group = "New hand " + a.new_hand + ": a model of the other hands, then fine-tuned on a few of its grasps";
  e.variants.push_back({"geomatch-new-0", "without it (zero-shot)", group, e.new_hand_base / "best.pt", {"--unseen-hand"},
                        a.new_hand, ""});
  for (int n : e.new_hand_sizes) {
    e.variants.push_back({"geomatch-new-" + std::to_string(n), "fine-tuned on " + std::to_string(n) + " per object", group,
                          e.TunedModel(out, a.new_hand, n) / "best.pt", {}, a.new_hand, ""});
  }
  return e;
}

}  // namespace geomatch::app
