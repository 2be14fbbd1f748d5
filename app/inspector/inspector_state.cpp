#include "app/inspector/inspector_state.h"

#include <algorithm>

#include "app/inspector/inspector_grasp_parts.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/formats/likelihood_maps_file.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/ray_pick.h"
#include "core/hand/keypoint_suggest.h"
#include "core/hand/kinematics.h"
#include "core/geometry/kd_tree.h"

namespace geomatch::app {
namespace fs = std::filesystem;

InspectorState::InspectorState(DataRoot data) : data_(std::move(data)) {}

InspectorState::~InspectorState() = default;

const InspectorState::CachedHand& InspectorState::CacheHand(const std::string& ref, bool reload) {
  auto it = hand_cache_.find(ref);
  if (it != hand_cache_.end() && !reload) return it->second;
  auto hand = std::make_shared<const HandModel>(geomatch::LoadHand(ref, data_));
  CachedHand cached{hand, SampleHandCloud(*hand, RestPose(*hand), kHandCloudSize, kHandCloudSeed),
                    std::make_shared<const HandDrawable>(*hand)};
  return hand_cache_[ref] = std::move(cached);
}

const InspectorState::CachedObject& InspectorState::CacheObject(const std::string& name, bool reload) {
  auto it = object_cache_.find(name);
  if (it != object_cache_.end() && !reload) return it->second;
  auto mesh = std::make_shared<const TriMesh>(LoadMesh(ResolveObject(name, data_)));
  CachedObject cached{mesh, ToGeometry(*mesh)};
  return object_cache_[name] = std::move(cached);
}

void InspectorState::LoadHand(const std::string& name_or_urdf, bool discard_edits) {
  UseHand(name_or_urdf, /*reload=*/true, discard_edits);
  selected_row_ = -1;  // the table's grasp is no longer what is shown
}

void InspectorState::UseHand(const std::string& ref, bool reload, bool discard_edits) {
  if (hand_ && editor_.Dirty() && !discard_edits) {
    throw Error("unsaved keypoint edits for " + hand_->name() + ": save them first, or discard them");
  }
  const CachedHand& cached = CacheHand(ref, reload);
  hand_ = cached.model;
  cloud_ = cached.cloud;
  hand_drawable_ = cached.drawable;
  hand_key_ = ref;
  joints_ = hand_->RestJoints();
  base_ = Eigen::Isometry3d::Identity();
  ClearIk();
  ClearShake();
  heatmap_.reset();
  labels_.reset();
  dataset_grasp_ = nullptr;
  prediction_markers_.clear();
  keypoint_file_.clear();
  editor_.Reset();
  if (const auto file = DefaultKeypointFile(*hand_)) {
    OpenKeypoints(*file);
  }
  message_ = "loaded hand " + hand_->name() + " (" + std::to_string(hand_->NumDof()) + " DOF)" +
             (keypoint_file_.empty() ? ", no keypoints yet" : ", keypoints from " + keypoint_file_.string());
}

void InspectorState::LoadObject(const std::string& name_or_mesh) {
  UseObject(name_or_mesh, /*reload=*/true);
  selected_row_ = -1;
}

void InspectorState::UseObject(const std::string& name_or_mesh, bool reload) {
  const CachedObject& cached = CacheObject(name_or_mesh, reload);
  object_ = cached.geometry;
  object_mesh_ = cached.mesh;
  object_distance_.reset();
  painted_.reset();
  ClearShake();
  heatmap_.reset();
  labels_.reset();
  dataset_grasp_ = nullptr;
  prediction_markers_.clear();
  object_name_ = name_or_mesh;
  message_ = "loaded object " + name_or_mesh;
}

void InspectorState::OpenFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".urdf") {
    LoadHand(path.string());
  } else if (ext == ".json") {
    // Contacts files have a "contacts" array; anything else is taken for keypoints.
    const nlohmann::json j = ReadJsonFile(path);
    if (j.is_object() && j.contains("contacts")) {
      OpenContacts(path);
    } else {
      OpenKeypoints(path);
    }
  } else if (ext == ".stl" || ext == ".obj" || ext == ".ply" || ext == ".dae" || ext == ".off") {
    LoadObject(path.string());
  } else {
    ThrowFileError(path, "cannot open this kind of file (URDF, mesh or keypoint JSON)");
  }
}


std::vector<Eigen::Isometry3d> InspectorState::Transforms() const {
  if (ShowingShake()) return FrameAt(recording_->result, shake_time).links;
  return LinkTransforms(*hand_, MakePose(*hand_, base_, joints_));
}

