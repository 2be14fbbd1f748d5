// The GeoMatch network, its loss, checkpoints and a short real training run, on a small data set
// of the bundled hands and objects.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/common/rng.h"
#include "core/common/zip_check.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/surface_sampler.h"
#include "core/geometry/point_cloud_io.h"
#include "core/hand/kinematics.h"
#include "core/ik/ik_solver.h"
#include "core/model/predict.h"
#include "core/model/training.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

ModelConfig Tiny() {
  ModelConfig c = PresetConfig("cpu");
  c.preset = "test";
  c.object_points = 128;
  c.hand_points = 64;
  c.hidden = 16;
  c.embedding = 32;
  c.projection = 8;
  c.ar_hidden = 16;
  c.batch = 8;
  c.epochs = 2;
  c.lr = 1e-2;
  // Balanced positives at this cloud size, (N - M) / M, as the cpu preset (model_config.cpp).
  c.pos_weight_contact = c.pos_weight_ar = (128.0 - 20) / 20;
  return c;
}

// A data set whose grasps come at each object from one side (+x, jittered): where the contacts
// are is learnable from the geometry, so a trained model must beat random guesses on held-out
// grasps of the same objects.
void MakeDataset(const std::filesystem::path& dir, int per_object) {
  Manifest m;
  m.generator = {{"method", "test"}};
  const std::vector<std::string> hands = {"gripper2", "gripper3"}, objects = {"box", "sphere", "cylinder", "torus"};
  std::vector<HandModel> models;
  for (const std::string& h : hands) {
    models.push_back(LoadHand(h, std::nullopt));
    ManifestHand mh;
    mh.dof = models.back().NumDof();
    for (int d = 0; d < mh.dof; ++d) mh.joints.push_back(models.back().joints()[models.back().DofJoint(d)].name);
    mh.keypoints = ReadJsonFile(*DefaultKeypointFile(models.back()));
    mh.keypoints_hash = HashText(mh.keypoints.dump());
    m.hands[h] = mh;
  }
  for (const std::string& o : objects) m.objects[o] = {"clouds/" + o + ".ply", 2048, o};
  UpdateManifest(dir, m);
  std::filesystem::create_directories(dir / "clouds");
  Rng rng(3);
  for (size_t h = 0; h < hands.size(); ++h) {
    const IkSolver solver(models[h], LoadKeypoints(*DefaultKeypointFile(models[h]), models[h]));
    RecordWriter writer(DatasetGraspsPath(dir, hands[h]));
    for (const std::string& o : objects) {
      const TriMesh mesh = LoadMesh(ResolveObject(o, std::nullopt));
      if (h == 0) WritePointCloud(dir / ("clouds/" + o + ".ply"), SampleSurface(mesh, 2048, 7).cloud);
      const SurfaceDistance surface(mesh);
      for (int k = 0; k < per_object; ++k) {
        const Eigen::Vector3d side = Eigen::Vector3d(1, 0.3 * rng.Normal(), 0.3 * rng.Normal()).normalized();
        GraspRecord r;
        r.hand = hands[h];
        r.object = o;
        r.attempt = k;
        r.kept = true;
        r.q = solver.FacingPose(surface, Eigen::Vector3d::Zero(), 0.5 * side, 0.3 * rng.Normal());
        writer.Append(r);
      }
    }
  }
}

struct Fixture {
  Fixture() { MakeDataset(dir.path(), 12); }
  TempDir dir;
};

// One data set and one training set for the suite: both are read-only, and tests write only
// into folders of their own below the data set's.
const Fixture& Shared() {
  static const Fixture f;
  return f;
}
const TrainingSet& SharedSet() {
  static const TrainingSet set(GraspDataset::Open(Shared().dir.path()), std::nullopt, Tiny());
  return set;
}

