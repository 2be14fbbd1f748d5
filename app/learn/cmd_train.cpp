// geomatch train: the GeoMatch network on a grasp data set (docs/PROTOCOL.md, "Training"), with
// progress, a loss curve and resumable checkpoints.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <optional>

#include "app/cli_util.h"
#include "app/command_table.h"
#include "app/learn/learn_commands.h"
#include "app/progress.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/model/checkpoint.h"
#include "core/model/training.h"
#include "render/plot.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

void WriteLossCurve(const fs::path& path, const std::vector<EpochMetrics>& history) {
  render::PlotSeries train{"train loss", {}, {}, Eigen::Vector4f(0.15f, 0.4f, 0.85f, 1), {}, {}};
  render::PlotSeries val{"validation loss", {}, {}, Eigen::Vector4f(0.9f, 0.4f, 0.1f, 1), {}, {}};
  for (const EpochMetrics& m : history) {
    train.x.push_back(m.epoch);
    train.y.push_back(m.train_loss);
    val.x.push_back(m.epoch);
    val.y.push_back(m.val_loss > 0 ? m.val_loss : NAN);
  }
  render::WritePng(path, render::LinePlot({train, val}, "GeoMatch training loss", "epoch"));
}

struct TrainArgs {
  std::string dataset, preset = "cpu", out, hands, val_objects, init;
  int epochs = 0, batch = 0, per_object = 0;
  std::optional<uint64_t> seed;
};

void RunTrain(const TrainArgs& a, const DataRoot& root) {
  PrepareOutput(a.out, /*is_folder=*/true);
  if (!a.init.empty()) ReadCheckpointHeader(a.init);  // a corrupt or foreign --init fails before any loading
  ModelConfig config = PresetConfig(a.preset);
  if (a.epochs > 0) config.epochs = a.epochs;
  if (a.batch > 0) config.batch = a.batch;
  if (a.seed) config.seed = *a.seed;
  const GraspDataset dataset = GraspDataset::Open(a.dataset);
  std::cerr << "train: loading " << a.dataset << " (labels, graphs)\n";
  const TrainingSet set(dataset, root, config, SplitList(a.hands));
  TrainOptions o;
  o.out = a.out;
  SplitByObject(set, SplitList(a.val_objects), &o.train, &o.val);
  if (a.per_object > 0) {  // as if only that much data existed: validation too
    LimitPerObject(set, a.per_object, &o.train);
    LimitPerObject(set, a.per_object, &o.val);
  }
  o.init = a.init;
  std::string hands;
  for (const NetHand& h : set.hands()) hands += (hands.empty() ? "" : ", ") + h.name;
  std::cerr << "train: contact labels of " << set.cached_label_hands() << " of " << set.hands().size()
            << " hand(s) from the cache in " << (fs::path(a.dataset) / "labels").string() << ", the rest computed\n";
  std::cerr << "train: " << o.train.size() << " training and " << o.val.size() << " validation grasps, hands " << hands
            << ", " << set.objects().size() << " objects; preset " << config.preset << ", " << config.epochs
            << " epochs of batch " << config.batch << "\n";
  const int batches = static_cast<int>((o.train.size() + config.batch - 1) / config.batch);
  Progress progress("train", config.epochs * batches, "batches");
  std::vector<EpochMetrics> history;
  o.on_batch = [&](int epoch, int b, int, double loss) {
    char detail[64];
    std::snprintf(detail, sizeof detail, "epoch %d, loss %.4f", epoch + 1, loss);
    progress.Update(epoch * batches + b, detail);
  };
  o.on_epoch = [&](const EpochMetrics& m) {
    history.push_back(m);
    std::fprintf(stderr,
                 "epoch %3d  train %.4f  val %.4f  precision %.3f  recall %.3f  top-1 %.1f mm (random %.1f mm)  "
                 "rank %.3f  AR top-1 %.1f mm, rank %.3f  %.1f s\n",
                 m.epoch, m.train_loss, m.val_loss, m.precision, m.recall, 1000 * m.top1_error,
                 1000 * m.random_top1_error, m.rank, 1000 * m.ar_top1_error, m.ar_rank, m.seconds);
  };
  const auto all = Train(config, set, o);
  WriteLossCurve(fs::path(a.out) / "loss.png", all);
  std::cout << "trained " << all.size() << " epochs -> " << (fs::path(a.out) / "best.pt").string() << " (log.csv, loss.png)\n";
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  static TrainArgs t;
  auto* train = app.add_subcommand("train", std::string(LearnHelp("train")));
  std::string* train_data = AddDataOption(train);
  train->add_option("--dataset", t.dataset, "data set from geomatch synth")->required();
  train->add_option("--preset", t.preset, "paper | cpu")->capture_default_str();
  train->add_option("--hands", t.hands, "train on these hands only (a,b,c)");
  train->add_option("--val-objects", t.val_objects, "validation objects (a,b); default every fifth object");
  train->add_option("--epochs", t.epochs, "epochs (default: the preset's)")->check(CLI::Range(1, 100000));
  train->add_option("--batch", t.batch, "batch size (default: the preset's)")->check(CLI::Range(1, 65536));
  train->add_option("--seed", t.seed, "seed of the weights, shuffles and augmentation (default: the preset's, 42)");
  train->add_option("--per-object", t.per_object, "use the first N grasps of each hand and object only (training and validation)");
  train->add_option("--init", t.init, "start from this checkpoint's weights (fine-tuning; same preset)")
      ->check(CLI::ExistingFile);
  train->add_option("-o,--out", t.out, "run folder: last.pt, best.pt, log.csv, loss.png")->required();
  train->callback([train_data] { RunTrain(t, ResolveDataRoot(*train_data)); });

}

}  // namespace geomatch::app
