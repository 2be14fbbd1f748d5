#pragma once
// What a physics test needs of a hand and an object, prepared once and shared read-only between
// the tests of a batch (and, after a fork, between worker processes): the hand's collision
// spheres and its surface cloud (the penetration gate and the refinement), the object's mesh,
// volume and distance field, and what an engine builds from them once (MuJoCo's convex pieces).
#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/geometry/surface_distance.h"
#include "core/geometry/tri_mesh.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/hand_model.h"

namespace geomatch {

// The hand's collision spheres, in link frames; built once per hand.
struct HandCollision {
  struct Sphere {
    int link;
    Eigen::Vector3d centre;  // link frame
    double radius;
  };
  std::vector<Sphere> spheres;
};
// About `spacing` metres between sphere centres on each link, at most `max_per_link` spheres.
HandCollision MakeHandCollision(const HandModel& hand, double spacing = 0.006, int max_per_link = 64);

struct ConvexDecomposition;  // core/sim/convex_decomposition.h

// The object as the test needs it; built once per object, shared read-only between threads.
struct SimObject {
  std::string name;
  TriMesh mesh;
  double volume = 0;  // m^3
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();  // mesh frame, uniform density
  double radius = 0;  // m: the farthest vertex from the centre of mass (the quality's torque scale)
  std::shared_ptr<const SurfaceDistance> distance;
  // MuJoCo's collision geometry (convex pieces of the mesh, mesh frame); made on first use by
  // ObjectPieces (core/sim/convex_decomposition.h), or before a batch forks its workers.
  mutable std::shared_ptr<const ConvexDecomposition> pieces;
  mutable std::shared_ptr<std::mutex> pieces_lock = std::make_shared<std::mutex>();
  std::string id;  // a hash of the mesh: engines cache what they build from it by this
};
// Throws geomatch::Error if the mesh is not closed enough to have a positive volume.
SimObject MakeSimObject(const std::string& name, TriMesh mesh);

// A hand ready for the test: its collision spheres and the cloud the penetration gate and the
// refinement use (kHandCloudSize points at rest, seed kHandCloudSeed). Built once per hand; it
// points at `hand`, which must outlive it.
struct SimHand {
  const HandModel* hand = nullptr;
  HandCollision collision;
  HandCloud cloud;
  std::string id;  // a hash of the model (links, joints, limits, couplings, meshes)
};
SimHand PrepareSimHand(const HandModel& hand);

}  // namespace geomatch