TEST(GeoMatchNet, ShapesOfEveryOutput) {
  const ModelConfig c = Tiny();
  const TrainingSet& set = SharedSet();
  EXPECT_EQ(set.samples().size(), 96u);
  EXPECT_EQ(set.hands().size(), 2u);
  EXPECT_EQ(set.objects().size(), 4u);
  torch::manual_seed(1);
  GeoMatchNet net(c);
  const GraphBatch batch = set.Batch({0, 1, 50}, false, nullptr);
  EXPECT_EQ(batch.object_adj.sizes(), (std::vector<int64_t>{3 * 128, 3 * 128}));
  EXPECT_TRUE(batch.object_adj.is_sparse());
  const auto e = net->Encode(batch);
  EXPECT_EQ(e.object.sizes(), (std::vector<int64_t>{3, 128, 32}));
  EXPECT_EQ(e.hand.sizes(), (std::vector<int64_t>{3, 64, 32}));
  EXPECT_EQ(e.likelihood.sizes(), (std::vector<int64_t>{3, 128, 6}));
  EXPECT_EQ(e.hand_proj.sizes(), (std::vector<int64_t>{3, 6, 8}));
  // Unit embeddings: the likelihood logits are the learnt scale (starting at the config's) times
  // the cosines between object vertices and the hand's keypoint vertices.
  EXPECT_NEAR(e.object.norm(2, 2).mean().item<double>(), 1.0, 1e-5);
  const double scale = net->named_parameters()["log_logit_scale"].exp().item<double>();
  EXPECT_NEAR(scale, c.logit_scale, 1e-4);
  const torch::Tensor at_keypoints =
      torch::gather(e.hand, 1, batch.keypoints.unsqueeze(2).expand({-1, -1, e.hand.size(2)}));
  const torch::Tensor cosines = torch::bmm(e.object, at_keypoints.transpose(1, 2));
  EXPECT_LE(cosines.abs().max().item<double>(), 1.0 + 1e-5);
  EXPECT_LT((e.likelihood - scale * cosines).abs().max().item<double>(), 1e-4);
  const auto out = net->Forward(batch);
  ASSERT_EQ(out.ar.size(), 5u);
  for (const auto& a : out.ar) EXPECT_EQ(a.sizes(), (std::vector<int64_t>{3, 128}));
  EXPECT_THROW(net->ArLogits(e, batch.object_x, 0, torch::zeros({3, 0, 3})), Error);
}

// An untrained tiny net, a hand and an object of the shared set, three ranks and their plain
// (paper) decoding: what the decoding options are compared against.
struct Decoding {
  Decoding() : net((torch::manual_seed(3), Tiny())), plain(PredictContacts(net, hand, object, ranks)) {}
  GeoMatchNet net;
  const NetHand& hand = SharedSet().hands()[1];
  const NetObject& object = SharedSet().objects()[0];
  const std::vector<int> ranks = {0, 5, 40};
  Prediction plain;
};

// The reach test changes only which vertex an AR step takes: with a reach of 3 cm every contact
// lies within it of every earlier one; with a band nothing meets, each step falls back to the plain
// arg-max, which is what decoding without a reach table gives.
TEST(GeoMatchNet, PredictionKeepsContactsWithinTheHandsReach) {
  Decoding d;
  auto& [net, hand, object, ranks, plain] = d;
  KeypointReach band;
  band.min_m.setZero();  // a contact can always join an earlier one: never an empty choice
  band.max_m.setConstant(0.03);
  PredictOptions options;
  options.reach = &band;
  options.reach_slack = 0.001;
  options.reach_from_probability = 0;  // an untrained net is sure of nothing: every contact counts
  const Prediction kept = PredictContacts(net, hand, object, ranks, options);
  ASSERT_EQ(kept.grasps.size(), ranks.size());
  int moved = 0;
  for (size_t g = 0; g < ranks.size(); ++g) {
    const PredictedGrasp& p = kept.grasps[g];
    EXPECT_EQ(p.vertex[0], plain.grasps[g].vertex[0]);
    EXPECT_EQ(p.reach_fallbacks, 0);
    for (int k = 1; k < kNumKeypoints; ++k) {
      moved += p.vertex[k] != plain.grasps[g].vertex[k];
      for (int j = 0; j < k; ++j) {
        const double d = (p.contacts.row(k) - p.contacts.row(j)).norm();
        EXPECT_TRUE(band.Admits(j, k, d, 0.001)) << "grasp " << g << ": contacts " << j << ", " << k << " " << d << " m apart";
      }
      EXPECT_FLOAT_EQ(p.probability[k], p.marginals[k - 1][p.vertex[k]]);
    }
  }
  EXPECT_GT(moved, 0) << "the band never changed a contact: the test shows nothing";
  // Contacts below the probability asked for constrain nothing.
  options.reach_from_probability = 1.01;
  const Prediction unconstrained = PredictContacts(net, hand, object, ranks, options);
  for (size_t g = 0; g < ranks.size(); ++g) EXPECT_EQ(unconstrained.grasps[g].vertex, plain.grasps[g].vertex);
  options.reach_from_probability = 0;
  band.min_m.setConstant(5.0);
  band.max_m.setConstant(6.0);
  const Prediction fallback = PredictContacts(net, hand, object, ranks, options);
  for (size_t g = 0; g < ranks.size(); ++g) {
    EXPECT_EQ(fallback.grasps[g].reach_fallbacks, kNumKeypoints - 1);
    EXPECT_EQ(fallback.grasps[g].vertex, plain.grasps[g].vertex);
  }
}

