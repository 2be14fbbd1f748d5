// The inspector's keypoint annotation: opening, saving, suggesting and picking keypoints.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "app/inspector/inspector_state.h"
#include "core/common/data_paths.h"
#include "core/common/error.h"
#include "core/geometry/ray_pick.h"
#include "core/hand/keypoint_suggest.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {
namespace fs = std::filesystem;

void InspectorState::OpenKeypoints(const fs::path& path) {
  if (!hand_) throw Error("load a hand before its keypoints");
  const KeypointSet set = LoadKeypoints(path, *hand_);
  editor_.Reset(KeypointEditor::FromSet(set));
  keypoint_file_ = path;
  message_ = "opened " + path.string();
}

void InspectorState::SaveKeypoints(const fs::path& path) {
  if (!hand_) throw Error("no hand loaded");
  const fs::path target = path.empty() ? keypoint_file_ : path;
  if (target.empty()) throw Error("choose a file to save the keypoints to");
  geomatch::SaveKeypoints(target, editor_.ToSet(hand_->name()), *hand_);
  editor_.MarkSaved();
  keypoint_file_ = target;
  message_ = "saved " + target.string();
}

void InspectorState::SuggestKeypoints() {
  if (!hand_) throw Error("no hand loaded");
  editor_.ReplaceAll(KeypointEditor::FromSet(geomatch::SuggestKeypoints(*hand_, cloud_)));
  message_ = "suggested keypoints: review and edit them, then save";
}

namespace {

// Distance along the unit ray to its first meeting with the sphere, if it meets it ahead.
std::optional<double> RaySphere(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& centre,
                                double radius) {
  const Eigen::Vector3d oc = origin - centre;
  const double b = oc.dot(direction), c = oc.squaredNorm() - radius * radius;
  const double disc = b * b - c;
  if (disc < 0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  if (t > 0) return t;
  if (-b + std::sqrt(disc) > 0) return 0.0;  // the origin is inside the sphere
  return std::nullopt;
}

}  // namespace

bool InspectorState::Pick(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  if (!hand_) return false;
  const auto T = Transforms();
  const Eigen::Vector3d dir = direction.normalized();
  const auto hit = IntersectRay(HandMeshInWorld(*hand_, T), origin, dir);
  // A keypoint's sphere in front of the surface (as drawn: BuildScene's radius) selects it.
  if (show_keypoints) {
    const render::Bounds3f b = render::SceneBounds(BuildScene());
    const double radius = kKeypointMarkerRadius * (b.max - b.min).norm();
    int nearest = -1;
    double best = hit ? hit->distance + radius : std::numeric_limits<double>::infinity();
    for (int i = 0; i < kNumKeypoints; ++i) {
      const auto& slot = editor_.annotation().slots[i];
      if (!slot) continue;
      const auto t = RaySphere(origin, dir, T[hand_->LinkIndex(slot->link)] * slot->p_link, radius);
      if (t && *t < best) best = *t, nearest = i;
    }
    if (nearest >= 0) {
      selected_slot = nearest;
      pick_palm = false;
      message_ = "selected keypoint " + std::to_string(nearest) + ": click the hand to move it";
      return true;
    }
  }
  if (!hit) return false;
  const int vertex = NearestCloudVertex(cloud_, T, hit->point);
  const LinkPoint point{hand_->links()[cloud_.link[vertex]].name, cloud_.p_link.row(vertex).transpose()};
  if (pick_palm) {
    editor_.SetPalm(point);
    message_ = "palm centre on " + point.link;
    return true;
  }
  const int assigned = selected_slot;
  editor_.Assign(assigned, point);
  message_ = "keypoint " + std::to_string(assigned) + " on " + point.link;
  for (int i = 0; i < kNumKeypoints; ++i) {
    const auto& other = editor_.annotation().slots[i];
    if (i != assigned && other && other->link == point.link && (other->p_link - point.p_link).norm() < kMinKeypointSeparation) {
      message_ += "; warning: keypoint " + std::to_string(i) + " is on the same vertex (Save refuses duplicates)";
    }
  }
  // Move on to the next empty slot, as a person annotating in order expects, and say so.
  for (int k = 1; k <= kNumKeypoints; ++k) {
    const int s = (assigned + k) % kNumKeypoints;
    if (!editor_.annotation().slots[s]) {
      selected_slot = s;
      message_ += "; next: keypoint " + std::to_string(s);
      break;
    }
  }
  return true;
}

std::optional<LinkPoint> InspectorState::Hover(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  if (!hand_) return std::nullopt;
  const auto T = Transforms();
  const auto hit = IntersectRay(HandMeshInWorld(*hand_, T), origin, direction.normalized());
  if (!hit) return std::nullopt;
  const int vertex = NearestCloudVertex(cloud_, T, hit->point);
  return LinkPoint{hand_->links()[cloud_.link[vertex]].name, cloud_.p_link.row(vertex).transpose()};
}

std::optional<LinkPoint> InspectorState::HoverPixel(int width, int height, float px, float py) const {
  Eigen::Vector3f origin, direction;
  render::PixelRay(camera.ToCamera(), width, height, px, py, &origin, &direction);
  return Hover(origin.cast<double>(), direction.cast<double>());
}

void InspectorState::UndoKeypoints() {
  message_ = editor_.Undo() ? "undid the last keypoint edit" : "nothing to undo";
}

void InspectorState::RedoKeypoints() {
  message_ = editor_.Redo() ? "redid the keypoint edit" : "nothing to redo";
}

fs::path InspectorState::DefaultSavePath() const {
  if (!hand_) return {};
  const fs::path assets = fs::weakly_canonical(AssetsDir());
  auto bundled = [&](const fs::path& p) {
    const fs::path c = fs::weakly_canonical(p);
    return std::mismatch(assets.begin(), assets.end(), c.begin(), c.end()).first == assets.end();
  };
  if (!keypoint_file_.empty() && !bundled(keypoint_file_)) return keypoint_file_;
  const std::string name = hand_->name() + "_keypoints.json";
  if (IsUrdfPath(hand_->ref()) && !bundled(hand_->urdf_path())) {
    const fs::path folder = hand_->urdf_path().parent_path();
    if (::access(folder.c_str(), W_OK) == 0) return folder / name;
  }
  return fs::current_path() / name;
}

bool InspectorState::PickPixel(int width, int height, float px, float py) {
  Eigen::Vector3f origin, direction;
  render::PixelRay(camera.ToCamera(), width, height, px, py, &origin, &direction);
  return Pick(origin.cast<double>(), direction.cast<double>());
}

}  // namespace geomatch::app
