#pragma once
// An orbit camera (the GUI's model) and named views for snapshots. World frame z up.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "render/scene.h"

namespace geomatch::render {

class OrbitCamera {
 public:
  // Angles in radians: azimuth about +z from +x, elevation above the xy-plane.
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  float distance = 0.5f;
  float azimuth = -1.0f;
  float elevation = 0.5f;
  float fov_y_deg = 35;

  // Mouse-style controls: radians of rotation, fractions of the view for panning, zoom factor.
  void Orbit(float d_azimuth, float d_elevation);
  void Pan(float dx_fraction, float dy_fraction);
  void Zoom(float factor);  // < 1 moves closer
  // Places the target at the bounds' centre and backs off until the bounding sphere fits.
  void Fit(const Bounds3f& bounds, float aspect);
  // "front" (from -y), "back", "side" (from +x), "left", "top" (from +z), "iso".
  // Throws geomatch::Error listing the names for an unknown one.
  void SetView(const std::string& name);
  static std::vector<std::string> ViewNames();

  Camera ToCamera() const;
};

Eigen::Matrix4f ViewMatrix(const Camera& camera);
// The world-space ray through pixel (px, py) of a width x height image (origin top-left):
// starts at the eye, unit direction.
void PixelRay(const Camera& camera, int width, int height, float px, float py,
              Eigen::Vector3f* origin, Eigen::Vector3f* direction);
Eigen::Matrix4f ProjectionMatrix(const Camera& camera, float aspect);

}  // namespace geomatch::render
