// geomatch predict: contacts from the network for a hand on an object (keypoint 0 at the given
// ranks of P_F, then the AR modules), the shared pose step (IK per chain, the touch choice), and
// the grasps file `geomatch eval` reads; --maps adds the likelihood maps the inspector shows.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <thread>

#include "app/cli_range.h"
#include "app/cli_util.h"
#include "core/geometry/inference_cloud.h"
#include "app/command_table.h"
#include "app/learn/learn_commands.h"
#include "app/shake_report.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/common/rng.h"
#include "core/data/grasp_dataset.h"
#include "core/formats/contacts_file.h"
#include "core/formats/grasps_file.h"
#include "core/formats/likelihood_maps_file.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/surface_sampler.h"
#include "core/ik/pose_step.h"
#include "core/model/checkpoint.h"
#include "core/model/predict.h"
#include "core/synth/grasp_synth.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

struct PredictArgs {
  std::string model, hand, object, out, topk = "0,20,50,100", maps, keypoints, approach_choice = "touch",
              penetration_field = "grid", tries, first_chain = "argmax";
  double noise = 0, reach_slack = 0.01, spread = 0, unflagged_weight = kNoContactWeight;
  bool partial = false, eval = false, unseen_hand = false, reach = false, no_palm_starts = false, refine = false;
  int candidates = 1, sample_top = 0;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));  // pose-step threads
  uint64_t seed = 0;
};

std::vector<int> ParseRanks(const std::string& topk) {
  std::vector<int> ranks;
  for (const std::string& r : SplitList(topk)) {
    try {
      ranks.push_back(std::stoi(r));
    } catch (const std::exception&) {
      throw Error("bad --topk '" + topk + "' (want ranks like 0,20,50,100)");
    }
  }
  if (ranks.empty()) throw Error("--topk needs at least one rank");
  return ranks;
}

// The hand's keypoints and their hash, checked against what the model was trained on.
struct CheckedHand {
  KeypointSet keypoints;
  std::string hash;
};
CheckedHand CheckHandAgainstModel(const PredictArgs& a, const CheckpointHeader& header, const HandModel& hand) {
  const bool known_hand = std::find(header.hands.begin(), header.hands.end(), hand.name()) != header.hands.end();
  if (!known_hand && !a.unseen_hand) {
    std::string known;
    for (const auto& h : header.hands) known += (known.empty() ? "" : ", ") + h;
    ThrowFileError(a.model, "was not trained on hand '" + hand.name() + "' (it knows: " + known +
                                "; --unseen-hand predicts for it anyway)");
  }
  const fs::path keypoint_file = KeypointFileFor(hand, a.keypoints);
  CheckedHand out{LoadKeypoints(keypoint_file, hand), HashText(ReadJsonFile(keypoint_file).dump())};
  if (!known_hand) {
    std::cerr << "predict: " << a.model << " never saw " << hand.name() << "; predicting zero-shot\n";
  } else if (header.keypoint_hashes.at(hand.name()) != out.hash) {
    ThrowFileError(a.model, "was trained with other keypoints of '" + hand.name() + "' than " + keypoint_file.string() +
                                " (hash " + header.keypoint_hashes.at(hand.name()) + " vs " + out.hash + ")");
  }
  return out;
}

// The grasps file's entry for a predicted chain and its chosen pose.
GraspEntry PredictedEntry(const std::string& hand, const std::string& object, const PredictedGrasp& g,
                          const ChosenPose& pose) {
  GraspEntry e;
  e.hand = hand;
  e.object = object;
  e.q = pose.ik.q;
  e.rank = g.rank;
  e.candidate = g.candidate;
  e.touch = TouchRecord{pose.touch.points, pose.touch.directions, pose.touch.surround, pose.touch.max_penetration};
  e.contacts = g.contacts;
  e.normals = g.normals;
  e.flags = g.flag;
  e.likelihoods = g.probability;
  e.vertices = g.vertex;
  e.reach_fallbacks = g.reach_fallbacks;
  e.ik_max_error = pose.ik.max_error;
  e.ik_approach = pose.ik.palm_approach ? "palm" : "centroid";
  return e;
}

// The inspector's view of the prediction: the cloud, P_F per keypoint, each grasp's AR marginals.
LikelihoodMaps MakeMaps(const std::string& hand, const std::string& object, const NetObject& net_object,
                        const Prediction& p, const std::vector<const PredictedGrasp*>& picked,
                        const std::vector<GraspEntry>& grasps) {
  LikelihoodMaps maps;
  maps.hand = hand;
  maps.object = object;
  maps.points = net_object.points;
  for (int i = 0; i < kNumKeypoints; ++i) {
    const Eigen::VectorXf col = p.likelihood.col(i);
    maps.likelihood.emplace_back(col.data(), col.data() + col.size());
  }
  for (size_t g = 0; g < picked.size(); ++g) {
    MapsGrasp m;
    m.rank = picked[g]->rank;
    std::copy(picked[g]->vertex.begin(), picked[g]->vertex.end(), m.vertex.begin());
    for (const auto& marginal : picked[g]->marginals) m.marginals.emplace_back(marginal.data(), marginal.data() + marginal.size());
    m.q.assign(grasps[g].q.data(), grasps[g].q.data() + grasps[g].q.size());
    maps.grasps.push_back(std::move(m));
  }
  return maps;
}

