// The inspector as a grasp debugger: the grasps table (a grasps file with its eval report, or a
// data set's kept grasps), choosing and stepping through rows, the background recordings, the
// reasons in words, and the compare view.
#include <algorithm>
#include <cmath>

#include "app/inspector/grasp_explain.h"
#include "app/inspector/inspector_grasp_parts.h"
#include "core/common/error.h"
#include "core/eval/report_merge.h"
#include "core/hand/hand_ref.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {
namespace fs = std::filesystem;

namespace {

// What the table calls a hand: its name, or a URDF file's stem.
std::string HandLabel(const std::string& ref) { return IsUrdfPath(ref) ? fs::path(ref).stem().string() : ref; }

GraspRow RowOf(int index, const std::string& hand, const std::string& object, const std::string& method,
               const std::optional<GraspOutcome>& o, bool gravity) {
  GraspRow row;
  row.index = index;
  row.hand = hand;
  row.object = object;
  row.method = method;
  if (!o) return row;
  row.held = o->success;
  if (o->trials_count > 0) row.probability = double(o->trials_held) / o->trials_count;
  if (!gravity) row.settle = o->settle_displacement;  // the gravity test has no settle
  row.cause = o->cause;
  row.epsilon = o->epsilon;
  return row;
}

// A data set's stored test result (synth's "test" metrics) as a record, as far as it goes.
std::optional<GraspOutcome> OutcomeFromMetrics(const nlohmann::json& m, int index, const SimOptions& options) {
  if (!m.contains("test") || !m["test"].is_object()) return std::nullopt;
  const nlohmann::json& t = m["test"];
  GraspOutcome o;
  o.index = index;
  o.success = t.value("success", false);
  o.blew_up = t.value("blew_up", false);
  o.initial_penetration = t.value("initial_penetration_m", 0.0);
  o.contacts = t.value("contacts", 0);
  const nlohmann::json& d = t.contains("displacement_m") ? t["displacement_m"] : nlohmann::json::array();
  for (int k = 0; k < 6 && k < static_cast<int>(d.size()); ++k) {
    o.displacement[k] = d[k].is_number() ? d[k].get<double>() : INFINITY;
  }
  if (o.success) return o;
  if (o.blew_up) {
    o.cause = "blow-up";
  } else if (o.initial_penetration > options.max_initial_penetration) {
    o.cause = "penetration";
  } else {
    o.cause = "push";
    for (int k = 0; k < 6 && o.lost_at < 0; ++k) o.lost_at = o.displacement[k] >= options.success_displacement ? k : -1;
  }
  return o;
}

}  // namespace

bool InspectorState::grasps_from_dataset() const { return grasp_source_ && grasp_source_->dataset; }

const SimOptions& InspectorState::grasp_options() const {
  if (!grasp_source_) throw Error("open a grasps file first");
  return grasp_source_->options;
}

void InspectorState::OpenGrasps(const fs::path& path, const fs::path& report_path) {
  const GraspsFile file = ReadGraspsFile(path);
  auto source = std::make_unique<GraspSource>();
  source->file = path;
  if (!report_path.empty()) {
    EvalReport report = ReadReport(report_path);
    CheckReportCoversBatch(report, MakeBatchId(file.grasps, path.string()), report_path, path.string());
    source->report_file = report_path;
    source->protocol = report.protocol;
    source->engine = report.engine;
    source->settings = report.settings;
    source->outcomes.resize(file.grasps.size());
    for (GraspOutcome& o : report.grasps) source->outcomes[o.index] = std::move(o);
  }
  source->outcomes.resize(file.grasps.size());
  source->options = TestOptions(source->protocol, source->engine, source->settings);
  const bool gravity = source->options.protocol == Protocol::kGravity;
  std::vector<GraspRow> rows;
  for (size_t i = 0; i < file.grasps.size(); ++i) {
    GraspEntry g = file.grasps[i];
    const auto& o = source->outcomes[i];
    const std::string method = g.method.value_or(file.method.value_or(o ? o->method : ""));
    rows.push_back(RowOf(static_cast<int>(i), HandLabel(g.hand), g.object, method, o, gravity));
    g.hand = ResolveHandRef(g.hand, path);  // a URDF path in the file is relative to it
    source->entries.push_back(std::move(g));
  }
  SetGraspSource(std::move(source));
  table_.SetRows(std::move(rows));
  show_cloud = false;  // the graph points are for annotating; here they hide the contacts
  const GraspSource& s = *grasp_source_;
  message_ = "opened " + path.string() + ": " + std::to_string(s.entries.size()) + " grasps" +
             (report_path.empty() ? ", no report" : ", report " + report_path.string() + " (" + s.protocol + " on " + s.engine + ")");
}

