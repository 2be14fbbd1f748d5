#include "core/formats/contacts_file.h"

#include <cmath>

#include "core/common/error.h"
#include "core/common/sanity.h"
#include "core/common/json_io.h"

namespace geomatch {
namespace {

Eigen::Matrix<double, kNumKeypoints, 3> ReadRows(const std::filesystem::path& path, const nlohmann::json& j,
                                                 const std::string& key) {
  const nlohmann::json& rows = j[key];
  if (!rows.is_array() || rows.size() != kNumKeypoints) {
    ThrowFileError(path, "\"" + key + "\" must list " + std::to_string(kNumKeypoints) + " points, got " +
                             (rows.is_array() ? std::to_string(rows.size()) : std::string("no array")));
  }
  Eigen::Matrix<double, kNumKeypoints, 3> out;
  for (int i = 0; i < kNumKeypoints; ++i) {
    const nlohmann::json& row = rows[i];
    if (!row.is_array() || row.size() != 3) {
      ThrowFileError(path, key + "[" + std::to_string(i) + "] must be [x, y, z]");
    }
    for (int k = 0; k < 3; ++k) {
      if (!row[k].is_number()) ThrowFileError(path, key + "[" + std::to_string(i) + "] is not numeric");
      out(i, k) = row[k].get<double>();
    }
  }
  if (!out.allFinite()) ThrowFileError(path, "\"" + key + "\" has non-finite values");
  if (!SaneCoordinates(out)) {
    ThrowFileError(path, "\"" + key + "\" has values over " + std::to_string(int(kMaxCoordinate)) + " m");
  }
  return out;
}

}  // namespace

ContactSet ReadContacts(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  if (!j.is_object() || !j.contains("contacts")) ThrowFileError(path, "expected an object with \"contacts\"");
  ContactSet c;
  if (j.contains("hand") && j["hand"].is_string()) c.hand = j["hand"];
  if (j.contains("object") && j["object"].is_string()) c.object = j["object"];
  c.points = ReadRows(path, j, "contacts");
  if (j.contains("normals")) {
    c.normals = ReadRows(path, j, "normals");
    c.has_normals = true;
  }
  if (j.contains("flags")) {
    const nlohmann::json& f = j["flags"];
    if (!f.is_array() || f.size() != kNumKeypoints) {
      ThrowFileError(path, "\"flags\" must list " + std::to_string(kNumKeypoints) + " booleans");
    }
    for (int i = 0; i < kNumKeypoints; ++i) {
      if (!f[i].is_boolean()) ThrowFileError(path, "flags[" + std::to_string(i) + "] is not a boolean");
      c.flags[i] = f[i].get<bool>();
      c.weights[i] = c.flags[i] ? 1.0 : kNoContactWeight;
    }
  }
  if (j.contains("weights")) {
    const nlohmann::json& w = j["weights"];
    if (!w.is_array() || w.size() != kNumKeypoints) {
      ThrowFileError(path, "\"weights\" must list " + std::to_string(kNumKeypoints) + " numbers");
    }
    for (int i = 0; i < kNumKeypoints; ++i) {
      if (!w[i].is_number()) ThrowFileError(path, "weights[" + std::to_string(i) + "] is not a number");
      c.weights[i] = w[i].get<double>();
      if (!std::isfinite(c.weights[i]) || c.weights[i] < 0) {
        ThrowFileError(path, "weights[" + std::to_string(i) + "] must be finite and non-negative");
      }
    }
  }
  return c;
}

void WriteContacts(const std::filesystem::path& path, const ContactSet& c) {
  auto rows = [](const Eigen::Matrix<double, kNumKeypoints, 3>& m) {
    nlohmann::json out = nlohmann::json::array();
    for (int i = 0; i < kNumKeypoints; ++i) out.push_back({m(i, 0), m(i, 1), m(i, 2)});
    return out;
  };
  nlohmann::json j = {{"contacts", rows(c.points)}, {"flags", c.flags}, {"weights", c.weights}};
  if (!c.hand.empty()) j["hand"] = c.hand;
  if (!c.object.empty()) j["object"] = c.object;
  if (c.has_normals) j["normals"] = rows(c.normals);
  WriteJsonFileAtomically(path, j);
}

}  // namespace geomatch
