#pragma once
// Everything the inspector knows and can do, without a window: the loaded hand and object, the
// pose, the keypoint annotation, the camera, and the commands the GUI's buttons call. Tests
// drive this class directly. Commands throw geomatch::Error on bad input; the GUI shows it.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/inspector/keypoint_editor.h"
#include "app/scene_builder.h"
#include "core/data/catalog.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/hand_cloud.h"
#include "core/ik/contacts_io.h"
#include "core/ik/ik_solver.h"
#include "core/sim/shake_test.h"
#include "render/camera.h"

namespace geomatch::app {

class InspectorState {
 public:
  explicit InspectorState(DataRoot data);

  // --- loading
  void LoadHand(const std::string& name_or_urdf);
  void LoadObject(const std::string& name_or_mesh);
  // Dispatches a dropped or opened file by its extension (.urdf, meshes, .json keypoints).
  void OpenFile(const std::filesystem::path& path);

  // --- keypoints
  void OpenKeypoints(const std::filesystem::path& path);
  // Validates and writes atomically; `path` empty: the file the annotation came from.
  void SaveKeypoints(const std::filesystem::path& path = {});
  void SuggestKeypoints();
  // Casts the ray (world) at the hand at its current pose; on a hit, snaps to the nearest
  // hand-graph vertex and assigns it to the selected slot (or the palm centre when
  // pick_palm). Returns whether it hit.
  bool Pick(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);
  // Casts the ray through pixel (px, py) of a width x height view of the current camera.
  bool PickPixel(int width, int height, float px, float py);
  KeypointEditor& editor() { return editor_; }
  const KeypointEditor& editor() const { return editor_; }
  int selected_slot = 0;
  bool pick_palm = false;

  // --- pose
  void SetJoint(int dof, double value);  // clamped to the joint's limits
  void ResetPose();
  const Eigen::VectorXd& joints() const { return joints_; }
  std::string PoseJson() const;
  void SetPoseJson(const std::string& text);  // {"q": [...]} or [...]; throws on bad input

  // --- IK: targets from a contacts file or from the current pose, solved with the current
  // annotation (so a fresh annotation can be tried before it is saved).
  void OpenContacts(const std::filesystem::path& path);
  // The current keypoint positions become the targets (pose the hand, capture, reset, solve).
  void TargetsFromPose();
  void SolveIk();
  void ClearIk();
  bool ik_penetration = false;
  int ik_restarts = 4;
  const std::optional<Eigen::Matrix<double, kNumKeypoints, 3>>& ik_targets() const { return ik_targets_; }
  const std::optional<IkResult>& ik_result() const { return ik_result_; }
  // Per-keypoint distance (metres) from the current pose's keypoints to the targets.
  Eigen::VectorXd IkErrors() const;
  int ik_version() const { return ik_version_; }

  // --- shake test (PROTOCOL "Evaluation protocol") of the current pose on the loaded object,
  // recorded so it can be played back: while shake_view is on, the scene shows the recorded
  // state at shake_time instead of the current pose.
  void RunShake();
  void ClearShake();
  const std::optional<ShakeResult>& shake() const { return shake_; }
  const SimOptions& shake_options() const { return shake_options_; }
  double shake_time = 0;  // s
  bool shake_view = true;
  // Object displacement (m) from its start to the frame at shake_time.
  double ShakeDisplacementNow() const;
  bool ShowingShake() const { return shake_ && shake_view && !shake_->frames.empty(); }

  // --- view
  render::OrbitCamera camera;
  bool show_cloud = true;
  bool show_keypoints = true;
  bool show_object = true;
  void FitView(float aspect);
  render::Scene BuildScene() const;

  const HandModel* hand() const { return hand_ ? &*hand_ : nullptr; }
  const std::filesystem::path& keypoint_file() const { return keypoint_file_; }
  const std::string& object_name() const { return object_name_; }
  const Eigen::Isometry3d& base() const { return base_; }
  const std::string& message() const { return message_; }
  void SetMessage(std::string text) { message_ = std::move(text); }

 private:
  std::vector<Eigen::Isometry3d> Transforms() const;
  DataRoot data_;
  std::optional<HandModel> hand_;
  std::unique_ptr<HandDrawable> hand_drawable_;
  HandCloud cloud_;
  Eigen::VectorXd joints_;
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  std::shared_ptr<const render::MeshGeometry> object_;
  std::shared_ptr<const TriMesh> object_mesh_;
  mutable std::shared_ptr<const SurfaceDistance> object_distance_;  // built on first use
  std::optional<Eigen::Matrix<double, kNumKeypoints, 3>> ik_targets_;
  std::vector<double> ik_weights_ = std::vector<double>(kNumKeypoints, 1.0);
  std::optional<IkResult> ik_result_;
  int ik_version_ = 0;
  std::optional<HandCollision> collision_;  // built on first shake test of a hand
  std::optional<SimObject> sim_object_;     // built on first shake test with an object
  SimOptions shake_options_;
  std::optional<ShakeResult> shake_;
  std::string object_name_;
  KeypointEditor editor_;
  std::filesystem::path keypoint_file_;
  std::string message_;
};

}  // namespace geomatch::app
