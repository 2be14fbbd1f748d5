#include "core/sim/convex_decomposition.h"

#include <HACD/hacdHACD.h>
#include <meshoptimizer.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/json_io.h"
#include "core/common/rng.h"
#include "core/geometry/convex_hull.h"
#include "core/geometry/kd_tree.h"
#include "core/geometry/surface_sampler.h"
#include "core/sim/sim_assets.h"

namespace geomatch {
namespace {

constexpr int kMeasureSamples = 20000;

// The mesh with at most `triangles` faces and a surface error of at most `error` metres.
TriMesh Simplified(const TriMesh& mesh, int triangles, double error) {
  if (mesh.NumFaces() <= triangles) return mesh;
  const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> positions = mesh.vertices.cast<float>();
  const std::vector<unsigned> indices(mesh.faces.data(), mesh.faces.data() + mesh.faces.size());
  std::vector<unsigned> out(indices.size());
  const float scale = meshopt_simplifyScale(positions.data(), positions.rows(), 3 * sizeof(float));
  float achieved = 0;
  const size_t n = meshopt_simplify(out.data(), indices.data(), indices.size(), positions.data(), positions.rows(),
                                    3 * sizeof(float), 3 * static_cast<size_t>(triangles),
                                    static_cast<float>(error / scale), 0, &achieved);
  TriMesh s;
  s.vertices = mesh.vertices;
  s.faces.resize(static_cast<Eigen::Index>(n / 3), 3);
  for (size_t i = 0; i < n; ++i) s.faces(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) = out[i];
  return s;
}

// HACD's clusters of `mesh`, as point sets.
std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3>> HacdClusters(const TriMesh& mesh, const DecompositionSettings& s) {
  std::vector<HACD::Vec3<HACD::Real>> points(mesh.NumVertices());
  for (int v = 0; v < mesh.NumVertices(); ++v) points[v] = {mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2)};
  std::vector<HACD::Vec3<long>> triangles(mesh.NumFaces());
  for (int f = 0; f < mesh.NumFaces(); ++f) triangles[f] = {mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2)};
  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(triangles.data());
  hacd.SetNTriangles(triangles.size());
  hacd.SetCompacityWeight(0.0001);
  hacd.SetVolumeWeight(0.0);
  hacd.SetNClusters(static_cast<size_t>(s.min_pieces));
  hacd.SetNVerticesPerCH(static_cast<size_t>(s.max_vertices_per_piece));
  // HACD measures concavity in its normalised frame, whose longest side is 1000 units.
  const double extent = (mesh.vertices.colwise().maxCoeff() - mesh.vertices.colwise().minCoeff()).maxCoeff();
  hacd.SetConcavity(s.concavity / extent * 1000);
  hacd.SetAddExtraDistPoints(true);
  hacd.SetAddNeighboursDistPoints(false);
  hacd.SetAddFacesPoints(true);
  if (!hacd.Compute()) throw Error("HACD found no decomposition");
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3>> clusters;
  for (size_t c = 0; c < hacd.GetNClusters(); ++c) {
    std::vector<HACD::Vec3<HACD::Real>> p(hacd.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> t(hacd.GetNTrianglesCH(c));
    if (p.size() < 4 || !hacd.GetCH(c, p.data(), t.data())) continue;
    Eigen::Matrix<double, Eigen::Dynamic, 3> cluster(p.size(), 3);
    for (size_t i = 0; i < p.size(); ++i) cluster.row(static_cast<Eigen::Index>(i)) << p[i].X(), p[i].Y(), p[i].Z();
    clusters.push_back(std::move(cluster));
  }
  return clusters;
}

bool InsideAny(const std::vector<ConvexPiece>& pieces, const Eigen::Vector3d& p, int skip = -1) {
  for (size_t k = 0; k < pieces.size(); ++k) {
    if (static_cast<int>(k) == skip) continue;
    bool inside = true;
    for (const Eigen::Vector4d& h : pieces[k].planes) {
      if (h.head<3>().dot(p) + h[3] > 1e-9) {
        inside = false;
        break;
      }
    }
    if (inside) return true;
  }
  return false;
}

nlohmann::json SettingsJson(const DecompositionSettings& s) {
  return {{"simplify_triangles", s.simplify_triangles}, {"simplify_error_m", s.simplify_error},
          {"concavity_m", s.concavity}, {"min_pieces", s.min_pieces},
          {"max_vertices_per_piece", s.max_vertices_per_piece}, {"convex_volume_excess", s.convex_volume_excess},
          {"version", s.version}};
}

nlohmann::json ToJson(const ConvexDecomposition& d) {
  nlohmann::json pieces = nlohmann::json::array();
  for (const ConvexPiece& p : d.pieces) {
    nlohmann::json v = nlohmann::json::array();
    for (Eigen::Index i = 0; i < p.vertices.rows(); ++i) v.push_back({p.vertices(i, 0), p.vertices(i, 1), p.vertices(i, 2)});
    pieces.push_back(v);
  }
  const DecompositionQuality& q = d.quality;
  return {{"settings", SettingsJson(d.settings)},
          {"seconds", d.seconds},
          {"quality", {{"mesh_volume_m3", q.mesh_volume}, {"pieces_volume_m3", q.pieces_volume},
                       {"missing_volume_m3", q.missing_volume}, {"extra_volume_m3", q.extra_volume},
                       {"mesh_to_pieces_m", q.mesh_to_pieces}, {"pieces_to_mesh_m", q.pieces_to_mesh},
                       {"samples", q.samples}}},
          {"pieces", pieces}};
}

ConvexDecomposition FromJson(const nlohmann::json& j, const DecompositionSettings& settings) {
  ConvexDecomposition d;
  d.settings = settings;
  const auto& q = j.at("quality");
  d.quality = {q.at("mesh_volume_m3"), q.at("pieces_volume_m3"), q.at("missing_volume_m3"), q.at("extra_volume_m3"),
               q.at("mesh_to_pieces_m"), q.at("pieces_to_mesh_m"), q.at("samples")};
  for (const auto& piece : j.at("pieces")) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> p(piece.size(), 3);
    for (size_t i = 0; i < piece.size(); ++i) {
      for (int k = 0; k < 3; ++k) p(static_cast<Eigen::Index>(i), k) = piece.at(i).at(k).get<double>();
    }
    d.pieces.push_back(HullPiece(p));
  }
  if (d.pieces.empty()) throw Error("no pieces");
  d.from_cache = true;
  return d;
}

}  // namespace