// The spread score moves the AR steps' choices, never keypoint 0 or the network's own numbers:
// a heavy weight puts the contacts around the object (the mean unit vector from the centroid is
// shorter than the plain arg-max chains'), and the probabilities stay the chosen marginals.
TEST(GeoMatchNet, SpreadDecodingPutsTheContactsAroundTheObject) {
  Decoding d;
  auto& [net, hand, object, ranks, plain] = d;
  const Eigen::RowVector3d centre = object.points.colwise().mean();
  const auto one_sided = [&](const PredictedGrasp& g) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (int v : g.vertex) sum += (object.points.row(v) - centre).normalized();
    return sum.norm() / kNumKeypoints;
  };
  PredictOptions options;
  options.spread = 50;
  const Prediction spread = PredictContacts(net, hand, object, ranks, options);
  double plain_sum = 0, spread_sum = 0;
  for (size_t g = 0; g < ranks.size(); ++g) {
    const PredictedGrasp& s = spread.grasps[g];
    EXPECT_EQ(s.vertex[0], plain.grasps[g].vertex[0]);
    for (int k = 1; k < kNumKeypoints; ++k) EXPECT_FLOAT_EQ(s.probability[k], s.marginals[k - 1][s.vertex[k]]);
    EXPECT_LT(one_sided(s), 0.35) << "rank " << ranks[g];
    plain_sum += one_sided(plain.grasps[g]);
    spread_sum += one_sided(s);
  }
  EXPECT_LT(spread_sum, plain_sum);
  options.spread = 0;  // weight 0 is the paper's decoding, chain for chain
  const Prediction none = PredictContacts(net, hand, object, ranks, options);
  for (size_t g = 0; g < ranks.size(); ++g) EXPECT_EQ(none.grasps[g].vertex, plain.grasps[g].vertex);
  options.spread = std::nan("");
  EXPECT_THROW(PredictContacts(net, hand, object, ranks, options), Error);
}

