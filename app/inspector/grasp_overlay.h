#pragma once
// The physics of a recorded shake test drawn into the renderer's scene at one time: contact
// points and normals, force arrows (a legend gives their scale in N per cm), friction cones of
// the protocol's mu, the object's trail during every push or gravity trial, and the hand points
// that start inside the object coloured by depth. Meshes, points and lines only (render/scene.h).
#include <Eigen/Core>

#include "app/inspector/shake_runner.h"
#include "render/scene.h"

namespace geomatch::app {

struct PhysicsOverlays {
  bool contacts = true;     // points and normals
  bool forces = true;       // arrows, with the legend
  bool cones = false;       // friction cones
  bool trails = true;       // the object's centre during each push or trial
  bool penetration = true;  // hand points inside the object at the start, and the deepest one
};

// Newtons per centimetre of arrow: a round number (1, 2 or 5 x 10^k) at which the recording's
// typical force (the median of every frame's contact forces) draws about `target_cm` long; 1
// when the recording has no forces.
double ForceScale(const ShakeResult& result, double target_cm);

// An arrow (a shaft and a cone head) from `tail` to `tip`, shaft radius `radius` (m).
void AddArrow(render::Scene& scene, const Eigen::Vector3f& tail, const Eigen::Vector3f& tip, float radius,
              const Eigen::Vector4f& color);
// An open cone with its apex at `apex`, opening along unit `axis` by `half_angle` (rad), sides
// `slant` metres long.
void AddCone(render::Scene& scene, const Eigen::Vector3f& apex, const Eigen::Vector3f& axis, float half_angle,
             float slant, const Eigen::Vector4f& color);

// Adds the chosen overlays of `recording` at time `t` (s) for a scene about `size` metres across;
// the legend lines start `legend_y` pixels from the top.
void AddPhysicsOverlays(render::Scene& scene, const Recording& recording, double t, const PhysicsOverlays& show,
                        double newtons_per_cm, float size, float legend_y);

// The overlays' size (radii and lengths follow it): the scene's, but at most a few times the
// object's, so that a blown-up object's flight does not inflate them.
float OverlaySize(const TriMesh& object, float scene_size);

// The colour of push or trial k's trail (0..5 = +x, -x, +y, -y, +z, -z).
Eigen::Vector4f TrailColor(int k);

}  // namespace geomatch::app
