// geomatch baseline: the Table 1 baselines (random contacts + IK, approach and close) for a hand
// on an object, and the ceiling of GeoMatch's pose step (true contacts + IK, from a data set's
// kept grasps), written as a grasps file `geomatch eval` reads, like `geomatch predict`'s.
#include <iostream>
#include <optional>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/shake_report.h"
#include "core/baselines/baselines.h"
#include "core/ik/pose_step.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/data/grasp_dataset.h"
#include "core/formats/grasps_file.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/ik/ik_solver.h"
#include "core/synth/grasp_synth.h"

namespace geomatch::app {
namespace {

struct BaselineArgs {
  std::string method = "approach", hand, object, keypoints, out, approach_choice = "touch", penetration_field = "grid",
              tries, dataset;
  int count = 4, candidates = 1;
  uint64_t seed = 0;
  bool eval = false, refine = false;
};

constexpr const char* kTrueContacts = "true-contacts";

// --method true-contacts: up to `count` kept grasps of the hand on the object, with the keypoints
// the data set labelled them with and its cloud of the object.
struct TrueContactSource {
  std::vector<Eigen::VectorXd> poses;
  std::optional<KeypointSet> keypoints;
  PointCloud cloud;
};
TrueContactSource ReadTrueContacts(const BaselineArgs& a, const HandModel& hand) {
  if (a.dataset.empty()) throw Error("--method true-contacts needs --dataset (the grasps whose contacts it uses)");
  if (a.candidates != 1 || !a.tries.empty()) {
    throw Error("--method true-contacts has one chain per grasp: --candidates and --tries do not apply");
  }
  if (!a.keypoints.empty()) throw Error("--method true-contacts uses the data set's keypoints: drop --keypoints");
  const GraspDataset d = GraspDataset::Open(a.dataset);
  const auto h = d.manifest().hands.find(hand.name());
  if (h == d.manifest().hands.end()) ThrowFileError(a.dataset, "has no hand '" + hand.name() + "'");
  const std::string object = ObjectKey(a.object);  // as synth names it in the data set
  if (!d.manifest().objects.count(object)) ThrowFileError(a.dataset, "has no object '" + object + "'");
  TrueContactSource s;
  for (const GraspRecord* r : d.Kept(hand.name(), object)) {
    if (static_cast<int>(s.poses.size()) < a.count) s.poses.push_back(r->q);
  }
  if (s.poses.empty()) ThrowFileError(a.dataset, "has no kept grasps of '" + hand.name() + "' on '" + object + "'");
  s.keypoints.emplace(KeypointsFromJson(h->second.keypoints, hand, a.dataset + " manifest"));
  s.cloud = d.Cloud(object);
  return s;
}

void RunBaseline(const BaselineArgs& a, const DataRoot& root) {
  PrepareOutput(a.out);
  const bool true_contacts = a.method == kTrueContacts;
  const BaselineMethod method = true_contacts ? BaselineMethod::kRandomContacts : BaselineMethodFromName(a.method);
  if (a.count < 1 || a.count > 10000) throw Error("--count must be within 1..10000");
  const HandModel hand = LoadHand(a.hand, root);
  const TrueContactSource source = true_contacts ? ReadTrueContacts(a, hand) : TrueContactSource{};
  const KeypointSet keypoints =
      source.keypoints ? *source.keypoints : LoadKeypoints(KeypointFileFor(hand, a.keypoints), hand);
  const TriMesh mesh = LoadMesh(ResolveObject(a.object, root));
  const PoseStepScene scene(mesh);
  const PointCloud cloud = true_contacts ? source.cloud : SampleSurface(mesh, 2048, a.seed).cloud;
  const BaselineObject object{&scene.surface, &cloud, scene.centre, a.penetration_field == "grid" ? &scene.grid : nullptr};
  const std::vector<size_t> tries = a.tries.empty() ? std::vector<size_t>{} : ParseTries(a.tries);
  const int candidates = tries.empty() ? a.candidates : static_cast<int>(tries.back());
  const bool by_touch = a.approach_choice == "touch";
  std::vector<BaselineGrasp> grasps =
      true_contacts ? TrueContactGrasps(hand, keypoints, object, source.poses, by_touch)
                    : BaselineGrasps(method, hand, keypoints, object, a.count, a.seed, candidates, by_touch, tries);
  if (a.refine) {
    std::vector<Eigen::VectorXd> poses;
    for (const BaselineGrasp& g : grasps) poses.push_back(g.q);
    std::vector<double> seconds;
    poses = RefineGrasps(hand, keypoints, a.object, mesh, poses, &seconds);
    for (size_t g = 0; g < grasps.size(); ++g) {
      grasps[g].q = poses[g];
      grasps[g].seconds += seconds[g];
    }
  }
  GraspsFile file;
  file.method = true_contacts ? kTrueContacts : BaselineMethodName(method);
  file.seed = a.seed;
  std::vector<Eigen::VectorXd> poses;
  std::vector<std::string> labels;
  double seconds = 0;
  for (size_t g = 0; g < grasps.size(); ++g) {
    const size_t grasp = tries.empty() ? g : g / tries.size();  // the grasp (seed and index) it is of
    GraspEntry e;
    e.hand = HandRefFor(hand, a.out);
    e.object = a.object;
    e.method = file.method;
    e.index = static_cast<int>(grasp);
    e.candidate = grasps[g].candidate;
    if (!tries.empty()) e.tries = grasps[g].tries;
    e.q = grasps[g].q;
    e.contacts = grasps[g].contacts;
    e.seconds = grasps[g].seconds;
    file.grasps.push_back(std::move(e));
    poses.push_back(grasps[g].q);
    labels.push_back("grasp " + std::to_string(grasp) +
                     (tries.empty() ? std::string() : ", best of " + std::to_string(grasps[g].tries)));
    if (tries.empty() || g % tries.size() == 0) seconds += grasps[g].seconds;  // once per grasp
  }
  WriteGraspsFile(a.out, file);
  std::cout << grasps.size() << " " << *file.method << " grasps for " << hand.name() << " on " << a.object
            << " in " << std::lround(1000 * seconds) << " ms -> " << a.out << "\n";
  if (a.eval) ShakeAndReport(hand, mesh, a.object, poses, labels, std::cout);
}

}  // namespace

void AddBaselineCommand(CLI::App& app) {
  static BaselineArgs a;
  auto* cmd = app.add_subcommand(
      "baseline", "Table 1 baselines: random contacts + IK, or approach and close; or true contacts + IK (the ceiling)");
  cmd->add_option("--method", a.method,
                  "random | approach | true-contacts (a data set's kept grasps' contacts through GeoMatch's pose step: "
                  "what a perfect contact predictor would get)")
      ->capture_default_str()
      ->check(CLI::IsMember({"random", "approach", kTrueContacts}));
  cmd->add_option("--dataset", a.dataset, "true-contacts: the data set (geomatch synth) whose kept grasps it uses");
  cmd->add_option("--hand", a.hand, "hand")->required();
  cmd->add_option("--object", a.object, "object name or mesh")->required();
  cmd->add_option("--count", a.count, "grasps (true-contacts: at most this many, the data set's first)")
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "seed (grasp g uses seed and g)")->capture_default_str();
  auto* candidates = cmd->add_option("--candidates", a.candidates,
                  "tries per grasp; keep the one that touches the object best (as predict --candidates)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--tries", a.tries,
                  "for each grasp, one result per try count k (like 1,2,4,8,16): the best-touching of its first k "
                  "tries (what --candidates k gives), from max(k) tries; recorded as \"tries\"")
      ->excludes(candidates);
  cmd->add_option("--approach-choice", a.approach_choice,
                  "random: which IK approach's pose a try keeps, cost or touch (as predict --approach-choice)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cost", "touch"}));
  AddPenetrationFieldOption(cmd, &a.penetration_field);
  cmd->add_option("--keypoints", a.keypoints, "keypoint JSON (default: the hand's own)");
  cmd->add_flag("--refine", a.refine,
                "end the pose step with the synthesis energy's local solve (contacts onto the surface, force closure)");
  cmd->add_flag("--eval", a.eval, "run the shake test on every grasp");
  cmd->add_option("-o,--out", a.out, "grasps JSON (geomatch eval --grasps reads it)")->required();
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] { RunBaseline(a, ResolveDataRoot(*data)); });
}

}  // namespace geomatch::app
