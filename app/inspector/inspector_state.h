#pragma once
// Everything the inspector knows and can do, without a window: the loaded hand and object, the
// pose, the keypoint annotation, the camera, and the commands the GUI's buttons call. Tests
// drive this class directly. Commands throw geomatch::Error on bad input; the GUI shows it.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/inspector/grasp_overlay.h"
#include "app/inspector/grasp_table.h"
#include "app/inspector/keypoint_editor.h"
#include "app/inspector/shake_runner.h"
#include "scene/scene_builder.h"
#include "core/data/catalog.h"
#include "core/data/contact_labels.h"
#include "core/data/grasp_dataset.h"
#include "core/formats/contacts_file.h"
#include "core/geometry/kd_tree.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/hand_cloud.h"
#include "core/ik/ik_solver.h"
#include "core/sim/shake.h"
#include "render/camera.h"

namespace geomatch::app {

// Keypoint spheres' radius, as a fraction of the scene's diagonal (the selected one is larger).
inline constexpr float kKeypointMarkerRadius = 0.012f;

class InspectorState {
 public:
  explicit InspectorState(DataRoot data);
  ~InspectorState();  // waits for a background test still running

  // --- loading
  // Throws geomatch::Error, changing nothing, while the keypoint annotation has unsaved edits,
  // unless `discard_edits` (the GUI asks first).
  void LoadHand(const std::string& name_or_urdf, bool discard_edits = false);
  void LoadObject(const std::string& name_or_mesh);
  // Dispatches a dropped or opened file by its extension (.urdf, meshes, .json keypoints).
  void OpenFile(const std::filesystem::path& path);

