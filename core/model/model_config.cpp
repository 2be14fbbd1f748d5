#include "core/model/model_config.h"

#include "core/common/error.h"
#include "core/common/json_io.h"

namespace geomatch {

ModelConfig PresetConfig(const std::string& name) {
  ModelConfig c;
  c.preset = name;
  if (name == "paper") return c;
  if (name == "cpu") {
    // Measured on the 2-core machine: a quarter of the points and of the widths trains about
    // 30x faster per sample and still learns the contact maps of a few hands.
    c.object_points = 512;
    c.hand_points = 256;
    c.hidden = 64;
    c.embedding = 128;
    c.projection = 32;
    c.ar_hidden = 64;
    // Positives weighted (N - M) / M, so the M = 20 contact points of a keypoint weigh as much
    // as the other N - M points. The likelihood logits are cosines, within [-1, 1]; with the
    // paper's 500 at a small cloud the best constant answer lies beyond +1 and every embedding
    // collapses onto one direction (measured on 128 points: precision stuck at the positive
    // fraction, recall 1, top-1 error no better than random; balanced: top-1 error 0.64 x random).
    c.pos_weight_contact = c.pos_weight_ar = (512.0 - 20) / 20;
    // Measured on ds2 (5 hands, 10 objects, 2000 grasps), 10 epochs: with bare cosines the loss
    // fell 2% and validation precision stayed near 0; a learnt scale starting at 10 lets
    // P_F reach confident values.
    c.logit_scale = 10;
    // Also measured there: with coordinates in metres the embeddings hardly vary over an object
    // (the first layer's biases are 10x the positions) and neither loss term moved.
    c.input_scale = 20;
    c.lr = 1e-3;
    c.batch = 16;
    c.epochs = 30;
    return c;
  }
  throw Error("unknown model preset '" + name + "' (known: paper, cpu)");
}

nlohmann::json ToJson(const ModelConfig& c) {
  return {{"preset", c.preset},     {"object_points", c.object_points},
          {"hand_points", c.hand_points}, {"hidden", c.hidden},
          {"embedding", c.embedding}, {"projection", c.projection},
          {"ar_hidden", c.ar_hidden}, {"pos_weight_contact", c.pos_weight_contact},
          {"pos_weight_ar", c.pos_weight_ar}, {"logit_scale", c.logit_scale},
          {"input_scale", c.input_scale}, {"alpha", c.alpha},
          {"beta", c.beta},         {"lr", c.lr},
          {"beta1", c.beta1},       {"beta2", c.beta2},
          {"clip", c.clip},         {"batch", c.batch},
          {"epochs", c.epochs},     {"seed", c.seed},
          {"augment_sigma", c.augment_sigma}, {"augment_clip", c.augment_clip}};
}

ModelConfig ConfigFromJson(const nlohmann::json& j) {
  ModelConfig c;
  try {
    c.preset = j.at("preset").get<std::string>();
    c.object_points = JsonInteger<int>(j.at("object_points"));
    c.hand_points = JsonInteger<int>(j.at("hand_points"));
    c.hidden = JsonInteger<int>(j.at("hidden"));
    c.embedding = JsonInteger<int>(j.at("embedding"));
    c.projection = JsonInteger<int>(j.at("projection"));
    c.ar_hidden = JsonInteger<int>(j.at("ar_hidden"));
    c.pos_weight_contact = j.at("pos_weight_contact").get<double>();
    c.pos_weight_ar = j.at("pos_weight_ar").get<double>();
    c.logit_scale = j.at("logit_scale").get<double>();
    c.input_scale = j.at("input_scale").get<double>();
    c.alpha = j.at("alpha").get<double>();
    c.beta = j.at("beta").get<double>();
    c.lr = j.at("lr").get<double>();
    c.beta1 = j.at("beta1").get<double>();
    c.beta2 = j.at("beta2").get<double>();
    c.clip = j.at("clip").get<double>();
    c.batch = JsonInteger<int>(j.at("batch"));
    c.epochs = JsonInteger<int>(j.at("epochs"));
    c.seed = JsonInteger<uint64_t>(j.at("seed"));
    c.augment_sigma = j.at("augment_sigma").get<double>();
    c.augment_clip = j.at("augment_clip").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("bad model config: ") + e.what());
  }
  if (c.object_points < 16 || c.hand_points < 16 || c.hidden < 1 || c.embedding < 1 || c.projection < 1 ||
      c.ar_hidden < 1 || c.batch < 1) {
    throw Error("bad model config: sizes must be positive (and clouds at least 16 points)");
  }
  return c;
}

}  // namespace geomatch