// Candidate chains: per rank, chain 0 is the arg-max chain; the others share keypoint 0 and take
// each AR step from that step's `sample_top` most likely vertices (all by default); a seed
// repeats them.
TEST(GeoMatchNet, CandidateChainsStartWithTheArgMaxAndSampleAmongTheLikeliest) {
  Decoding d;
  auto& [net, hand, object, ranks, plain] = d;
  PredictOptions options;
  options.candidates = 6;
  options.sample_top = 4;
  options.seed = 9;
  const Prediction p = PredictContacts(net, hand, object, ranks, options);
  ASSERT_EQ(p.grasps.size(), ranks.size() * 6);
  int differ = 0;
  for (size_t i = 0; i < p.grasps.size(); ++i) {
    const PredictedGrasp& g = p.grasps[i];
    const PredictedGrasp& argmax = plain.grasps[i / 6];
    EXPECT_EQ(g.rank, ranks[i / 6]);
    EXPECT_EQ(g.candidate, static_cast<int>(i % 6));
    EXPECT_EQ(g.vertex[0], argmax.vertex[0]);
    if (g.candidate == 0) {
      EXPECT_EQ(g.vertex, argmax.vertex);
      continue;
    }
    differ += g.vertex != argmax.vertex;
    for (int k = 1; k < kNumKeypoints; ++k) {
      // The chosen vertex is among the 4 most likely of its step (ties aside).
      const Eigen::VectorXf& m = g.marginals[k - 1];
      const int above = static_cast<int>((m.array() > m[g.vertex[k]]).count());
      EXPECT_LT(above, 4) << "chain " << i << " step " << k;
      EXPECT_FLOAT_EQ(g.probability[k], m[g.vertex[k]]);
    }
  }
  EXPECT_GT(differ, 0) << "no sampled chain left the arg-max: the test shows nothing";
  const Prediction again = PredictContacts(net, hand, object, ranks, options);
  for (size_t i = 0; i < p.grasps.size(); ++i) EXPECT_EQ(again.grasps[i].vertex, p.grasps[i].vertex);
  // By default the draw is over all vertices: with enough chains some step leaves the 4 likeliest.
  options.sample_top = 0;
  options.candidates = 32;
  int beyond = 0;
  for (const PredictedGrasp& g : PredictContacts(net, hand, object, ranks, options).grasps) {
    for (int k = 1; k < kNumKeypoints; ++k) {
      const Eigen::VectorXf& m = g.marginals[k - 1];
      beyond += (m.array() > m[g.vertex[k]]).count() >= 4;
    }
  }
  EXPECT_GT(beyond, 0);
  // With sample_first, chain 0 draws too (keypoint 0 stays the rank's vertex): over a few seeds
  // some rank's only chain leaves the arg-max.
  options.candidates = 1;
  options.sample_first = true;
  int first_differs = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    options.seed = seed;
    const Prediction sampled = PredictContacts(net, hand, object, ranks, options);
    for (size_t g = 0; g < ranks.size(); ++g) {
      EXPECT_EQ(sampled.grasps[g].vertex[0], plain.grasps[g].vertex[0]);  // keypoint 0 is the rank's vertex
      first_differs += sampled.grasps[g].vertex != plain.grasps[g].vertex;
    }
  }
  EXPECT_GT(first_differs, 0);
  options.candidates = 0;
  EXPECT_THROW(PredictContacts(net, hand, object, ranks, options), Error);
}

// ArLogits never builds the module's input; its result must be the module applied to the
// concatenation the paper describes, for batched samples and for several contact sets against
// one encoded object (inference).
TEST(GeoMatchNet, PoseStepChainsGroupEachRanksCandidatesAndWeighUnflaggedContactsLess) {
  Prediction p;
  for (int g = 0; g < 4; ++g) {
    PredictedGrasp grasp;
    grasp.contacts.setConstant(g);
    grasp.flag[g] = true;
    p.grasps.push_back(grasp);
  }
  const auto grasps = PoseStepChains(p, 2, 0.3);
  ASSERT_EQ(grasps.size(), 2u);
  ASSERT_EQ(grasps[1].size(), 2u);
  EXPECT_EQ(grasps[1][1].contacts(0, 0), 3);  // rank 1, candidate 1: grasp 3
  EXPECT_EQ(grasps[1][1].weights[3], 1.0);
  EXPECT_EQ(grasps[1][1].weights[0], 0.3);
  EXPECT_THROW(PoseStepChains(p, 3, 0.3), Error);
}

