#include "core/formats/likelihood_maps_file.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/json_io.h"

namespace geomatch {
namespace {

namespace fs = std::filesystem;
constexpr size_t kKeypoints = 6;

bool AllFinite(const std::vector<float>& v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

void Validate(const fs::path& path, const LikelihoodMaps& m) {
  const size_t n = static_cast<size_t>(m.points.rows());
  if (n == 0) ThrowFileError(path, "has no cloud points");
  if (!m.points.allFinite()) ThrowFileError(path, "has non-finite cloud points");
  if (m.likelihood.size() != kKeypoints) ThrowFileError(path, "needs 6 likelihood maps");
  for (const auto& l : m.likelihood) {
    if (l.size() != n) ThrowFileError(path, "a likelihood map does not have one value per point");
    if (!AllFinite(l)) ThrowFileError(path, "a likelihood map has non-finite values");
  }
  for (const MapsGrasp& g : m.grasps) {
    if (g.marginals.size() != kKeypoints - 1) ThrowFileError(path, "a grasp needs 5 AR marginals");
    for (const auto& marginal : g.marginals) {
      if (marginal.size() != n) ThrowFileError(path, "an AR marginal does not have one value per point");
      if (!AllFinite(marginal)) ThrowFileError(path, "an AR marginal has non-finite values");
    }
    for (int v : g.vertex) {
      if (v < 0 || static_cast<size_t>(v) >= n) ThrowFileError(path, "a chosen vertex is outside the cloud");
    }
  }
}

}  // namespace

LikelihoodMaps ReadLikelihoodMaps(const fs::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  LikelihoodMaps m;
  try {
    m.hand = j.value("hand", "");
    m.object = j.value("object", "");
    const auto& p = j.at("points");
    m.points.resize(static_cast<Eigen::Index>(p.size()), 3);
    for (size_t v = 0; v < p.size(); ++v) {
      if (p[v].size() != 3) throw std::runtime_error("a point is not [x, y, z]");
      for (int k = 0; k < 3; ++k) m.points(static_cast<Eigen::Index>(v), k) = p[v].at(k).get<double>();
    }
    for (const auto& map : j.at("likelihood")) m.likelihood.push_back(JsonFloats(map));
    for (const auto& g : j.at("grasps")) {
      MapsGrasp s;
      s.rank = JsonInteger<int>(g.at("rank"));
      const auto v = JsonIntegers<int>(g.at("vertices"));
      if (v.size() != kKeypoints) throw std::runtime_error("a grasp needs 6 vertices");
      std::copy(v.begin(), v.end(), s.vertex.begin());
      for (const auto& marginal : g.at("marginals")) s.marginals.push_back(JsonFloats(marginal));
      s.q = g.at("q").get<std::vector<double>>();
      m.grasps.push_back(std::move(s));
    }
  } catch (const std::exception& e) {
    ThrowFileError(path, std::string("not a likelihood-maps file from geomatch predict --maps (") + e.what() + ")");
  }
  Validate(path, m);
  return m;
}

void WriteLikelihoodMaps(const fs::path& path, const LikelihoodMaps& m) {
  Validate(path, m);
  nlohmann::json j = {{"hand", m.hand}, {"object", m.object}};
  j["points"] = nlohmann::json::array();
  for (Eigen::Index v = 0; v < m.points.rows(); ++v) j["points"].push_back({m.points(v, 0), m.points(v, 1), m.points(v, 2)});
  j["likelihood"] = m.likelihood;
  j["grasps"] = nlohmann::json::array();
  for (const MapsGrasp& g : m.grasps) {
    j["grasps"].push_back({{"rank", g.rank}, {"vertices", g.vertex}, {"marginals", g.marginals}, {"q", g.q}});
  }
  WriteJsonFileAtomically(path, j, -1);
}

}  // namespace geomatch
