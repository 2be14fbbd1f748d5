// geomatch contact-metrics: how well a checkpoint's maps find the true contacts of a data set's
// grasps, per hand (docs/PROTOCOL.md, "Metrics"), beside a reference that needs no network.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "app/cli_util.h"
#include "app/command_table.h"
#include "app/learn/learn_commands.h"
#include "core/common/error.h"
#include "core/model/checkpoint.h"
#include "core/model/contact_metrics.h"

namespace geomatch::app {
namespace {

struct ContactMetricsArgs {
  std::string model, dataset, hands, val_objects, split = "val";
};

// A reference for the P_F rank that needs no network: each grasp's true contact ranked under
// a map made from the other grasps of the same hand and object (a 1 cm Gaussian at each of
// their contacts of that keypoint). No map of the object and hand alone can rank the contacts
// of grasps it cannot see much better than their neighbours do. Sums of ranks and their count,
// so that rows of several hands add up.
struct RankSum {
  double sum = 0;
  int count = 0;
};
RankSum DensityRank(const TrainingSet& set, const std::vector<int>& indices) {
  std::map<std::pair<int, int>, std::vector<int>> groups;
  for (int i : indices) groups[{set.samples()[i].hand, set.samples()[i].object}].push_back(i);
  constexpr double kSigma = 0.01;
  RankSum out;
  for (const auto& [key, members] : groups) {
    const Points& p = set.objects()[key.second].points;
    const Eigen::Index n = p.rows();
    for (int k = 0; k < kNumKeypoints; ++k) {
      // Each member's Gaussian over the object once (empty when keypoint k is not in contact).
      std::vector<Eigen::VectorXd> bump(members.size());
      for (size_t m = 0; m < members.size(); ++m) {
        const ContactLabels& l = set.samples()[members[m]].labels;
        if (!l.in_contact[k]) continue;
        const Eigen::RowVector3d c = p.row(l.nearest[k]);
        bump[m] = (-(p.rowwise() - c).rowwise().squaredNorm() / (2 * kSigma * kSigma)).array().exp().matrix();
      }
      for (size_t m = 0; m < members.size(); ++m) {
        if (bump[m].size() == 0) continue;
        Eigen::VectorXd score = Eigen::VectorXd::Zero(n);
        for (size_t o = 0; o < members.size(); ++o) {
          if (o != m && bump[o].size() > 0) score += bump[o];
        }
        const double truth = score[set.samples()[members[m]].labels.nearest[k]];
        out.sum += RankFraction((score.array() > truth).count(), n);
        ++out.count;
      }
    }
  }
  return out;
}

// The validation metrics of a checkpoint, per hand, on a data set's split (the same split as
// `train` makes with the same --val-objects).
void RunContactMetrics(const ContactMetricsArgs& a, const DataRoot& root) {
  const CheckpointHeader header = ReadCheckpointHeader(a.model);
  GeoMatchNet net(header.config);
  LoadCheckpoint(a.model, net);
  const GraspDataset dataset = GraspDataset::Open(a.dataset);
  std::vector<std::string> hands = SplitList(a.hands);
  if (hands.empty()) {  // the model's hands that the data set has
    for (const std::string& h : header.hands) {
      if (dataset.manifest().hands.count(h)) hands.push_back(h);
    }
    if (hands.empty()) throw Error("data set " + a.dataset + " has none of the model's hands");
  }
  for (const std::string& h : hands) {
    if (std::find(header.hands.begin(), header.hands.end(), h) == header.hands.end()) {
      ThrowFileError(a.model, "was not trained on hand '" + h + "'");
    }
    // The labels come from the data set's keypoints: they must be the ones the model learnt.
    const auto in_data = dataset.manifest().hands.find(h);
    if (in_data != dataset.manifest().hands.end() && in_data->second.keypoints_hash != header.keypoint_hashes.at(h)) {
      ThrowFileError(a.model, "was trained with other keypoints of '" + h + "' than data set " + a.dataset + " has");
    }
  }
  const TrainingSet set(dataset, root, header.config, hands);
  std::vector<int> train, val;
  SplitByObject(set, SplitList(a.val_objects), &train, &val);
  std::vector<int> chosen = a.split == "train" ? train : val;
  if (a.split == "all") chosen.insert(chosen.end(), train.begin(), train.end());
  if (chosen.empty()) throw Error("data set " + a.dataset + " has no " + a.split + " grasps for these hands");
  std::set<std::string> objects;
  for (int i : chosen) objects.insert(set.objects()[set.samples()[i].object].name);
  std::string names;
  for (const std::string& o : objects) names += (names.empty() ? "" : ", ") + o;
  std::printf("%s on %s, %s split (%zu grasps; objects %s)\n", a.model.c_str(), a.dataset.c_str(), a.split.c_str(),
              chosen.size(), names.c_str());
  std::printf("rank: the true contact vertex's rank among the object's points, 0 best, 0.5 chance; data rank: its\n"
              "rank under the other grasps' contacts on the same object (a reference no P_F can beat by much)\n\n");
  std::printf("| hand | grasps | loss | P_F top-1 mm | random mm | P_F rank | data rank | AR top-1 mm | AR rank |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  auto row = [&](const std::string& name, const std::vector<int>& indices, const RankSum& density) {
    const EpochMetrics m = ContactMetrics(net, set, indices, header.config.batch);
    std::printf("| %s | %zu | %.4f | %.1f | %.1f | %.3f | %.3f | %.1f | %.3f |\n", name.c_str(), indices.size(),
                m.val_loss, 1000 * m.top1_error, 1000 * m.random_top1_error, m.rank,
                density.count ? density.sum / density.count : 0, 1000 * m.ar_top1_error, m.ar_rank);
  };
  RankSum density_all;  // the data's map is per hand and object: the hands' sums add up
  for (size_t h = 0; h < set.hands().size(); ++h) {
    std::vector<int> of_hand;
    for (int i : chosen) {
      if (set.samples()[i].hand == static_cast<int>(h)) of_hand.push_back(i);
    }
    if (of_hand.empty()) continue;
    const RankSum density = DensityRank(set, of_hand);
    density_all.sum += density.sum;
    density_all.count += density.count;
    row(set.hands()[h].name, of_hand, density);
  }
  if (set.hands().size() > 1) row("all", chosen, density_all);
}

}  // namespace

void AddContactMetricsCommand(CLI::App& app) {
  static ContactMetricsArgs ev;
  auto* evaluate = app.add_subcommand("contact-metrics", std::string(LearnHelp("contact-metrics")));
  std::string* evaluate_data = AddDataOption(evaluate);
  evaluate->add_option("--model", ev.model, "checkpoint (best.pt)")->required()->check(CLI::ExistingFile);
  evaluate->add_option("--dataset", ev.dataset, "data set from geomatch synth")->required();
  evaluate->add_option("--hands", ev.hands, "these hands only (a,b); default the model's hands in the data set");
  evaluate->add_option("--val-objects", ev.val_objects, "validation objects as given to train (default every fifth)");
  evaluate->add_option("--split", ev.split, "val | train | all")->capture_default_str()->check(CLI::IsMember({"val", "train", "all"}));
  evaluate->callback([evaluate_data] { RunContactMetrics(ev, ResolveDataRoot(*evaluate_data)); });
  evaluate->alias("evaluate");  // its name before contact-metrics
}

}  // namespace geomatch::app