void InspectorState::OpenContacts(const fs::path& path) {
  if (!hand_) throw Error("load a hand before contacts");
  const ContactSet c = ReadContacts(path);
  if (!c.hand.empty() && !HandMatches(c.hand, path, *hand_)) {
    ThrowFileError(path, "contacts are for hand '" + c.hand + "', not '" + hand_->name() + "'");
  }
  if (!c.object.empty() && c.object != object_name_) LoadObject(c.object);
  IkProblem problem;
  if (c.has_normals) {
    problem = ContactProblem(c.points, c.normals);
  } else {
    problem.targets = c.points;
  }
  ik_targets_ = problem.targets;
  ik_normals_ = problem.normals;
  ik_weights_ = c.weights;
  ik_result_.reset();
  ++ik_version_;
  message_ = "IK targets from " + path.string() + (c.has_normals ? " (5 mm out along the normals)" : "");
}

void InspectorState::TargetsFromPose() {
  if (!hand_) throw Error("no hand loaded");
  const KeypointSet set = editor_.ToSet(hand_->name());
  ik_targets_ = KeypointPositions(*hand_, set, Transforms());
  ik_normals_.reset();
  ik_weights_.assign(kNumKeypoints, 1.0);
  ik_result_.reset();
  ++ik_version_;
  message_ = "IK targets: the keypoints at the current pose; change the pose, then solve";
}

void InspectorState::SolveIk() {
  if (!hand_) throw Error("no hand loaded");
  if (!ik_targets_) throw Error("no IK targets: open a contacts file or take them from the pose");
  const KeypointSet set = editor_.ToSet(hand_->name());
  if (!set.palm_center) throw Error("IK needs a palm centre: pick one in the keypoint panel");
  IkOptions options;
  options.restarts = std::max(1, ik_restarts);
  options.penetration = ik_penetration && object_mesh_;
  const IkSolver solver(*hand_, set, options);
  IkProblem problem;
  problem.targets = *ik_targets_;
  problem.normals = ik_normals_;  // as `geomatch ik` does with the same file
  problem.weights = ik_weights_;
  if (object_mesh_) {
    problem.object_centre = Bounds(*object_mesh_).center();
    if (!object_distance_) object_distance_ = std::make_shared<const SurfaceDistance>(*object_mesh_);
    problem.object_surface = object_distance_.get();
  }
  const IkResult r = solver.Solve(problem);
  base_ = BaseTransform(r.q);
  joints_ = r.q.tail(hand_->NumDof());
  ClearShake();
  ik_result_ = r;
  ++ik_version_;
  char text[160];
  std::snprintf(text, sizeof text, "IK: max error %.2f mm, %d iterations, %d start(s), %.1f ms (%s)",
                1000 * r.max_error, r.iterations, r.starts, 1000 * r.seconds, r.termination.c_str());
  message_ = text;
}

void InspectorState::SetProtocol(Protocol protocol) {
  if (protocol == shake_options_.protocol) return;
  shake_options_ = ProtocolOptions(protocol, shake_options_.engine);
  ClearShake();
}

void InspectorState::SetEngine(Engine engine) {
  if (engine == shake_options_.engine) return;
  shake_options_ = ProtocolOptions(shake_options_.protocol, engine);
  ClearShake();
}

void InspectorState::RunShake() {
  if (!hand_) throw Error("no hand loaded");
  if (!object_mesh_) throw Error("the shake test needs an object: load one");
  RequestRecording(MakePose(*hand_, base_, joints_), std::max(selected_row_, 0));
  WaitForRecordings();
  if (!recording_) throw Error(recording_error_.empty() ? "the shake test did not finish" : recording_error_);
  shake_time = 0;
  shake_view = true;
  const ShakeResult& r = recording_->result;
  char text[200];
  std::snprintf(text, sizeof text, "shake test: %s%s (%.2f s wall, %zu frames)", r.success ? "held" : "FAILED: ",
                r.success ? "" : r.failure.c_str(), r.seconds, r.frames.size());
  message_ = text;
}

void InspectorState::ClearShake() {
  recording_.reset();
  recording_request_ = 0;  // a test still running is of another pose: its recording is dropped
  recording_error_.clear();
  shake_time = 0;
}

double InspectorState::ShakeDisplacementNow() const {
  const ShakeResult* r = shake();
  if (!r || r->frames.empty()) return 0;
  return (FrameAt(*r, shake_time).object.translation() - r->frames.front().object.translation()).norm();
}

void InspectorState::OpenDataset(const fs::path& dir) {
  GraspDataset d = GraspDataset::Open(dir);
  int kept = 0;
  for (const GraspRecord& r : d.records()) kept += r.kept;
  dataset_ = std::move(d);
  dataset_grasp_ = nullptr;
  label_source_.reset();
  labels_.reset();
  heatmap_.reset();
  GraspsFromDataset();
  message_ = "opened data set " + dir.string() + ": " + std::to_string(dataset_->manifest().hands.size()) + " hand(s), " +
             std::to_string(dataset_->manifest().objects.size()) + " object(s), " + std::to_string(kept) + " kept grasps";
}