void RunPredict(const PredictArgs& a, const DataRoot& root) {
  PrepareOutput(a.out);
  if (!a.maps.empty()) PrepareOutput(a.maps);
  const std::vector<int> ranks = ParseRanks(a.topk);
  // --tries: every rank gives the best of its first k chains for each k (SolveAndChooseFirst).
  const std::vector<size_t> tries = a.tries.empty() ? std::vector<size_t>{} : ParseTries(a.tries);
  const int candidates = tries.empty() ? a.candidates : static_cast<int>(tries.back());
  const CheckpointHeader header = ReadCheckpointHeader(a.model);
  const HandModel hand = LoadHand(a.hand, root);
  const CheckedHand checked = CheckHandAgainstModel(a, header, hand);
  const TriMesh mesh = LoadMesh(ResolveObject(a.object, root));
  const auto t0 = std::chrono::steady_clock::now();

  // The network: contact chains per rank (docs/PROTOCOL.md, "Inference and decoding").
  GeoMatchNet net(header.config);
  LoadCheckpoint(a.model, net);
  net->to(TrainingDevice());
  const NetHand net_hand = MakeNetHand(hand, checked.keypoints, checked.hash, header.config);
  const NetObject net_object = MakeNetObject(a.object, InferenceCloud(mesh, {a.seed, a.noise, a.partial}, header.config.object_points), header.config);
  PredictOptions options;
  const std::optional<KeypointReach> reach =
      a.reach ? std::optional<KeypointReach>(ComputeKeypointReach(hand, checked.keypoints)) : std::nullopt;
  if (reach) options.reach = &*reach;
  options.reach_slack = a.reach_slack;
  options.candidates = candidates;
  options.sample_top = a.sample_top;
  options.sample_first = a.first_chain == "sampled";
  options.spread = a.spread;
  options.seed = a.seed;
  const Prediction p = PredictContacts(net, net_hand, net_object, ranks, options);

  // The pose step for each rank's chains (core/ik/pose_step.h); flagged contacts weigh 1 in IK.
  IkOptions ik_options;
  ik_options.penetration = true;
  ik_options.palm_starts = !a.no_palm_starts;
  const IkSolver solver(hand, checked.keypoints, ik_options);
  const PoseStepScene scene(mesh);
  const TouchMeter touch_meter(hand, scene.surface);
  const PoseStepObject object = scene.Object(a.penetration_field == "grid");
  GraspsFile file;
  file.model = a.model;
  std::vector<const PredictedGrasp*> picked;
  double ik_seconds = 0;
  const std::vector<std::vector<ChosenPose>> poses =
      SolveAndChooseEachFirst(solver, &touch_meter, PoseStepChains(p, candidates, a.unflagged_weight), object,
                              a.approach_choice == "touch", tries, a.jobs);
  for (size_t r = 0; r < poses.size(); ++r) {
    ik_seconds += poses[r].back().ik_seconds;  // the last try count's solves include the others'
    for (size_t i = 0; i < poses[r].size(); ++i) {
      picked.push_back(&p.grasps[r * static_cast<size_t>(candidates) + poses[r][i].chain]);
      file.grasps.push_back(PredictedEntry(HandRefFor(hand, a.out), a.object, *picked.back(), poses[r][i]));
      if (!tries.empty()) file.grasps.back().tries = static_cast<int>(tries[i]);
    }
  }
  double refine_seconds = 0;
  if (a.refine) {
    std::vector<Eigen::VectorXd> poses;
    for (const GraspEntry& e : file.grasps) poses.push_back(e.q);
    std::vector<double> seconds;
    poses = RefineGrasps(hand, checked.keypoints, a.object, mesh, poses, &seconds);
    for (size_t g = 0; g < poses.size(); ++g) file.grasps[g].q = poses[g];
    for (double s : seconds) refine_seconds += s;
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WriteGraspsFile(a.out, file);
  std::cout << "predicted " << file.grasps.size() << " grasps for " << hand.name() << " on " << a.object << ": network "
            << std::lround(1000 * p.seconds) << " ms, IK " << std::lround(1000 * ik_seconds) << " ms, "
            << (a.refine ? "refinement " + std::to_string(std::lround(1000 * refine_seconds)) + " ms, " : std::string())
            << "total "
            << std::lround(1000 * total) << " ms -> " << a.out << "\n";
  if (!a.maps.empty()) {
    WriteLikelihoodMaps(a.maps, MakeMaps(HandRefFor(hand, a.maps), a.object, net_object, p, picked, file.grasps));
    std::cout << "likelihood maps -> " << a.maps << "\n";
  }
  if (a.eval) {
    std::vector<Eigen::VectorXd> poses;
    std::vector<std::string> labels;
    for (size_t g = 0; g < file.grasps.size(); ++g) {
      poses.push_back(file.grasps[g].q);
      const auto& t = file.grasps[g].tries;
      labels.push_back("rank " + std::to_string(picked[g]->rank) + (t ? ", best of " + std::to_string(*t) : std::string()));
    }
    ShakeAndReport(hand, mesh, a.object, poses, labels, std::cout);
  }
}

}  // namespace