void InspectorState::GraspsFromDataset() {
  auto source = std::make_unique<GraspSource>();
  source->dataset = true;
  source->file = dataset_->dir();
  const nlohmann::json& generator = dataset_->manifest().generator;
  if (generator.contains("shake") && generator["shake"].is_object()) {
    source->protocol = generator["shake"].value("protocol", source->protocol);
    source->engine = generator["shake"].value("engine", source->engine);
  }
  source->options = TestOptions(source->protocol, source->engine, {});
  const std::string method = generator.value("method", "");
  std::map<std::pair<std::string, std::string>, int> kept;
  std::vector<GraspRow> rows;
  // In the order `eval --dataset` tests them, so the indices are that report's too.
  for (const GraspRecord& r : dataset_->records()) {
    if (!r.kept) continue;
    const int index = static_cast<int>(source->entries.size());
    GraspEntry g;
    const std::string& hand_source = dataset_->manifest().hands.at(r.hand).source;
    g.hand = hand_source.empty() ? r.hand : ResolveHandRef(hand_source, dataset_->dir() / "manifest.json");
    g.object = dataset_->manifest().objects.at(r.object).source;
    g.q = r.q;
    source->entries.push_back(std::move(g));
    source->dataset_keys.push_back({r.hand, r.object, kept[{r.hand, r.object}]++});
    source->outcomes.push_back(OutcomeFromMetrics(r.metrics, index, source->options));
    rows.push_back(RowOf(index, r.hand, r.object, r.metrics.value("method", method), source->outcomes.back(),
                         source->options.protocol == Protocol::kGravity));
  }
  SetGraspSource(std::move(source));
  table_.SetRows(std::move(rows));
}

void InspectorState::SetGraspSource(std::unique_ptr<GraspSource> source) {
  ClearCompare();
  grasp_source_ = std::move(source);
  selected_row_ = -1;
}

void InspectorState::SortGrasps(GraspColumn column, bool ascending) { table_.SortBy(column, ascending); }

void InspectorState::FilterGrasps(const GraspFilter& filter) {
  table_.SetFilter(filter);
  const size_t shown = table_.VisibleRows().size();
  message_ = std::to_string(shown) + " of " + std::to_string(table_.rows().size()) + " grasps shown";
}

void InspectorState::SelectGrasp(int row) {
  if (!grasp_source_) throw Error("open a grasps file (or a data set) first");
  const GraspSource& src = *grasp_source_;
  if (row < 0 || row >= static_cast<int>(src.entries.size())) throw Error("there is no grasp row " + std::to_string(row));
  const double time = shake_time;  // stepping keeps the moment being looked at
  const GraspEntry& g = src.entries[row];
  if (src.dataset) {
    const GraspSource::DatasetKey& k = src.dataset_keys[row];
    ShowDatasetGrasp(k.hand, k.object, k.kept);
  } else {
    if (!hand_ || hand_key_ != g.hand) UseHand(g.hand, false, false);
    if (!object_mesh_ || object_name_ != g.object) UseObject(g.object, false);
    ShowPose(g.q);
  }
  selected_row_ = row;
  shake_options_ = src.options;
  ClearShake();
  shake_time = time;
  if (record_on_select) RequestRecording(g.q, row);
  const GraspRow& r = table_.rows()[row];
  message_ = "grasp #" + std::to_string(r.index) + ": " + r.hand + " on " + r.object +
             (r.method.empty() ? "" : " (" + r.method + ")") +
             (r.held ? (*r.held ? ", held" : ", failed: " + (r.cause.empty() ? "?" : r.cause)) : "") +
             (record_on_select ? "; recording..." : "");
}

void InspectorState::StepGrasp(int delta) {
  const int row = table_.Step(selected_row_, delta);
  if (row < 0) throw Error("no grasp is shown in the table");
  SelectGrasp(row);
}

const GraspOutcome* InspectorState::SelectedOutcome() const {
  if (!grasp_source_ || selected_row_ < 0) return nullptr;
  const auto& o = grasp_source_->outcomes[selected_row_];
  return o ? &*o : nullptr;
}