  // --- keypoints
  void OpenKeypoints(const std::filesystem::path& path);
  // Validates and writes atomically; `path` empty: the file the annotation came from.
  void SaveKeypoints(const std::filesystem::path& path = {});
  void SuggestKeypoints();
  // Where Save writes for the loaded hand unless the user names a file: the file its keypoints
  // came from when that is the user's own, never a bundled one (assets/): for a URDF hand,
  // <hand>_keypoints.json beside the URDF if that folder is writable; otherwise that name in
  // the working directory.
  std::filesystem::path DefaultSavePath() const;
  // Casts the ray (world) at the hand at its current pose. A ray that meets a keypoint's sphere
  // before the hand selects that keypoint; otherwise, on a hit, it snaps to the nearest
  // hand-graph vertex and assigns it to the selected slot (or the palm centre when pick_palm),
  // then moves the selection to the next empty slot. Returns whether it hit anything.
  bool Pick(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);
  // The hand-graph vertex a click along the ray would pick, and its link (for the hover marker).
  std::optional<LinkPoint> Hover(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  std::optional<LinkPoint> HoverPixel(int width, int height, float px, float py) const;
  // Casts the ray through pixel (px, py) of a width x height view of the current camera.
  bool PickPixel(int width, int height, float px, float py);
  // Undo / redo of the annotation, with a status message that says what happened (a stale one
  // from the undone edit would mislead).
  void UndoKeypoints();
  void RedoKeypoints();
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

  // --- shake test (docs/PROTOCOL.md, "Evaluation protocol") of the current pose on the loaded object,
  // recorded so it can be played back: while shake_view is on, the scene shows the recorded
  // state at shake_time instead of the current pose. RunShake waits for it; a grasp chosen in
  // the table is tested in the background (PollRecordings takes the recording when it is ready).
  void RunShake();
  void ClearShake();
  const ShakeResult* shake() const { return recording_ ? &recording_->result : nullptr; }
  const Recording* recording() const { return recording_.get(); }
  const SimOptions& shake_options() const { return shake_options_; }
  // The physics test RunShake runs (clears a recording made with the other).
  void SetProtocol(Protocol protocol);
  void SetEngine(Engine engine);
  double shake_time = 0;  // s
  bool shake_view = true;
  // Object displacement (m) from its start to the frame at shake_time.
  double ShakeDisplacementNow() const;
  bool ShowingShake() const { return recording_ && shake_view && !recording_->result.frames.empty(); }

  // --- grasps: a grasps file (predict, baseline, `grasps join`) with its eval report when there
  // is one, or the kept grasps of the open data set, as a table. Choosing a row shows its hand,
  // object and pose at once (each hand and object loaded once) and re-runs its test in the
  // background under the report's protocol, engine and settings, for the recording.
  // Throws geomatch::Error for a report of another batch of grasps.
  void OpenGrasps(const std::filesystem::path& grasps, const std::filesystem::path& report = {});
  bool has_grasps() const { return grasp_source_ != nullptr; }
  bool grasps_from_dataset() const;
  const GraspTable& grasps() const { return table_; }
  void SortGrasps(GraspColumn column, bool ascending);
  void FilterGrasps(const GraspFilter& filter);
  void SelectGrasp(int row);  // a position in grasps().rows()
  void StepGrasp(int delta);  // to the next (delta > 0) or previous visible row
  int selected_grasp() const { return selected_row_; }
  // The report's record of the selected grasp (nullptr without a report or a selection).
  const GraspOutcome* SelectedOutcome() const;
  // Why the selected grasp failed or how it held, in words (grasp_explain.h).
  std::vector<std::string> Explain() const;
  const SimOptions& grasp_options() const;  // the test the report was made with
  bool record_on_select = true;             // off: choosing a row runs no test (benchmarks)

  // The background tests: PollRecordings takes finished ones (call it every frame);
  // WaitForRecordings blocks until none is queued or running, then polls.
  void PollRecordings();
  void WaitForRecordings();
  enum class RecordingState { kNone, kRunning, kReady, kFailed };
  RecordingState recording_state() const;
  static const char* RecordingStateName(RecordingState state);  // "none", "running", ...
  // Moves the recording's time to where it went wrong: the start of the push or trial that lost
  // the object (or blew up), the first step for the penetration gate, the settled grasp (after
  // the settle, or at the first gravity trial's end) when it held.
  void ShowFailureMoment();

  // --- side by side: a second grasp (or the same one under another engine) in a second view
  // with the same camera and recording time.
  void SetCompare(int row, Engine engine);
  void ClearCompare();
  bool comparing() const { return compare_ != nullptr; }
  int compare_row() const;
  Engine compare_engine() const;
  RecordingState compare_state() const;
  const Recording* compare_recording() const;
  std::vector<std::string> ExplainCompare() const;
  render::Scene BuildCompareScene() const;
  PhysicsOverlays overlays;
  // Newtons per cm of the force arrows, one scale for both views.
  double NewtonsPerCm() const;
  // What is shown, as JSON, for scripted tests (--state-file): the table's size and filter, the
  // chosen grasp and why it failed, the recording's state, the scene's captions and labels.
  nlohmann::json Summary() const;
  // --- data set browser (a folder from `geomatch synth`): step through the kept grasps of a
  // hand on an object; the hand is posed at the grasp, the object's cloud shows the grasp's
  // contact-map labels (docs/PROTOCOL.md, "Contact labels") as a heatmap.
  void OpenDataset(const std::filesystem::path& dir);
  const GraspDataset* dataset() const { return dataset_ ? &*dataset_ : nullptr; }
  // Kept grasp `index` (clamped) of `hand` on `object`; loads both when they change.
  void ShowDatasetGrasp(const std::string& hand, const std::string& object, int index);
  const GraspRecord* dataset_grasp() const { return dataset_grasp_; }
  int dataset_index() const { return dataset_index_; }
  // Which labels the heatmap shows: -1 all keypoints (any contact), 0..5 one keypoint.
  void SetLabelKeypoint(int keypoint);
  int label_keypoint() const { return label_keypoint_; }
  const std::optional<ContactLabels>& labels() const { return labels_; }

  // --- predictions (`geomatch predict --maps maps.json`): heatmaps of P_F(., i) for any keypoint
  // and a stepper through the autoregressive choice of one grasp: step 0 shows P_F(., 0) and
  // keypoint 0's chosen vertex, step k (1..5) module M_k's marginal given contacts 0..k-1 and
  // its choice, step 6 the IK pose with all six contacts.
  void OpenPrediction(const std::filesystem::path& maps);
  bool has_prediction() const { return prediction_points_.rows() > 0; }
  int prediction_grasps() const { return static_cast<int>(prediction_.size()); }
  // Shows grasp g (by its position in the file) at step (0..6); -1 keypoint: step's own map.
  void ShowPredictionStep(int grasp, int step);
  void ShowLikelihood(int keypoint);  // P_F(., keypoint) alone, hand at rest
  int prediction_grasp() const { return prediction_grasp_; }
  int prediction_step() const { return prediction_step_; }
  int prediction_rank(int grasp) const { return prediction_.at(grasp).rank; }

  // A scalar field over a point cloud, drawn as a heatmap with a colour bar.
  struct Heatmap {
    Points points;
    std::vector<float> values;
    std::string title;
  };
  const std::optional<Heatmap>& heatmap() const { return heatmap_; }

  // --- view
  render::OrbitCamera camera;
  bool show_cloud = true;
  bool show_keypoints = true;
  bool show_object = true;
  bool paint_heatmap = true;  // a heatmap coloured on the object's surface (false: dots at the cloud's points)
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
  // Throws unless `values` is a pose of the loaded hand (size, finite, rotation columns).
  void CheckShownPose(const Eigen::VectorXd& values, const std::string& what) const;
  void ShowPose(const Eigen::VectorXd& q);
  DataRoot data_;
  // Hands and objects loaded once each (by the name or path they were loaded with), so that
  // stepping through grasps only poses them.
  struct CachedHand {
    std::shared_ptr<const HandModel> model;
    HandCloud cloud;
    std::shared_ptr<const HandDrawable> drawable;
  };
  struct CachedObject {
    std::shared_ptr<const TriMesh> mesh;
    std::shared_ptr<const render::MeshGeometry> geometry;
  };
  const CachedHand& CacheHand(const std::string& ref, bool reload);
  const CachedObject& CacheObject(const std::string& name, bool reload);
  void UseHand(const std::string& ref, bool reload, bool discard_edits);
  void UseObject(const std::string& name, bool reload);
  std::map<std::string, CachedHand> hand_cache_;
  std::map<std::string, CachedObject> object_cache_;
  std::string hand_key_;  // the cache key of the hand shown
  std::shared_ptr<const HandModel> hand_;
  std::shared_ptr<const HandDrawable> hand_drawable_;
  HandCloud cloud_;
  Eigen::VectorXd joints_;
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  std::shared_ptr<const render::MeshGeometry> object_;
  std::shared_ptr<const TriMesh> object_mesh_;
  mutable std::shared_ptr<const SurfaceDistance> object_distance_;  // built on first use
  std::optional<Eigen::Matrix<double, kNumKeypoints, 3>> ik_targets_;
  std::vector<double> ik_weights_ = std::vector<double>(kNumKeypoints, 1.0);
  std::optional<Eigen::Matrix<double, kNumKeypoints, 3>> ik_normals_;  // from a contacts file: palm starts
  std::optional<IkResult> ik_result_;
  int ik_version_ = 0;
  SimOptions shake_options_ = ProtocolOptions(Protocol::kGenDexGrasp);
  ShakeRunner runner_;
  std::shared_ptr<const Recording> recording_;
  uint64_t recording_request_ = 0;  // the background test whose recording the main view waits for
  std::string recording_error_;
  void RequestRecording(const Eigen::VectorXd& q, int index);
  // The grasps table's source: the entries (hand refs as LoadHand takes them) and their records.
  struct GraspSource;
  std::unique_ptr<GraspSource> grasp_source_;
  GraspTable table_;
  int selected_row_ = -1;
  void SetGraspSource(std::unique_ptr<GraspSource> source);
  struct CompareView;
  std::unique_ptr<CompareView> compare_;
  std::optional<GraspDataset> dataset_;
  const GraspRecord* dataset_grasp_ = nullptr;
  struct LabelSource {  // what the labels of one hand on one object of the data set need
    std::string hand, object;
    KeypointSet keypoints;
    Points points;
    KdTree tree;
  };
  std::unique_ptr<LabelSource> label_source_;
  int dataset_index_ = 0;
  int label_keypoint_ = -1;
  std::optional<ContactLabels> labels_;
  std::optional<Heatmap> heatmap_;
  // The object painted with the heatmap's values, made again when they change.
  std::shared_ptr<const render::MeshGeometry> PaintedObject() const;
  mutable std::shared_ptr<const render::MeshGeometry> painted_;
  mutable std::vector<float> painted_values_;
  void UpdateLabelHeatmap();
  void GraspsFromDataset();  // the open data set's kept grasps become the grasps table
  struct PredictedSteps {
    int rank = 0;
    std::array<int, kNumKeypoints> vertex{};
    std::vector<std::vector<float>> marginals;  // 5 x N
    std::vector<double> q;
  };
  Points prediction_points_;
  std::vector<std::vector<float>> prediction_likelihood_;  // 6 x N
  std::vector<PredictedSteps> prediction_;
  int prediction_grasp_ = -1, prediction_step_ = 0;
  std::vector<std::pair<int, std::string>> prediction_markers_;  // object vertex, label
  std::string object_name_;
  KeypointEditor editor_;
  std::filesystem::path keypoint_file_;
  std::string message_;
};

}  // namespace geomatch::app