void AddPredictCommand(CLI::App& app) {
  static PredictArgs p;
  auto* predict = app.add_subcommand("predict", std::string(LearnHelp("predict")));
  std::string* predict_data = AddDataOption(predict);
  predict->add_option("--model", p.model, "checkpoint (best.pt)")->required();
  predict->add_option("--hand", p.hand, "hand")->required();
  predict->add_option("--object", p.object, "object name or mesh")->required();
  predict->add_option("--topk", p.topk, "ranks of keypoint 0's vertex, one grasp each")->capture_default_str();
  predict->add_option("--keypoints", p.keypoints, "keypoint JSON (default: the hand's own)");
  predict->add_option("--noise", p.noise, "Gaussian noise on the cloud (m, clipped at 1 sigma)")->check(FiniteRange(0.0, 0.1));
  predict->add_flag("--partial", p.partial, "table-top cut: drop the lowest sixth of the cloud");
  predict->add_option("--seed", p.seed, "seed of the cloud sampling and of --candidates' sampled chains")
      ->capture_default_str();
  predict->add_flag("--eval", p.eval, "run the shake test on every grasp");
  predict->add_flag("--refine", p.refine,
                    "end the pose step with the synthesis energy's local solve from each chosen pose (contacts onto "
                    "the surface, force closure; the file's IK and touch figures are of the pose before it)");
  predict->add_option("-j,--jobs", p.jobs, "threads for the pose step, one grasp each (the poses do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  predict->add_flag("--reach", p.reach,
                    "each AR step's arg-max only over vertices within the hand's keypoint reach of the earlier contacts");
  predict->add_option("--reach-slack", p.reach_slack, "give on the --reach test (m)")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 1.0));
  predict->add_option("--unflagged-weight", p.unflagged_weight,
                      "IK weight of keypoints whose contact probability is below 0.5 (flagged ones weigh 1)")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 1.0));
  predict->add_flag("--no-palm-starts", p.no_palm_starts,
                    "IK starts only from the contacts' centroid approach (as before the palm-contact starts)");
  predict->add_option("--approach-choice", p.approach_choice,
                      "which IK approach's pose a chain keeps: cost (the lowest final cost of all starts) or "
                      "touch (each approach's best start competes by touch, as --candidates' chains do)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cost", "touch"}));
  AddPenetrationFieldOption(predict, &p.penetration_field);
  auto* candidates_option = predict->add_option("--candidates", p.candidates,
                      "contact chains per rank: the arg-max one and C-1 that draw each AR step in proportion to "
                      "the vertices' probability (over all, or the --sample-top likeliest); the grasp is the IK pose "
                      "that touches the object best (docs/PROTOCOL.md, \"Touch choice\")")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  predict->add_option("--tries", p.tries,
                      "for each rank, one grasp per try count k (like 1,2,4,8,16): the best-touching of its first k "
                      "chains (the choice --candidates k makes), from one solve of max(k) chains; recorded as \"tries\"")
      ->excludes(candidates_option);
  predict->add_option("--sample-top", p.sample_top,
                      "--candidates' sampled chains draw each AR step in proportion to the vertices' probability, "
                      "among this many most likely ones (0: among all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  predict->add_option("--first-chain", p.first_chain,
                      "argmax: a rank's first chain takes each AR step's arg-max (the paper's); sampled: it draws "
                      "like the others, so every try is a sample")
      ->capture_default_str()
      ->check(CLI::IsMember({"argmax", "sampled"}));
  predict->add_option("--spread", p.spread,
                      "each AR step's score is its logit minus this times the one-sidedness the chain would have "
                      "(length of the mean unit vector from the cloud's centroid to the contacts; 0: the paper's)")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 100.0));
  predict->add_flag("--unseen-hand", p.unseen_hand, "allow a hand the model was not trained on (zero-shot)");
  predict->add_option("--maps", p.maps, "also write the likelihood maps (JSON) for the inspector");
  predict->add_option("-o,--out", p.out, "grasps JSON (geomatch eval --grasps reads it)")->required();
  predict->callback([predict_data] { RunPredict(p, ResolveDataRoot(*predict_data)); });

}

}  // namespace geomatch::app
