#include "render/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace geomatch::render {

Bounds3f SceneBounds(const Scene& scene) {
  Bounds3f b;
  for (const MeshDraw& mesh : scene.meshes) {
    if (!mesh.geometry) continue;
    const auto& pos = mesh.geometry->positions;
    for (size_t i = 0; i + 2 < pos.size(); i += 3) {
      b.Extend((mesh.model * Eigen::Vector4f(pos[i], pos[i + 1], pos[i + 2], 1)).head<3>());
    }
  }
  for (const PointSetDraw& set : scene.points) {
    for (const auto& p : set.positions) {
      b.Extend(p - Eigen::Vector3f::Constant(set.radius));
      b.Extend(p + Eigen::Vector3f::Constant(set.radius));
    }
  }
  for (const MarkerDraw& m : scene.markers) {
    b.Extend(m.position - Eigen::Vector3f::Constant(m.radius));
    b.Extend(m.position + Eigen::Vector3f::Constant(m.radius));
  }
  for (const LineSetDraw& l : scene.lines) {
    for (const auto& p : l.points) b.Extend(p);
  }
  return b;
}

void OrbitCamera::Orbit(float d_azimuth, float d_elevation) {
  azimuth += d_azimuth;
  elevation = std::clamp(elevation + d_elevation, -1.55f, 1.55f);
}

void OrbitCamera::Pan(float dx_fraction, float dy_fraction) {
  const Camera cam = ToCamera();
  const Eigen::Vector3f forward = (cam.target - cam.eye).normalized();
  const Eigen::Vector3f right = forward.cross(cam.up).normalized();
  const Eigen::Vector3f up = right.cross(forward);
  const float height = 2 * distance * std::tan(fov_y_deg * float(M_PI) / 360);
  target += (-dx_fraction * right + dy_fraction * up) * height;
}

void OrbitCamera::Zoom(float factor) { distance = std::clamp(distance * factor, 1e-3f, 100.0f); }

void OrbitCamera::Fit(const Bounds3f& bounds, float aspect) {
  if (bounds.Empty()) return;
  target = 0.5f * (bounds.min + bounds.max);
  const float radius = std::max(0.5f * (bounds.max - bounds.min).norm(), 1e-3f);
  const float half_fov_y = fov_y_deg * float(M_PI) / 360;
  const float half_fov = std::min(half_fov_y, std::atan(std::tan(half_fov_y) * aspect));
  distance = radius / std::sin(half_fov) * 1.02f;
}

std::vector<std::string> OrbitCamera::ViewNames() {
  return {"front", "back", "side", "left", "top", "iso"};
}

void OrbitCamera::SetView(const std::string& name) {
  const float half_pi = float(M_PI) / 2;
  if (name == "front") {
    azimuth = -half_pi, elevation = 0.0f;
  } else if (name == "back") {
    azimuth = half_pi, elevation = 0.0f;
  } else if (name == "side") {
    azimuth = 0.0f, elevation = 0.0f;
  } else if (name == "left") {
    azimuth = float(M_PI), elevation = 0.0f;
  } else if (name == "top") {
    azimuth = -half_pi, elevation = 1.55f;
  } else if (name == "iso") {
    azimuth = -float(M_PI) / 4, elevation = 0.6f;
  } else {
    std::string names;
    for (const auto& n : ViewNames()) names += (names.empty() ? "" : ", ") + n;
    throw Error("unknown view '" + name + "' (valid: " + names + ")");
  }
}

Camera OrbitCamera::ToCamera() const {
  Camera cam;
  cam.target = target;
  cam.eye = target + distance * Eigen::Vector3f(std::cos(elevation) * std::cos(azimuth),
                                                std::cos(elevation) * std::sin(azimuth),
                                                std::sin(elevation));
  cam.up = Eigen::Vector3f::UnitZ();
  cam.fov_y_deg = fov_y_deg;
  cam.near_plane = std::max(distance * 0.01f, 1e-4f);
  cam.far_plane = distance * 10 + 1;
  return cam;
}

Eigen::Matrix4f ViewMatrix(const Camera& camera) {
  const Eigen::Vector3f f = (camera.target - camera.eye).normalized();
  Eigen::Vector3f up = camera.up;
  if (std::abs(f.dot(up.normalized())) > 0.999f) up = Eigen::Vector3f::UnitY();
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  view.block<1, 3>(0, 0) = s.transpose();
  view.block<1, 3>(1, 0) = u.transpose();
  view.block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -s.dot(camera.eye);
  view(1, 3) = -u.dot(camera.eye);
  view(2, 3) = f.dot(camera.eye);
  return view;
}

void PixelRay(const Camera& camera, int width, int height, float px, float py,
              Eigen::Vector3f* origin, Eigen::Vector3f* direction) {
  const float aspect = float(width) / float(height);
  const float tan_half = std::tan(camera.fov_y_deg * float(M_PI) / 360);
  const float x_ndc = 2 * (px + 0.5f) / float(width) - 1;
  const float y_ndc = 1 - 2 * (py + 0.5f) / float(height);
  const Eigen::Vector3f d_view(x_ndc * tan_half * aspect, y_ndc * tan_half, -1);
  const Eigen::Matrix3f R_view = ViewMatrix(camera).block<3, 3>(0, 0);
  *origin = camera.eye;
  *direction = (R_view.transpose() * d_view).normalized();
}

Eigen::Matrix4f ProjectionMatrix(const Camera& camera, float aspect) {
  const float f = 1.0f / std::tan(camera.fov_y_deg * float(M_PI) / 360);
  const float n = camera.near_plane, fa = camera.far_plane;
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (fa + n) / (n - fa);
  p(2, 3) = 2 * fa * n / (n - fa);
  p(3, 2) = -1;
  return p;
}

}  // namespace geomatch::render
