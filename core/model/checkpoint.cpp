#include "core/model/checkpoint.h"

#include <fstream>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/common/zip_check.h"

namespace geomatch {
namespace fs = std::filesystem;
namespace {

constexpr const char* kCheckpointFormat = "geomatch-model-1";

nlohmann::json HeaderToJson(const CheckpointHeader& h) {
  return {{"format", kCheckpointFormat},   {"config", ToJson(h.config)},   {"hands", h.hands},
          {"keypoint_hashes", h.keypoint_hashes}, {"dataset_id", h.dataset_id}, {"git_revision", h.git_revision},
          {"epoch", h.epoch},              {"best_val_loss", h.best_val_loss}};
}

}  // namespace

void SaveCheckpoint(const fs::path& path, GeoMatchNet& net, torch::optim::Adam* optimizer,
                    const CheckpointHeader& header) {
  torch::serialize::OutputArchive archive, model;
  net->save(model);
  archive.write("model", model);
  if (optimizer) {
    torch::serialize::OutputArchive opt;
    optimizer->save(opt);
    archive.write("optimizer", opt);
  }
  archive.write("header", c10::IValue(HeaderToJson(header).dump()));
  const fs::path tmp = path.string() + ".tmp";
  try {
    archive.save_to(tmp.string());
  } catch (const c10::Error& e) {
    fs::remove(tmp);
    ThrowFileError(path, "cannot write the checkpoint");
  }
  fs::rename(tmp, path);
}

CheckpointHeader ReadCheckpointHeader(const fs::path& path) {
  if (!fs::exists(path)) ThrowFileError(path, "checkpoint not found");
  // Every entry against the CRC-32 the archive records (LibTorch does not check them): altered
  // weight bytes are refused before anything is read.
  VerifyZipArchive(path, "corrupt or not a checkpoint");
  torch::serialize::InputArchive archive;
  c10::IValue value;
  try {
    archive.load_from(path.string());
    if (!archive.try_read("header", value) || !value.isString()) ThrowFileError(path, "is not a GeoMatch checkpoint");
  } catch (const c10::Error&) {
    ThrowFileError(path, "corrupt or not a checkpoint (cannot read it as a LibTorch archive)");
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(value.toStringRef());
  } catch (const nlohmann::json::exception&) {
    ThrowFileError(path, "has a corrupt header");
  }
  if (j.value("format", "") != kCheckpointFormat) ThrowFileError(path, "is not a " + std::string(kCheckpointFormat) + " checkpoint");
  CheckpointHeader h;
  try {
    h.config = ConfigFromJson(j.at("config"));
    h.hands = j.at("hands").get<std::vector<std::string>>();
    h.keypoint_hashes = j.at("keypoint_hashes").get<std::map<std::string, std::string>>();
    h.dataset_id = j.at("dataset_id").get<std::string>();
    h.git_revision = j.at("git_revision").get<std::string>();
    h.epoch = JsonInteger<int>(j.at("epoch"));
    h.best_val_loss = j.at("best_val_loss").get<double>();
  } catch (const std::exception& e) {
    ThrowFileError(path, std::string("has a bad header: ") + e.what());
  }
  return h;
}

void LoadCheckpoint(const fs::path& path, GeoMatchNet& net, torch::optim::Adam* optimizer) {
  nlohmann::json saved = ToJson(ReadCheckpointHeader(path).config), wanted = ToJson(net->config());
  saved.erase("epochs");
  wanted.erase("epochs");
  if (saved != wanted) ThrowFileError(path, "is a model with other settings: " + saved.dump());
  try {
    torch::serialize::InputArchive archive, model;
    archive.load_from(path.string(), net->parameters().front().device());
    archive.read("model", model);
    net->load(model);
    if (optimizer) {
      torch::serialize::InputArchive opt;
      if (archive.try_read("optimizer", opt)) optimizer->load(opt);
    }
  } catch (const c10::Error&) {
    ThrowFileError(path, "weights do not fit this model (corrupt file or other sizes)");
  }
}

}  // namespace geomatch