void InspectorState::ShowDatasetGrasp(const std::string& hand, const std::string& object, int index) {
  if (!dataset_) throw Error("open a data set first");
  const auto kept = dataset_->Kept(hand, object);
  if (kept.empty()) throw Error("the data set has no kept grasps of '" + hand + "' on '" + object + "'");
  index = std::clamp(index, 0, static_cast<int>(kept.size()) - 1);
  const GraspRecord& r = *kept[index];
  selected_row_ = -1;  // SelectGrasp sets it again when the table chose this grasp
  if (!hand_ || hand_->name() != hand) {
    const std::string& source = dataset_->manifest().hands.at(hand).source;
    UseHand(source.empty() ? hand : ResolveHandRef(source, dataset_->dir() / "manifest.json"), false, false);
  }
  const std::string& source = dataset_->manifest().objects.at(object).source;
  if (object_name_ != source) UseObject(source, false);
  SetPoseJson(nlohmann::json({{"q", std::vector<double>(r.q.data(), r.q.data() + r.q.size())}}).dump());
  // Labels from the keypoints the data set was made with, on its own object cloud; both are
  // read once per hand and object, not at every step.
  if (!label_source_ || label_source_->hand != hand || label_source_->object != object) {
    const PointCloud cloud = dataset_->Cloud(object);
    label_source_ = std::make_unique<LabelSource>(LabelSource{
        hand, object,
        KeypointsFromJson(dataset_->manifest().hands.at(hand).keypoints, *hand_, dataset_->dir().string() + " manifest"),
        cloud.points, KdTree(cloud.points)});
  }
  labels_ = ComputeContactLabels(label_source_->tree,
                                 KeypointPositions(*hand_, label_source_->keypoints, LinkTransforms(*hand_, r.q)));
  heatmap_ = Heatmap{label_source_->points, {}, ""};
  dataset_grasp_ = &r;
  dataset_index_ = index;
  UpdateLabelHeatmap();
  message_ = "grasp " + std::to_string(index + 1) + "/" + std::to_string(kept.size()) + " of " + hand + " on " + object +
             " (attempt " + std::to_string(r.attempt) + ")";
}

void InspectorState::OpenPrediction(const fs::path& path) {
  LikelihoodMaps maps = ReadLikelihoodMaps(path);
  std::vector<PredictedSteps> grasps;
  for (MapsGrasp& g : maps.grasps) {
    PredictedSteps s;
    s.rank = g.rank;
    s.vertex = g.vertex;
    s.marginals = std::move(g.marginals);
    s.q = std::move(g.q);
    grasps.push_back(std::move(s));
  }
  if (!hand_ || !HandMatches(maps.hand, path, *hand_)) LoadHand(ResolveHandRef(maps.hand, path));
  if (object_name_ != maps.object) LoadObject(maps.object);
  prediction_points_ = maps.points;
  prediction_likelihood_ = std::move(maps.likelihood);
  prediction_ = std::move(grasps);
  prediction_grasp_ = -1;
  ShowLikelihood(0);
  message_ = "opened predictions " + path.string() + ": " + std::to_string(prediction_.size()) + " grasps";
}

void InspectorState::ShowLikelihood(int keypoint) {
  if (prediction_likelihood_.empty()) throw Error("open a predictions file first");
  keypoint = std::clamp(keypoint, 0, kNumKeypoints - 1);
  heatmap_ = Heatmap{prediction_points_, prediction_likelihood_[keypoint], "P_F, keypoint " + std::to_string(keypoint)};
  prediction_markers_.clear();
  prediction_grasp_ = -1;
}

void InspectorState::ShowPredictionStep(int grasp, int step) {
  if (prediction_.empty()) throw Error("open a predictions file with grasps first");
  grasp = std::clamp(grasp, 0, static_cast<int>(prediction_.size()) - 1);
  step = std::clamp(step, 0, kNumKeypoints);
  const PredictedSteps& g = prediction_[grasp];
  prediction_grasp_ = grasp;
  prediction_step_ = step;
  prediction_markers_.clear();
  for (int i = 0; i <= std::min(step, kNumKeypoints - 1); ++i) prediction_markers_.emplace_back(g.vertex[i], "C" + std::to_string(i));
  if (step == 0) {
    heatmap_ = Heatmap{prediction_points_, prediction_likelihood_[0], "P_F, keypoint 0 (rank " + std::to_string(g.rank) + ")"};
  } else if (step < kNumKeypoints) {
    heatmap_ = Heatmap{prediction_points_, g.marginals[step - 1], "M_" + std::to_string(step) + " given C0..C" + std::to_string(step - 1)};
  } else {
    heatmap_ = Heatmap{prediction_points_, prediction_likelihood_[0], "IK pose, all contacts"};
    SetPoseJson(nlohmann::json({{"q", g.q}}).dump());
    return;
  }
  // Until the IK step the hand stands beside the object at rest, its step's keypoint selected,
  // so keypoint k and contact Ck can be compared side by side.
  ResetPose();
  if (hand_) {
    const PointCloud rest = HandCloudInWorld(cloud_, Transforms());
    const double gap = prediction_points_.col(0).maxCoeff() - rest.points.col(0).minCoeff();
    base_.translation() = Eigen::Vector3d(gap + 0.05, 0, 0);
    selected_slot = step;
    pick_palm = false;
  }
}