TEST(GeoMatchNet, ArModulesMatchTheMlpOnTheConcatenatedInput) {
  const ModelConfig c = Tiny();
  const TrainingSet& set = SharedSet();
  torch::manual_seed(4);
  GeoMatchNet net(c);
  torch::NoGradGuard no_grad;
  const GraphBatch batch = set.Batch({3, 20, 61}, false, nullptr);
  const auto e = net->Encode(batch);
  const torch::Tensor previous = torch::randn({3, 5, 3}) * 0.05;
  auto reference = [&](int64_t s, int k, const torch::Tensor& contacts) {
    const int64_t n = batch.object_x.size(1);
    std::vector<torch::Tensor> parts = {e.object_proj[s], e.hand_proj[s][k].unsqueeze(0).expand({n, -1})};
    for (int j = 0; j < k; ++j) parts.push_back((batch.object_x[s] - contacts[j].unsqueeze(0)) * c.input_scale);
    auto module = net->named_children()["ar" + std::to_string(k)]->as<torch::nn::SequentialImpl>();
    return module->forward(torch::cat(parts, 1)).squeeze(1);
  };
  for (int k = 1; k < kNumKeypoints; ++k) {
    const torch::Tensor batched = net->ArLogits(e, batch.object_x, k, previous.narrow(1, 0, k));
    ASSERT_EQ(batched.sizes(), (std::vector<int64_t>{3, c.object_points}));
    for (int64_t s = 0; s < 3; ++s) {
      EXPECT_LT((batched[s] - reference(s, k, previous[s])).abs().max().item<double>(), 1e-4) << "module " << k;
    }
    // Sample 1's object and hand against all three contact sets.
    GeoMatchNetImpl::Encoded one;
    one.object_proj = e.object_proj.narrow(0, 1, 1);
    one.hand_proj = e.hand_proj.narrow(0, 1, 1);
    const torch::Tensor shared = net->ArLogits(one, batch.object_x.narrow(0, 1, 1), k, previous.narrow(1, 0, k));
    for (int64_t g = 0; g < 3; ++g) {
      EXPECT_LT((shared[g] - reference(1, k, previous[g])).abs().max().item<double>(), 1e-4) << "module " << k;
    }
  }
}

TEST(GeoMatchNet, LossMatchesAHandComputedCase) {
  ModelConfig c = Tiny();
  c.pos_weight_contact = 500;
  c.pos_weight_ar = 200;
  // One sample, two vertices; logits and labels chosen by hand.
  GraphBatch batch;
  batch.labels = torch::zeros({1, 2, 6});
  batch.labels[0][0][0] = 1;  // vertex 0 is keypoint 0's contact
  batch.labels[0][1][3] = 1;  // vertex 1 is keypoint 3's
  GeoMatchNetImpl::Output out;
  out.likelihood = torch::zeros({1, 2, 6});
  out.likelihood[0][0][0] = 2.0;
  for (int k = 1; k < 6; ++k) out.ar.push_back(torch::full({1, 2}, -1.0));
  const LossTerms loss = GeoMatchLoss(out, batch, c);
  auto bce = [](double x, double y, double pw) {
    const double s = 1 / (1 + std::exp(-x));
    return -(pw * y * std::log(s) + (1 - y) * std::log(1 - s));
  };
  // P_F: 12 entries, one positive at logit 2, one positive at 0, ten negatives at 0.
  const double contact = (bce(2, 1, 500) + bce(0, 1, 500) + 10 * bce(0, 0, 500)) / 12;
  // AR: modules 1..5, two vertices each at logit -1; only module 3 has a positive.
  const double ar = (4 * 2 * bce(-1, 0, 200) / 2 + (bce(-1, 1, 200) + bce(-1, 0, 200)) / 2) / 5;
  EXPECT_NEAR(loss.contact.item<double>(), contact, 1e-4);
  EXPECT_NEAR(loss.ar.item<double>(), ar, 1e-4);
  EXPECT_NEAR(loss.total.item<double>(), 0.5 * contact + 0.5 * ar, 1e-4);
}