ConvexPiece HullPiece(const Eigen::Matrix<double, Eigen::Dynamic, 3>& points) {
  const ConvexHull hull = ComputeConvexHull(points);
  if (!hull.ok) throw Error("a convex piece is flat: " + hull.message);
  ConvexPiece piece;
  // In the input's order, so that a piece read back from the cache is the piece written.
  std::vector<int> ids = hull.vertices;
  std::sort(ids.begin(), ids.end());
  piece.vertices.resize(static_cast<Eigen::Index>(ids.size()), 3);
  for (size_t i = 0; i < ids.size(); ++i) piece.vertices.row(static_cast<Eigen::Index>(i)) = points.row(ids[i]);
  piece.volume = hull.volume;
  for (size_t f = 0; f < hull.normals.size(); ++f) {
    piece.planes.push_back(Eigen::Vector4d(hull.normals[f][0], hull.normals[f][1], hull.normals[f][2], hull.offsets[f]));
  }
  return piece;
}

DecompositionQuality MeasureDecomposition(const TriMesh& mesh, const std::vector<ConvexPiece>& pieces, int samples,
                                          uint64_t seed) {
  const SurfaceDistance distance(mesh, 5 * samples, seed + 5);
  // How far a point outside the mesh is from it: along the nearest surface sample's normal, so
  // the samples' spacing does not count as distance on a flat face.
  const auto outside_by = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3d at, n;
    distance.Closest(p, &at, &n);
    return distance.Signed(p) > 0 ? std::max(0.0, (p - at).dot(n)) : 0.0;
  };
  Eigen::AlignedBox3d box = Bounds(mesh);
  for (const ConvexPiece& p : pieces) {
    for (Eigen::Index i = 0; i < p.vertices.rows(); ++i) box.extend(Eigen::Vector3d(p.vertices.row(i).transpose()));
  }
  DecompositionQuality q;
  q.samples = samples;
  Rng rng(seed);
  int in_mesh = 0, in_pieces = 0, missing = 0, extra = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d u(rng.Uniform(), rng.Uniform(), rng.Uniform());
    const Eigen::Vector3d p = box.min() + u.cwiseProduct(box.sizes());
    const bool a = distance.Signed(p) < 0, b = InsideAny(pieces, p);
    in_mesh += a;
    in_pieces += b;
    missing += a && !b;
    extra += b && !a;
  }
  const double cell = box.volume() / samples;
  q.mesh_volume = in_mesh * cell;
  q.pieces_volume = in_pieces * cell;
  q.missing_volume = missing * cell;
  q.extra_volume = extra * cell;
  // The union's surface: each piece's hull surface where no other piece covers it.
  std::vector<Eigen::Vector3d> union_surface;
  for (size_t k = 0; k < pieces.size(); ++k) {
    const ConvexHull hull = ComputeConvexHull(pieces[k].vertices);
    TriMesh h;
    h.vertices = pieces[k].vertices;
    h.faces.resize(static_cast<Eigen::Index>(hull.facets.size()), 3);
    for (size_t f = 0; f < hull.facets.size(); ++f) h.faces.row(static_cast<Eigen::Index>(f)) << hull.facets[f][0], hull.facets[f][1], hull.facets[f][2];
    const int n = std::max(256, 5 * samples / static_cast<int>(pieces.size()));
    const PointCloud s = SampleSurface(h, n, seed + 1 + k).cloud;
    for (Eigen::Index i = 0; i < s.points.rows(); ++i) {
      const Eigen::Vector3d p = s.points.row(i).transpose();
      if (InsideAny(pieces, p, static_cast<int>(k))) continue;
      union_surface.push_back(p);
      q.pieces_to_mesh = std::max(q.pieces_to_mesh, outside_by(p));
    }
  }
  if (union_surface.empty()) return q;
  Points cloud(static_cast<Eigen::Index>(union_surface.size()), 3);
  for (size_t i = 0; i < union_surface.size(); ++i) cloud.row(static_cast<Eigen::Index>(i)) = union_surface[i].transpose();
  const KdTree tree(cloud);
  const PointCloud mesh_samples = SampleSurface(mesh, samples, seed + 999).cloud;
  for (Eigen::Index i = 0; i < mesh_samples.points.rows(); ++i) {
    const Eigen::Vector3d p = mesh_samples.points.row(i).transpose();
    if (InsideAny(pieces, p)) continue;  // covered: the mesh surface lies within the pieces there
    q.mesh_to_pieces = std::max(q.mesh_to_pieces, [&] { double d2 = 0; tree.NearestOne(p, &d2); return std::sqrt(d2); }());
  }
  return q;
}