std::vector<std::string> InspectorState::Explain() const {
  std::vector<std::string> lines;
  const GraspOutcome* o = SelectedOutcome();
  const Recording* rec = recording_ && recording_->error.empty() ? recording_.get() : nullptr;
  if (o) {
    lines = ExplainOutcome(*o, grasp_source_->options);
  } else if (rec) {
    lines = ExplainOutcome(rec->outcome, rec->options);
    lines.insert(lines.begin(), "No eval record: from the test run here.");
  }
  if (o && rec && rec->result.success != o->success) {
    lines.push_back("The test run here gave another verdict (" +
                    (rec->result.success ? std::string("held") : rec->result.failure) +
                    "): another build, or other data, than the report's?");
  }
  if (!recording_error_.empty()) lines.push_back("The test could not run here: " + recording_error_);
  return lines;
}

void InspectorState::RequestRecording(const Eigen::VectorXd& q, int index) {
  ShakeJob job{hand_, object_mesh_, object_name_, q, shake_options_, index};
  recording_.reset();
  recording_error_.clear();
  recording_request_ = runner_.Submit(0, std::move(job));
}

void InspectorState::PollRecordings() {
  for (ShakeRunner::Finished& f : runner_.TakeFinished()) {
    const bool failed = !f.recording->error.empty();
    if (f.slot == 0 && f.id == recording_request_) {
      recording_request_ = 0;
      if (failed) {
        recording_error_ = f.recording->error;
        message_ = "the shake test could not run: " + recording_error_;
        continue;
      }
      recording_ = std::move(f.recording);
      shake_view = true;
      shake_time = std::min(shake_time, recording_->result.frames.empty() ? 0.0 : recording_->result.frames.back().time);
      constexpr std::string_view kWaiting = "; recording...";
      if (message_.ends_with(kWaiting)) message_.replace(message_.size() - kWaiting.size(), kWaiting.size(), "; recorded");
    } else if (f.slot == 1 && compare_ && f.id == compare_->request) {
      compare_->request = 0;
      if (failed) compare_->error = f.recording->error;
      else compare_->recording = std::move(f.recording);
    }
  }
}

void InspectorState::WaitForRecordings() {
  runner_.WaitIdle();
  PollRecordings();
}

InspectorState::RecordingState InspectorState::recording_state() const {
  if (recording_request_) return RecordingState::kRunning;
  if (recording_) return RecordingState::kReady;
  return recording_error_.empty() ? RecordingState::kNone : RecordingState::kFailed;
}

const char* InspectorState::RecordingStateName(RecordingState state) {
  switch (state) {
    case RecordingState::kNone: return "none";
    case RecordingState::kRunning: return "running";
    case RecordingState::kReady: return "ready";
    case RecordingState::kFailed: return "failed";
  }
  return "none";
}

void InspectorState::ShowFailureMoment() {
  if (!recording_ || recording_->result.frames.empty()) throw Error("no recording yet");
  const ShakeResult& r = recording_->result;
  const SimOptions& o = recording_->options;
  int window = r.lost_at;
  for (int k = 0; k < 6 && window < 0 && r.blew_up; ++k) window = std::isfinite(r.displacement[k]) ? -1 : k;
  size_t frame = 1;  // the start frame has no contacts yet: the first step's
  if (window >= 0) {
    frame = PhaseFrames(r, o, window).first;
  } else if (r.cause != FailureCause::kPenetration) {
    // Held: the settled grasp (the paper's test after the settle; gravity: the first trial's
    // last step, which PhaseAt still counts to it).
    frame = o.protocol == Protocol::kGenDexGrasp ? static_cast<size_t>(o.settle_steps) : PhaseFrames(r, o, 0).second - 2;
  }
  shake_time = r.frames[std::min(frame, r.frames.size() - 1)].time;
  shake_view = true;
}