void InspectorState::SetLabelKeypoint(int keypoint) {
  label_keypoint_ = std::clamp(keypoint, -1, kNumKeypoints - 1);
  UpdateLabelHeatmap();
}

void InspectorState::UpdateLabelHeatmap() {
  if (!labels_ || !heatmap_) return;
  const Eigen::MatrixXf map = labels_->Map(static_cast<int>(heatmap_->points.rows()));
  const Eigen::VectorXf v = label_keypoint_ < 0 ? Eigen::VectorXf(map.rowwise().maxCoeff()) : Eigen::VectorXf(map.col(label_keypoint_));
  heatmap_->values.assign(v.data(), v.data() + v.size());
  heatmap_->title = label_keypoint_ < 0 ? "contact labels" : "contact labels, keypoint " + std::to_string(label_keypoint_);
}

void InspectorState::ClearIk() {
  ik_targets_.reset();
  ik_normals_.reset();
  ik_result_.reset();
  ++ik_version_;
}

Eigen::VectorXd InspectorState::IkErrors() const {
  if (!hand_ || !ik_targets_ || !editor_.Complete()) return {};
  const auto p = KeypointPositions(*hand_, editor_.ToSet(hand_->name()), Transforms());
  return (p - *ik_targets_).rowwise().norm();
}


void InspectorState::SetJoint(int dof, double value) {
  if (!hand_ || dof < 0 || dof >= hand_->NumDof()) return;
  const double clamped = std::clamp(value, hand_->LowerLimits()[dof], hand_->UpperLimits()[dof]);
  if (clamped != joints_[dof]) ClearShake();  // the recording was of another pose
  joints_[dof] = clamped;
}

void InspectorState::ResetPose() {
  if (!hand_) return;
  joints_ = hand_->RestJoints();
  base_ = Eigen::Isometry3d::Identity();
  ClearShake();
}

std::string InspectorState::PoseJson() const {
  if (!hand_) return "{}";
  const Eigen::VectorXd q = MakePose(*hand_, base_, joints_);
  return nlohmann::json({{"hand", hand_->name()}, {"q", std::vector<double>(q.data(), q.data() + q.size())}}).dump();
}

void InspectorState::SetPoseJson(const std::string& text) {
  if (!hand_) throw Error("no hand loaded");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw Error("pasted pose is not JSON");
  }
  const nlohmann::json& q = j.is_object() && j.contains("q") ? j["q"] : j;
  if (!q.is_array()) throw Error("pasted pose needs " + std::to_string(PoseSize(*hand_)) + " numbers for " + hand_->name());
  Eigen::VectorXd values(q.size());
  for (size_t i = 0; i < q.size(); ++i) {
    if (!q[i].is_number()) throw Error("pasted pose has a non-number at " + std::to_string(i));
    values[i] = q[i].get<double>();
  }
  CheckShownPose(values, "pasted pose");
  base_ = BaseTransform(values);
  ClearShake();
  for (int d = 0; d < hand_->NumDof(); ++d) SetJoint(d, values[kPoseJoints + d]);
  message_ = "pose pasted";
}

void InspectorState::CheckShownPose(const Eigen::VectorXd& values, const std::string& what) const {
  if (values.size() != PoseSize(*hand_)) {
    throw Error(what + " needs " + std::to_string(PoseSize(*hand_)) + " numbers for " + hand_->name());
  }
  if (!values.allFinite()) throw Error(what + " has non-finite values");
  if (values.segment<3>(kPoseRotation).norm() < 1e-9 || values.segment<3>(kPoseRotation + 3).norm() < 1e-9) {
    throw Error(what + " has a zero rotation column");
  }
}

void InspectorState::ShowPose(const Eigen::VectorXd& q) {
  CheckShownPose(q, "the grasp's pose");
  base_ = BaseTransform(q);
  joints_ = q.tail(hand_->NumDof());  // as tested, not clamped to the limits
  ClearShake();
}

}  // namespace geomatch::app