ConvexDecomposition DecomposeMesh(const TriMesh& mesh, const DecompositionSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  ConvexDecomposition d;
  d.settings = settings;
  // A mesh (nearly) convex already is its own hull: one piece, no HACD. Both volumes are exact
  // (the divergence theorem, qhull).
  const ConvexPiece hull = HullPiece(mesh.vertices);
  if (hull.volume <= (1 + settings.convex_volume_excess) * SignedVolume(mesh)) {
    d.pieces = {hull};
    d.quality = MeasureDecomposition(mesh, d.pieces, kMeasureSamples, 7);
  } else {
    const TriMesh simple = Simplified(mesh, settings.simplify_triangles, settings.simplify_error);
    for (const Eigen::Matrix<double, Eigen::Dynamic, 3>& cluster : HacdClusters(simple, settings)) {
      try {
        d.pieces.push_back(HullPiece(cluster));
      } catch (const Error&) {
        // A flat cluster (a sliver of the surface) adds no volume; its neighbours cover it.
      }
    }
    if (d.pieces.empty()) throw Error("HACD made no solid piece");
    d.quality = MeasureDecomposition(mesh, d.pieces, kMeasureSamples, 7);
  }
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

std::filesystem::path CacheFolder() {
  if (const char* c = std::getenv("GEOMATCH_CACHE"); c && *c) return c;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "geomatch";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "geomatch";
  return std::filesystem::temp_directory_path() / "geomatch-cache";
}

const ConvexDecomposition& ObjectPieces(const SimObject& object) {
  std::lock_guard<std::mutex> lock(*object.pieces_lock);
  if (object.pieces) return *object.pieces;
  const DecompositionSettings settings;
  const TriMesh& mesh = object.mesh;
  const std::string bytes(reinterpret_cast<const char*>(mesh.vertices.data()), sizeof(double) * mesh.vertices.size());
  const std::string faces(reinterpret_cast<const char*>(mesh.faces.data()), sizeof(int) * mesh.faces.size());
  const std::string key = HashText(bytes + faces + SettingsJson(settings).dump());
  const std::filesystem::path file = CacheFolder() / "convex" / (key + ".json");
  std::error_code ec;
  if (std::filesystem::exists(file, ec)) {
    try {
      object.pieces = std::make_shared<ConvexDecomposition>(FromJson(ReadJsonFile(file), settings));
      return *object.pieces;
    } catch (const std::exception&) {
      // Damaged or from another layout: made again below and rewritten.
    }
  }
  auto made = std::make_shared<ConvexDecomposition>(DecomposeMesh(mesh, settings));
  try {
    nlohmann::json j = ToJson(*made);
    j["object"] = object.name;
    WriteJsonFileAtomically(file, j, -1);
  } catch (const Error& e) {
    // A cache that cannot be written costs time, not correctness.
  }
  object.pieces = std::move(made);
  return *object.pieces;
}

}  // namespace geomatch