void InspectorState::SetCompare(int row, Engine engine) {
  if (!grasp_source_) throw Error("open a grasps file (or a data set) first");
  const GraspSource& src = *grasp_source_;
  if (row < 0 || row >= static_cast<int>(src.entries.size())) throw Error("there is no grasp row " + std::to_string(row));
  const GraspEntry& g = src.entries[row];
  const CachedHand& hand = CacheHand(g.hand, false);
  const CachedObject& object = CacheObject(g.object, false);
  if (g.q.size() != PoseSize(*hand.model)) throw Error("grasp " + std::to_string(row) + " does not fit its hand");
  auto view = std::make_unique<CompareView>();
  view->row = row;
  view->engine = engine;
  view->hand = hand.model;
  view->drawable = hand.drawable;
  view->mesh = object.mesh;
  view->object = object.geometry;
  view->q = g.q;
  view->options = TestOptions(src.protocol, EngineName(engine), src.settings);
  view->request = runner_.Submit(1, ShakeJob{view->hand, view->mesh, g.object, g.q, view->options, row});
  compare_ = std::move(view);
  message_ = "comparing with grasp #" + std::to_string(table_.rows()[row].index) + " on " + EngineName(engine) + "; recording...";
}

void InspectorState::ClearCompare() { compare_.reset(); }

int InspectorState::compare_row() const { return compare_ ? compare_->row : -1; }

Engine InspectorState::compare_engine() const { return compare_ ? compare_->engine : Engine::kOde; }

InspectorState::RecordingState InspectorState::compare_state() const {
  if (!compare_) return RecordingState::kNone;
  if (compare_->request) return RecordingState::kRunning;
  if (compare_->recording) return RecordingState::kReady;
  return compare_->error.empty() ? RecordingState::kNone : RecordingState::kFailed;
}

const Recording* InspectorState::compare_recording() const { return compare_ ? compare_->recording.get() : nullptr; }

std::vector<std::string> InspectorState::ExplainCompare() const {
  if (!compare_) return {};
  if (!compare_->error.empty()) return {"The test could not run: " + compare_->error};
  if (!compare_->recording) return {"running..."};
  // The report's record when it is of this test (same engine); the run's own otherwise.
  const auto& reported = grasp_source_->outcomes[compare_->row];
  if (reported && EngineName(compare_->engine) == grasp_source_->engine) return ExplainOutcome(*reported, compare_->options);
  return ExplainOutcome(compare_->recording->outcome, compare_->options);
}

double InspectorState::NewtonsPerCm() const {
  double scale = 0;
  for (const Recording* r : {recording_.get(), compare_recording()}) {
    if (r && r->error.empty()) scale = std::max(scale, r->newtons_per_cm);
  }
  return scale > 0 ? scale : 1;
}

nlohmann::json InspectorState::Summary() const {
  const GraspFilter& f = table_.filter();
  nlohmann::json j = {{"rows", table_.rows().size()},
                      {"visible", table_.VisibleRows().size()},
                      {"filter", {{"failures_only", f.failures_only}, {"hand", f.hand}, {"method", f.method}, {"object", f.object}}},
                      {"recording", RecordingStateName(recording_state())},
                      {"time", shake_time},
                      {"message", message_}};
  if (selected_row_ >= 0) {
    const GraspRow& r = table_.rows()[selected_row_];
    j["selected"] = {{"row", selected_row_}, {"index", r.index}, {"hand", r.hand},  {"object", r.object},
                     {"method", r.method}, {"held", r.held ? nlohmann::json(*r.held) : nlohmann::json()}, {"cause", r.cause}};
    j["why"] = Explain();
  }
  if (ShowingShake()) {
    j["frames"] = recording_->result.frames.size();
    const ShakeFrame& now = FrameAt(recording_->result, shake_time);
    j["contacts_now"] = now.contacts.size();
    j["forces_now"] = std::count_if(now.contacts.begin(), now.contacts.end(),
                                    [](const FrameContact& c) { return c.force.norm() > 0; });
    j["penetrating_points"] = recording_->penetration.size();
    j["newtons_per_cm"] = NewtonsPerCm();
  }
  auto drawn = [](const render::Scene& scene) {
    nlohmann::json d = {{"meshes", scene.meshes.size()}, {"lines", scene.lines.size()}, {"points", scene.points.size()}};
    for (const render::TextDraw& t : scene.texts) d["texts"].push_back(t.text);
    for (const render::MarkerDraw& m : scene.markers) d["labels"].push_back(m.label);
    return d;
  };
  j["scene"] = drawn(BuildScene());
  if (compare_) {
    j["compare"] = {{"row", compare_->row}, {"engine", EngineName(compare_->engine)},
                    {"recording", RecordingStateName(compare_state())}, {"scene", drawn(BuildCompareScene())}};
  }
  return j;
}

}  // namespace geomatch::app
