#pragma once
// An object as convex pieces, for engines that collide meshes as their convex hulls (MuJoCo):
// the mesh simplified (meshoptimizer) and split by HACD, cached on disk per mesh and settings,
// and measured against the mesh it stands for. Mesh frame, metres.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/tri_mesh.h"

namespace geomatch {

struct SimObject;

struct DecompositionSettings {
  // The mesh is simplified to at most this many triangles before HACD (a 16k-face scan takes
  // HACD minutes; 1500 faces, seconds), with a surface error of at most simplify_error (m).
  int simplify_triangles = 1500;
  double simplify_error = 0.001;
  // HACD's concavity threshold (m) and its bounds on the pieces.
  double concavity = 0.002;
  int min_pieces = 1, max_vertices_per_piece = 64;
  // A mesh whose convex hull's volume exceeds its own by at most this share is one piece.
  double convex_volume_excess = 0.02;
  int version = 1;  // of this algorithm: a cache made by another is recomputed
};

// How well the pieces stand for the mesh: volumes by the same Monte Carlo samples (20000 in the
// bounds), and the largest distances between the two surfaces from surface samples (five times as
// many; a distance is measured along the nearest sample's normal, so their spacing is not counted
// on flat faces).
struct DecompositionQuality {
  double mesh_volume = 0, pieces_volume = 0;  // m^3: the mesh, the union of the pieces
  double missing_volume = 0, extra_volume = 0;  // m^3: mesh not covered, pieces outside the mesh
  double mesh_to_pieces = 0;   // m: the farthest mesh-surface point from the pieces
  double pieces_to_mesh = 0;   // m: the farthest piece-surface point outside the mesh
  int samples = 0;
};

struct ConvexPiece {
  Eigen::Matrix<double, Eigen::Dynamic, 3> vertices;  // of its hull
  double volume = 0;                    // m^3
  std::vector<Eigen::Vector4d> planes;  // outward n, offset d: inside when n.p + d <= 0
};

struct ConvexDecomposition {
  std::vector<ConvexPiece> pieces;
  DecompositionSettings settings;
  DecompositionQuality quality;
  double seconds = 0;  // to make it (0 when read from the cache)
  bool from_cache = false;
};

// Decomposes `mesh` (no cache). Throws geomatch::Error when HACD gives nothing usable.
ConvexDecomposition DecomposeMesh(const TriMesh& mesh, const DecompositionSettings& settings = {});

// The pieces of `object`, made once per process and cached in CacheFolder()/convex/ keyed by the
// mesh's bytes and the settings; thread-safe. A damaged cache file is recomputed.
const ConvexDecomposition& ObjectPieces(const SimObject& object);

// Where the tool keeps what it can recompute: $GEOMATCH_CACHE, else $XDG_CACHE_HOME/geomatch,
// else ~/.cache/geomatch (created on first write).
std::filesystem::path CacheFolder();

// Measures `pieces` against `mesh` with `samples` uniform points in the bounds and as many
// surface samples of each (seeded).
DecompositionQuality MeasureDecomposition(const TriMesh& mesh, const std::vector<ConvexPiece>& pieces, int samples,
                                          uint64_t seed);

// The hull of `points` as a piece (planes from qhull); throws on a flat set.
ConvexPiece HullPiece(const Eigen::Matrix<double, Eigen::Dynamic, 3>& points);

}  // namespace geomatch
