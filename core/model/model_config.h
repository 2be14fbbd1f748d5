#pragma once
// GeoMatch network and training settings (docs/PROTOCOL.md, "Network"), free of LibTorch so any part
// of the project can read and write them. Presets: "paper" (the paper's sizes) and "cpu" (a
// smaller model that trains usefully on two CPU cores in minutes).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace geomatch {

struct ModelConfig {
  std::string preset = "paper";
  int object_points = 2048;  // sampled from the data set's object cloud (a prefix of it)
  int hand_points = 1000;    // hand cloud at rest
  int hidden = 256;          // GCN width
  int embedding = 512;       // GCN output
  int projection = 64;       // AR projections (no bias)
  int ar_hidden = 256;       // AR MLP width (3 hidden layers)
  double pos_weight_contact = 500, pos_weight_ar = 200;
  // P_F logits are s * cosine with s learnt from this start. The paper uses the bare cosine
  // (s = 1), which bounds every contact probability to sigmoid(+-1) = 0.27..0.73.
  double logit_scale = 1;
  // Coordinates enter the network (GCN inputs, AR relative positions) multiplied by this. In
  // metres an object spans about +-0.05, so the first layer's biases swamp the positions.
  double input_scale = 1;
  double alpha = 0.5, beta = 0.5;
  // training
  double lr = 1e-4, beta1 = 0.9, beta2 = 0.99, clip = 1.0;
  int batch = 64, epochs = 200;
  uint64_t seed = 42;
  double augment_sigma = 0.03, augment_clip = 0.1;  // rad
};

// Throws geomatch::Error for an unknown name ("paper", "cpu").
ModelConfig PresetConfig(const std::string& name);
nlohmann::json ToJson(const ModelConfig& c);
ModelConfig ConfigFromJson(const nlohmann::json& j);

}  // namespace geomatch