TEST(GeoMatchNet, GradientsReachEveryParameter) {
  const ModelConfig c = Tiny();
  const TrainingSet& set = SharedSet();
  torch::manual_seed(2);
  GeoMatchNet net(c);
  Rng rng(1);
  const GraphBatch batch = set.Batch({0, 13, 40, 77}, true, &rng);
  GeoMatchLoss(net->Forward(batch), batch, c).total.backward();
  int checked = 0;
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key() << " gets no gradient";
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(GeoMatchNet, CheckpointsRoundTripAndBadFilesAreRefused) {
  const Fixture& f = Shared();
  const ModelConfig c = Tiny();
  const TrainingSet& set = SharedSet();
  torch::manual_seed(3);
  GeoMatchNet net(c);
  CheckpointHeader header;
  header.config = c;
  header.hands = {"gripper2", "gripper3"};
  header.keypoint_hashes = {{"gripper2", set.hands()[0].keypoints_hash}, {"gripper3", set.hands()[1].keypoints_hash}};
  header.dataset_id = set.dataset_id();
  header.epoch = 7;
  const auto path = f.dir / "model.pt";
  SaveCheckpoint(path, net, nullptr, header);
  const CheckpointHeader read = ReadCheckpointHeader(path);
  EXPECT_EQ(read.epoch, 7);
  EXPECT_EQ(read.hands, header.hands);
  EXPECT_EQ(ToJson(read.config), ToJson(c));
  torch::manual_seed(99);
  GeoMatchNet other(read.config);
  LoadCheckpoint(path, other);
  const GraphBatch batch = set.Batch({5, 60}, false, nullptr);
  net->eval();
  other->eval();
  EXPECT_TRUE(torch::equal(net->Forward(batch).likelihood, other->Forward(batch).likelihood));
  // Corrupt, foreign and missing files.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(f.dir / "cut.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(ReadCheckpointHeader(f.dir / "cut.pt"), Error);
  std::ofstream(f.dir / "text.pt") << "not a checkpoint";
  EXPECT_THROW(ReadCheckpointHeader(f.dir / "text.pt"), Error);
  // One weight byte changed inside a well-formed archive: the entry's CRC-32 no longer matches.
  // The byte is the first of the largest entry's data (a weight tensor), found through its local
  // header (30 bytes, then the name and the extra field, whose lengths are at 26 and 28).
  const std::vector<ZipEntryCheck> entries = VerifyZipArchive(path);
  const auto largest = std::max_element(entries.begin(), entries.end(), [](auto& a, auto& b) { return a.size < b.size; });
  const size_t local = bytes.find(largest->name) - 30;
  ASSERT_EQ(bytes.substr(local, 4), std::string("PK\x03\x04", 4));
  auto u16 = [&](size_t at) { return static_cast<unsigned char>(bytes[at]) | static_cast<unsigned char>(bytes[at + 1]) << 8; };
  std::string flipped = bytes;
  const size_t data = local + 30 + u16(local + 26) + u16(local + 28);
  ASSERT_LT(data, bytes.size());
  flipped[data] = static_cast<char>(flipped[data] ^ 0x10);
  std::ofstream(f.dir / "flipped.pt", std::ios::binary) << flipped;
  try {
    GeoMatchNet victim(c);
    LoadCheckpoint(f.dir / "flipped.pt", victim);
    ADD_FAILURE() << "a checkpoint with an altered weight byte loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("flipped.pt: corrupt or not a checkpoint: entry '"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fails its CRC-32 check"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadCheckpointHeader(f.dir / "none.pt"), Error);
  ModelConfig wider = c;
  wider.hidden = 24;
  GeoMatchNet mismatched(wider);
  EXPECT_THROW(LoadCheckpoint(path, mismatched), Error);
}

TEST(GeoMatchNet, TrainingLearnsContactsBetterThanRandomAndResumesExactly) {
  const Fixture& f = Shared();
  ModelConfig c = Tiny();
  c.epochs = 8;
  const TrainingSet& set = SharedSet();  // the epoch count does not change the samples
  // Held-out grasps: every fourth of each object and hand.
  std::vector<int> train, val;
  for (int i = 0; i < static_cast<int>(set.samples().size()); ++i) (i % 4 == 3 ? val : train).push_back(i);
  TrainOptions o;
  o.out = f.dir / "run";
  o.train = train;
  o.val = val;
  const auto history = Train(c, set, o);
  ASSERT_EQ(history.size(), 8u);
  EXPECT_LT(history.back().train_loss, 0.9 * history.front().train_loss);
  EXPECT_LT(history.back().val_loss, history.front().val_loss);
  EXPECT_LT(history.back().top1_error, 0.8 * history.back().random_top1_error)
      << "top-1 " << history.back().top1_error << " m vs random " << history.back().random_top1_error << " m";
  // The true contacts rank above most vertices, under P_F and under the AR modules (0.5: chance).
  EXPECT_LT(history.back().rank, 0.25);
  EXPECT_LT(history.back().ar_rank, 0.25);
  EXPECT_LT(history.back().ar_top1_error, 0.8 * history.back().random_top1_error);
  for (const EpochMetrics& m : history) {
    EXPECT_GE(m.rank, 0);
    EXPECT_GE(m.ar_rank, 0);
  }
  EXPECT_TRUE(std::filesystem::exists(o.out / "best.pt"));
  EXPECT_TRUE(std::filesystem::exists(o.out / "log.csv"));
  EXPECT_EQ(ReadCheckpointHeader(o.out / "last.pt").epoch, 8);

  // Same seed, stopped after 5 epochs and resumed to 8: the same losses as in one go.
  TrainOptions part = o;
  part.out = f.dir / "parts";
  ModelConfig five = c;
  five.epochs = 5;
  Train(five, set, part);
  const auto resumed = Train(c, set, part);
  ASSERT_EQ(resumed.size(), 8u);
  for (size_t e = 0; e < 8; ++e) {
    EXPECT_NEAR(resumed[e].train_loss, history[e].train_loss, 1e-4 * history[e].train_loss) << "epoch " << e + 1;
  }
  // Other settings cannot continue that run.
  ModelConfig other = c;
  other.lr = 5e-3;
  EXPECT_THROW(Train(other, set, part), Error);
}

// Fine-tuning (the new-hand experiment): a run started from a trained model's weights begins
// where that model ended, not where a fresh one begins; a model of other sizes is refused.
TEST(GeoMatchNet, FineTuningStartsFromTheGivenWeightsOnAFewGraspsPerObject) {
  const Fixture& f = Shared();
  const TrainingSet& set = SharedSet();
  std::vector<int> all(set.samples().size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<int> few = all;
  LimitPerObject(set, 3, &few);
  ASSERT_EQ(few.size(), 2u * 4u * 3u);  // 2 hands x 4 objects x 3
  std::map<std::pair<int, int>, int> count;
  for (int i : few) ++count[{set.samples()[i].hand, set.samples()[i].object}];
  for (const auto& [key, n] : count) EXPECT_EQ(n, 3);
  EXPECT_EQ(few.front(), 0);  // the first grasps, in data-set order

  ModelConfig c = Tiny();
  c.epochs = 6;
  TrainOptions base;
  base.out = f.dir / "finetune-base";
  base.train = all;
  const auto trained = Train(c, set, base);
  ModelConfig one = c;
  one.epochs = 1;
  TrainOptions fresh;
  fresh.out = f.dir / "finetune-fresh";
  fresh.train = few;
  const double fresh_loss = Train(one, set, fresh).front().train_loss;
  TrainOptions tuned = fresh;
  tuned.out = f.dir / "finetune-tuned";
  tuned.init = base.out / "last.pt";
  const double tuned_loss = Train(one, set, tuned).front().train_loss;
  EXPECT_LT(tuned_loss, fresh_loss - 0.5 * (trained.front().train_loss - trained.back().train_loss))
      << "fine-tuned " << tuned_loss << " vs fresh " << fresh_loss;
  ModelConfig wider = one;
  wider.hidden = 24;
  TrainOptions refused = tuned;
  refused.out = f.dir / "finetune-refused";
  EXPECT_THROW(Train(wider, set, refused), Error);
}

}  // namespace
}  // namespace geomatch
