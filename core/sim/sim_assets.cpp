#include "core/sim/sim_assets.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"

namespace geomatch {

HandCollision MakeHandCollision(const HandModel& hand, double spacing, int max_per_link) {
  HandCollision out;
  for (int l = 0; l < static_cast<int>(hand.links().size()); ++l) {
    TriMesh mesh;
    for (const Visual& v : hand.links()[l].visuals) Append(mesh, Transformed(v.mesh, v.T_link_visual));
    if (mesh.NumFaces() == 0) continue;
    const double area = SurfaceArea(mesh);
    const int count = std::clamp(static_cast<int>(std::ceil(area / (spacing * spacing))), 4, max_per_link);
    // Even coverage: farthest-point subsample of a dense area-weighted sample.
    const PointCloud dense = SampleSurface(mesh, 16 * count, 1000 + l).cloud;
    std::vector<int> chosen = {0};
    Eigen::VectorXd nearest = (dense.points.rowwise() - dense.points.row(0)).rowwise().squaredNorm();
    while (static_cast<int>(chosen.size()) < count) {
      int next = 0;
      nearest.maxCoeff(&next);
      chosen.push_back(next);
      nearest = nearest.cwiseMin((dense.points.rowwise() - dense.points.row(next)).rowwise().squaredNorm());
    }
    // Radius from the spacing actually achieved; centres sit one radius inside the surface, so
    // the sphere touches the surface at the sample point and stays inside a flat face.
    const double achieved = std::sqrt(area / count);
    const double radius = std::clamp(0.6 * achieved, 0.002, 0.008);
    for (int i : chosen) {
      const Eigen::Vector3d p = dense.points.row(i).transpose(), n = dense.normals.row(i).transpose();
      out.spheres.push_back({l, p - radius * n, radius});
    }
  }
  if (out.spheres.empty()) throw Error("hand '" + hand.name() + "' has no geometry to collide with");
  return out;
}

SimObject MakeSimObject(const std::string& name, TriMesh mesh) {
  SimObject o;
  o.name = name;
  o.volume = SignedVolume(mesh);
  if (!(o.volume > 1e-9)) {
    throw Error("object '" + name + "' has no enclosed volume (" + std::to_string(o.volume) +
                " m^3): the physics test needs a closed, outward-facing mesh");
  }
  o.centre_of_mass = VolumeCentroid(mesh);
  o.radius = (mesh.vertices.rowwise() - o.centre_of_mass.transpose()).rowwise().norm().maxCoeff();
  o.distance = std::make_shared<SurfaceDistance>(mesh);
  o.id = HashText(std::string_view(reinterpret_cast<const char*>(mesh.vertices.data()), sizeof(double) * mesh.vertices.size())) +
         HashText(std::string_view(reinterpret_cast<const char*>(mesh.faces.data()), sizeof(int) * mesh.faces.size()));
  o.mesh = std::move(mesh);
  return o;
}

namespace {

// Everything of a hand that a physics model is built from, hashed.
std::string ModelId(const HandModel& hand) {
  std::ostringstream s;
  s.precision(17);
  s << hand.name() << '\n';
  for (const Joint& j : hand.joints()) {
    s << j.name << ' ' << static_cast<int>(j.type) << ' ' << j.parent_link << ' ' << j.child_link << ' '
      << j.axis.transpose() << ' ' << j.lower << ' ' << j.upper << ' ' << j.coupling.dof << ' ' << j.coupling.multiplier
      << ' ' << j.coupling.offset << ' ' << j.T_parent_joint.matrix().reshaped().transpose() << '\n';
  }
  for (const Link& l : hand.links()) {
    s << l.name;
    for (const Visual& v : l.visuals) {
      s << ' ' << v.mesh.NumVertices() << ' ' << v.mesh.vertices.sum() << ' ' << v.T_link_visual.matrix().sum();
    }
    s << '\n';
  }
  return HashText(s.str());
}

}  // namespace

SimHand PrepareSimHand(const HandModel& hand) {
  return {&hand, MakeHandCollision(hand), SampleHandCloud(hand, RestPose(hand), kHandCloudSize, kHandCloudSeed),
          ModelId(hand)};
}

}  // namespace geomatch
