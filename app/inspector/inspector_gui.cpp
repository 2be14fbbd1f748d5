#include "app/inspector/inspector_gui.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>

#include "app/inspector/inspector_state.h"
#include "app/inspector/recent_files.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "render/gl_context.h"
#include "render/renderer.h"

namespace geomatch::app {
namespace {

constexpr float kPanelWidth = 350;
constexpr float kStatusHeight = 26;

struct Gui {
  Gui(InspectorState& s, render::Renderer& r, const InspectorOptions& o)
      : state(s), renderer(r), hand_input(o.hand), object_input(o.object) {}
  InspectorState& state;
  render::Renderer& renderer;
  RecentFiles recent;
  std::string hand_input, object_input, save_path, contacts_path, dataset_path, prediction_path;
  int likelihood_keypoint = 0;
  int dataset_hand = 0, dataset_object = 0;
  bool error = false;
  bool confirm_close = false;
  bool want_quit = false;
  int view_w = 0, view_h = 0;
  std::string last_signature;
  unsigned texture = 0;
  bool fit_pending = true;
  // While the view keeps changing (orbiting, sliding a joint), frames are drawn at a reduced
  // resolution and shown scaled up; the first still frame is drawn at full resolution again.
  bool moving = false;
  bool sharp = false;
  bool shake_playing = false;
  float shake_speed = 1.0f;  // playback speed, x real time
};

constexpr float kMovingScale = 0.6f;

// Runs a command; a geomatch::Error becomes the status message instead of a crash.
template <typename F>
void Try(Gui& gui, F&& f) {
  try {
    f();
    gui.error = false;
  } catch (const std::exception& e) {
    gui.state.SetMessage(e.what());
    gui.error = true;
  }
}

std::string Signature(const Gui& gui) {
  const InspectorState& s = gui.state;
  std::string sig;
  const auto& c = s.camera;
  for (float v : {c.target.x(), c.target.y(), c.target.z(), c.distance, c.azimuth, c.elevation}) {
    sig += std::to_string(v) + ",";
  }
  for (int i = 0; i < s.joints().size(); ++i) sig += std::to_string(s.joints()[i]) + ",";
  const Eigen::Matrix4d base = s.base().matrix();
  for (int i = 0; i < 12; ++i) sig += std::to_string(base(i % 3, i / 3)) + ",";
  sig += "ik" + std::to_string(s.ik_version()) + ",";
  sig += "pred" + std::to_string(s.prediction_grasp()) + "/" + std::to_string(s.prediction_step()) +
         (s.heatmap() ? s.heatmap()->title : "") + ",";
  sig += "ds" + std::to_string(s.dataset_grasp() ? s.dataset_grasp()->attempt : -1) + "/" +
         std::to_string(s.label_keypoint()) + (s.heatmap() ? "h" : "") + ",";
  if (s.shake()) sig += "shake" + std::to_string(s.shake()->seconds) + std::to_string(s.shake_time) + std::to_string(s.shake_view);
  sig += std::to_string(s.editor().version()) + "|" + std::to_string(s.selected_slot) + s.object_name() +
         std::to_string(s.pick_palm) + std::to_string(s.show_cloud) + std::to_string(s.show_keypoints) +
         std::to_string(s.show_object) + std::to_string(gui.view_w) + "x" + std::to_string(gui.view_h) +
         (s.hand() ? s.hand()->name() : "");
  return sig;
}

void FilesPanel(Gui& gui) {
  if (!ImGui::CollapsingHeader("Files", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::InputTextWithHint("##hand", "hand name or URDF", &gui.hand_input);
  ImGui::SameLine();
  if (ImGui::Button("Load hand")) {
    Try(gui, [&] {
      gui.state.LoadHand(gui.hand_input);
      gui.recent.Add(gui.hand_input);
      gui.fit_pending = true;
    });
  }
  ImGui::InputTextWithHint("##object", "object name or mesh", &gui.object_input);
  ImGui::SameLine();
  if (ImGui::Button("Load object")) {
    Try(gui, [&] {
      gui.state.LoadObject(gui.object_input);
      gui.recent.Add(gui.object_input);
      gui.fit_pending = true;
    });
  }
  if (!gui.recent.items().empty() && ImGui::TreeNode("Recent")) {
    for (const std::string& item : std::vector<std::string>(gui.recent.items())) {
      if (ImGui::Selectable(item.c_str())) {
        Try(gui, [&] {
          gui.state.OpenFile(item);
          gui.recent.Add(item);
          gui.fit_pending = true;
        });
      }
    }
    ImGui::TreePop();
  }
  ImGui::TextDisabled("Drop URDF, mesh or keypoint files on the window.");
}

void KeypointPanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (!ImGui::CollapsingHeader("Keypoints", ImGuiTreeNodeFlags_DefaultOpen) || !s.hand()) return;
  ImGui::TextWrapped("Select a slot, then click the hand to place it (snaps to the nearest graph vertex).");
  const Annotation& a = s.editor().annotation();
  for (int i = 0; i < kNumKeypoints; ++i) {
    ImGui::PushID(i);
    const std::string label = std::to_string(i) + ": " + (a.slots[i] ? a.slots[i]->link : std::string("(empty)"));
    if (ImGui::Selectable(label.c_str(), !s.pick_palm && s.selected_slot == i, 0, ImVec2(200, 0))) {
      s.selected_slot = i;
      s.pick_palm = false;
    }
    ImGui::SameLine();
    if (ImGui::ArrowButton("up", ImGuiDir_Up) && i > 0) {
      s.editor().Move(i, i - 1);
      s.selected_slot = i - 1;
    }
    ImGui::SameLine();
    if (ImGui::ArrowButton("down", ImGuiDir_Down) && i + 1 < kNumKeypoints) {
      s.editor().Move(i, i + 1);
      s.selected_slot = i + 1;
    }
    ImGui::SameLine();
    if (ImGui::SmallButton("clear")) s.editor().Clear(i);
    ImGui::PopID();
  }
  const std::string palm = std::string("palm centre: ") + (a.palm ? a.palm->link : "(none)");
  if (ImGui::Selectable(palm.c_str(), s.pick_palm)) s.pick_palm = true;
  if (ImGui::Button("Suggest")) Try(gui, [&] { s.SuggestKeypoints(); });
  ImGui::SameLine();
  ImGui::BeginDisabled(!s.editor().CanUndo());
  if (ImGui::Button("Undo")) s.editor().Undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!s.editor().CanRedo());
  if (ImGui::Button("Redo")) s.editor().Redo();
  ImGui::EndDisabled();
  if (gui.save_path.empty()) gui.save_path = s.keypoint_file().string();
  ImGui::InputTextWithHint("##save", "keypoint file (.json)", &gui.save_path);
  if (ImGui::Button(s.editor().Dirty() ? "Save *" : "Save")) Try(gui, [&] { s.SaveKeypoints(gui.save_path); });
  ImGui::SameLine();
  if (ImGui::Button("Open")) Try(gui, [&] { s.OpenKeypoints(gui.save_path); });
}

void JointPanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (!ImGui::CollapsingHeader("Joints") || !s.hand()) return;
  const HandModel& hand = *s.hand();
  for (int d = 0; d < hand.NumDof(); ++d) {
    const Joint& j = hand.joints()[hand.DofJoint(d)];
    float v = static_cast<float>(s.joints()[d]);
    if (ImGui::SliderFloat(j.name.c_str(), &v, static_cast<float>(j.lower), static_cast<float>(j.upper))) {
      s.SetJoint(d, v);
    }
  }
  if (ImGui::Button("Rest pose")) s.ResetPose();
  ImGui::SameLine();
  if (ImGui::Button("Copy q")) ImGui::SetClipboardText(s.PoseJson().c_str());
  ImGui::SameLine();
  if (ImGui::Button("Paste q")) {
    const char* clip = ImGui::GetClipboardText();
    Try(gui, [&] { s.SetPoseJson(clip ? clip : ""); });
  }
  ImGui::TextWrapped("q (MultiDex order): %s", s.PoseJson().c_str());
}

void IkPanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (s.ik_targets()) ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Inverse kinematics") || !s.hand()) return;
  ImGui::TextWrapped("Targets (blue, T0-T5) from a contacts file, or from the keypoints at the current pose; "
                     "Solve moves the hand so its keypoints reach them. Lines show what is left.");
  ImGui::InputTextWithHint("##contacts", "contacts file (.json)", &gui.contacts_path);
  ImGui::SameLine();
  if (ImGui::Button("Open##contacts")) Try(gui, [&] { s.OpenContacts(gui.contacts_path); });
  if (ImGui::Button("Targets from pose")) Try(gui, [&] { s.TargetsFromPose(); });
  ImGui::SameLine();
  if (ImGui::Button("Solve IK")) Try(gui, [&] { s.SolveIk(); });
  ImGui::SameLine();
  if (ImGui::Button("Clear")) s.ClearIk();
  ImGui::SliderInt("starts", &s.ik_restarts, 1, 16);
  ImGui::Checkbox("keep the hand out of the object", &s.ik_penetration);
  const Eigen::VectorXd errors = s.IkErrors();
  if (errors.size() == kNumKeypoints && ImGui::BeginTable("ik_errors", 2, ImGuiTableFlags_Borders)) {
    ImGui::TableSetupColumn("keypoint");
    ImGui::TableSetupColumn("error (mm)");
    ImGui::TableHeadersRow();
    for (int i = 0; i < kNumKeypoints; ++i) {
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      ImGui::Text("%d", i);
      ImGui::TableSetColumnIndex(1);
      const double mm = 1000 * errors[i];
      ImGui::TextColored(mm < 2 ? ImVec4(0.5f, 0.9f, 0.5f, 1) : ImVec4(1, 0.6f, 0.3f, 1), "%.2f", mm);
    }
    ImGui::EndTable();
  }
  if (const auto& r = s.ik_result()) {
    ImGui::Text("rms %.2f mm, max %.2f mm", 1000 * r->rms_error, 1000 * r->max_error);
    ImGui::Text("%d iterations, %d start(s) (best %d), %.1f ms", r->iterations, r->starts, r->best_start, 1000 * r->seconds);
    ImGui::Text("%s", r->termination.c_str());
    if (s.object_name().size()) ImGui::Text("deepest hand point: %.1f mm inside", 1000 * r->max_penetration);
  }
}

void ShakePanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (s.shake()) ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Shake test") || !s.hand()) return;
  ImGui::TextWrapped("Refines the current grasp, settles it, then pushes the object along +-x, +-y, +-z "
                     "(0.5 m/s^2, 0.83 s each); it holds if no push moves the object 2 cm.");
  if (ImGui::Button("Run shake test")) {
    Try(gui, [&] { s.RunShake(); });
    gui.shake_playing = false;
  }
  const auto& r = s.shake();
  if (!r) return;
  ImGui::SameLine();
  if (ImGui::Button("Clear##shake")) {
    s.ClearShake();
    gui.shake_playing = false;
    return;
  }
  if (r->success) {
    ImGui::TextColored(ImVec4(0.45f, 0.9f, 0.45f, 1), "HELD");
  } else {
    ImGui::TextColored(ImVec4(1, 0.4f, 0.35f, 1), "FAILED: %s", r->failure.c_str());
  }
  ImGui::Text("start: %.1f mm inside, %d contacts after settling", 1000 * r->initial_penetration,
              r->contacts_after_settle);
  if (ImGui::BeginTable("shake_pushes", 7, ImGuiTableFlags_Borders)) {
    ImGui::TableSetupColumn("cm");
    for (const char* name : kPushNames) ImGui::TableSetupColumn(name);
    ImGui::TableHeadersRow();
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::Text("moved");
    for (int k = 0; k < 6; ++k) {
      ImGui::TableSetColumnIndex(k + 1);
      const double cm = 100 * r->displacement[k];
      if (!std::isfinite(cm)) {
        ImGui::TextDisabled("-");
      } else {
        ImGui::TextColored(cm < 100 * s.shake_options().success_displacement ? ImVec4(0.5f, 0.9f, 0.5f, 1)
                                                                              : ImVec4(1, 0.5f, 0.3f, 1),
                           "%.2f", cm);
      }
    }
    ImGui::EndTable();
  }
  ImGui::Checkbox("show the recording", &s.shake_view);
  if (r->frames.empty()) return;
  float t = static_cast<float>(s.shake_time);
  const float end = static_cast<float>(r->frames.back().time);
  if (ImGui::SliderFloat("time (s)", &t, 0, end, "%.2f")) {
    s.shake_time = t;
    s.shake_view = true;
    gui.shake_playing = false;
  }
  if (ImGui::Button(gui.shake_playing ? "Pause" : "Play")) {
    gui.shake_playing = !gui.shake_playing;
    if (gui.shake_playing && s.shake_time >= end) s.shake_time = 0;
    s.shake_view = true;
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(120);
  ImGui::SliderFloat("speed", &gui.shake_speed, 0.1f, 4.0f, "%.1fx");
  ImGui::Text("%s, object moved %.1f mm so far", PhaseAt(s.shake_options(), s.shake_time).c_str(),
              1000 * s.ShakeDisplacementNow());
  if (gui.shake_playing) {
    s.shake_time = std::min<double>(end, s.shake_time + gui.shake_speed * ImGui::GetIO().DeltaTime);
    if (s.shake_time >= end) gui.shake_playing = false;
  }
}

void DatasetPanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (s.dataset()) ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Data set")) return;
  ImGui::InputTextWithHint("##dataset", "data-set folder (geomatch synth)", &gui.dataset_path);
  ImGui::SameLine();
  if (ImGui::Button("Open##dataset")) Try(gui, [&] { s.OpenDataset(gui.dataset_path); });
  const GraspDataset* d = s.dataset();
  if (!d) return;
  std::vector<std::string> hands, objects;
  for (const auto& [name, h] : d->manifest().hands) hands.push_back(name);
  for (const auto& [name, o] : d->manifest().objects) objects.push_back(name);
  if (hands.empty() || objects.empty()) return;
  gui.dataset_hand = std::clamp(gui.dataset_hand, 0, static_cast<int>(hands.size()) - 1);
  gui.dataset_object = std::clamp(gui.dataset_object, 0, static_cast<int>(objects.size()) - 1);
  auto combo = [](const char* label, int* index, const std::vector<std::string>& items) {
    bool changed = false;
    if (ImGui::BeginCombo(label, items[*index].c_str())) {
      for (int i = 0; i < static_cast<int>(items.size()); ++i) {
        if (ImGui::Selectable(items[i].c_str(), i == *index)) {
          changed = i != *index;
          *index = i;
        }
      }
      ImGui::EndCombo();
    }
    return changed;
  };
  const bool changed = combo("hand##ds", &gui.dataset_hand, hands) | combo("object##ds", &gui.dataset_object, objects);
  const std::string& hand = hands[gui.dataset_hand];
  const std::string& object = objects[gui.dataset_object];
  const int count = static_cast<int>(d->Kept(hand, object).size());
  ImGui::Text("%d kept grasps", count);
  if (count == 0) return;
  int index = s.dataset_grasp() ? s.dataset_index() : 0;
  bool show = changed;
  if (ImGui::Button("Show##ds")) show = true;
  ImGui::SameLine();
  if (ImGui::Button("<##ds")) {
    index = std::max(0, index - 1);
    show = true;
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(160);
  int shown = index + 1;
  if (ImGui::SliderInt("##dsindex", &shown, 1, count)) {
    index = shown - 1;
    show = true;
  }
  ImGui::SameLine();
  if (ImGui::Button(">##ds")) {
    index = std::min(count - 1, index + 1);
    show = true;
  }
  if (show) {
    Try(gui, [&] {
      s.ShowDatasetGrasp(hand, object, changed ? 0 : index);
      gui.fit_pending = changed;
    });
  }
  int keypoint = s.label_keypoint();
  if (ImGui::SliderInt("labels of keypoint", &keypoint, -1, kNumKeypoints - 1, keypoint < 0 ? "all" : "%d")) {
    s.SetLabelKeypoint(keypoint);
  }
  const GraspRecord* r = s.dataset_grasp();
  if (!r) return;
  ImGui::Text("attempt %d, seed %llu", r->attempt, static_cast<unsigned long long>(r->seed));
  if (const auto& labels = s.labels()) {
    std::string flags;
    for (int i = 0; i < kNumKeypoints; ++i) flags += labels->in_contact[i] ? std::to_string(i) + " " : "";
    ImGui::Text("keypoints in contact: %s", flags.empty() ? "none" : flags.c_str());
  }
  const nlohmann::json& m = r->metrics;
  if (m.contains("energy")) {
    const auto& e = m["energy"];
    ImGui::Text("contacts %.1f mm off, hand %.1f mm inside, force closure %.2f",
                1000 * e.value("contact_distance_m", 0.0), 1000 * e.value("penetration_m", 0.0),
                e.value("force_closure", 0.0));
  }
  if (m.contains("test")) {
    const auto& t = m["test"];
    std::string moved;
    for (const auto& v : t.value("displacement_m", nlohmann::json::array())) {
      char cm[16];
      std::snprintf(cm, sizeof cm, "%.2f ", 100 * v.get<double>());
      moved += cm;
    }
    ImGui::TextWrapped("shake test %s; moved (cm, +x -x +y -y +z -z): %s", t.value("success", false) ? "held" : "failed",
                       moved.c_str());
  }
}

void PredictionPanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (s.has_prediction()) ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Predictions")) return;
  ImGui::InputTextWithHint("##maps", "maps.json (geomatch predict --maps)", &gui.prediction_path);
  ImGui::SameLine();
  if (ImGui::Button("Open##maps")) Try(gui, [&] { s.OpenPrediction(gui.prediction_path); });
  if (!s.has_prediction()) return;
  if (ImGui::SliderInt("P_F of keypoint", &gui.likelihood_keypoint, 0, kNumKeypoints - 1)) {
    Try(gui, [&] { s.ShowLikelihood(gui.likelihood_keypoint); });
  }
  if (s.prediction_grasps() == 0) return;
  ImGui::TextWrapped("Step through a grasp: keypoint 0 from P_F, then each AR module's choice, then the IK pose.");
  for (int g = 0; g < s.prediction_grasps(); ++g) {
    if (g) ImGui::SameLine();
    const std::string label = "rank " + std::to_string(s.prediction_rank(g));
    if (ImGui::RadioButton(label.c_str(), s.prediction_grasp() == g)) Try(gui, [&] { s.ShowPredictionStep(g, 0); });
  }
  if (s.prediction_grasp() < 0) return;
  if (ImGui::Button("< back")) Try(gui, [&] { s.ShowPredictionStep(s.prediction_grasp(), s.prediction_step() - 1); });
  ImGui::SameLine();
  if (ImGui::Button("step >")) Try(gui, [&] { s.ShowPredictionStep(s.prediction_grasp(), s.prediction_step() + 1); });
  ImGui::SameLine();
  const int step = s.prediction_step();
  ImGui::Text(step == 0 ? "keypoint 0 (P_F)" : step < kNumKeypoints ? "keypoint %d (M_%d)" : "IK pose", step, step);
}

void ViewPanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (!ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) return;
  if (ImGui::Button("Fit")) gui.fit_pending = true;
  for (const char* view : {"front", "side", "top", "iso"}) {
    ImGui::SameLine();
    if (ImGui::Button(view)) {
      s.camera.SetView(view);
      gui.fit_pending = true;
    }
  }
  ImGui::Checkbox("graph points", &s.show_cloud);
  ImGui::SameLine();
  ImGui::Checkbox("keypoints", &s.show_keypoints);
  ImGui::SameLine();
  ImGui::Checkbox("object", &s.show_object);
  if (ImGui::Button("Screenshot of the viewport")) {
    Try(gui, [&] {
      const std::string name = "inspector_" + std::to_string(std::time(nullptr)) + ".png";
      render::WritePng(name, gui.renderer.Render(s.BuildScene(), gui.view_w, gui.view_h));
      s.SetMessage("saved " + name);
    });
  }
}

void Viewport(Gui& gui) {
  InspectorState& s = gui.state;
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  gui.view_w = std::max(16, static_cast<int>(avail.x));
  gui.view_h = std::max(16, static_cast<int>(avail.y));
  if (gui.fit_pending) {
    s.FitView(float(gui.view_w) / float(gui.view_h));
    gui.fit_pending = false;
  }
  const std::string signature = Signature(gui);
  gui.moving = signature != gui.last_signature;
  if (gui.moving || !gui.texture || !gui.sharp) {
    const float scale = gui.moving && gui.texture ? kMovingScale : 1.0f;
    gui.texture = gui.renderer.RenderToTexture(s.BuildScene(), std::max(16, int(gui.view_w * scale)),
                                               std::max(16, int(gui.view_h * scale)));
    gui.sharp = scale == 1.0f;
    gui.last_signature = signature;
  }
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(gui.texture)),
               ImVec2(float(gui.view_w), float(gui.view_h)), ImVec2(0, 1), ImVec2(1, 0));
  if (!ImGui::IsItemHovered()) return;
  const ImGuiIO& io = ImGui::GetIO();
  if (io.MouseWheel != 0) s.camera.Zoom(std::pow(0.88f, io.MouseWheel));
  const bool pan = ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
                   (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && io.KeyShift);
  if (pan) {
    s.camera.Pan(io.MouseDelta.x / gui.view_w, io.MouseDelta.y / gui.view_h);
  } else if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
    s.camera.Orbit(-io.MouseDelta.x * 0.01f, io.MouseDelta.y * 0.01f);
  }
  // A click (press and release without dragging) places the selected keypoint.
  if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && !io.KeyShift) {
    const ImVec2 drag = ImGui::GetMouseDragDelta(ImGuiMouseButton_Left, 0);
    if (std::abs(drag.x) + std::abs(drag.y) < 3) {
      Try(gui, [&] {
        if (!s.PickPixel(gui.view_w, gui.view_h, io.MousePos.x - origin.x, io.MousePos.y - origin.y)) {
          s.SetMessage("missed the hand");
        }
      });
    }
  }
}

void Shortcuts(Gui& gui) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || !io.KeyCtrl) return;
  // ImGui 1.86's GLFW backend reports keys by their GLFW codes.
  if (ImGui::IsKeyPressed(GLFW_KEY_Z)) gui.state.editor().Undo();
  if (ImGui::IsKeyPressed(GLFW_KEY_Y)) gui.state.editor().Redo();
  if (ImGui::IsKeyPressed(GLFW_KEY_S)) Try(gui, [&] { gui.state.SaveKeypoints(gui.save_path); });
}

void CloseDialog(Gui& gui) {
  if (gui.confirm_close) {
    ImGui::OpenPopup("Unsaved keypoints");
    gui.confirm_close = false;
  }
  if (!ImGui::BeginPopupModal("Unsaved keypoints", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("The keypoints have unsaved changes.");
  if (ImGui::Button("Save and quit")) {
    Try(gui, [&] {
      gui.state.SaveKeypoints(gui.save_path);
      gui.want_quit = true;
    });
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Quit without saving")) {
    gui.want_quit = true;
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void Frame(Gui& gui, int width, int height) {
  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoBringToFrontOnFocus;
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, height - kStatusHeight));
  ImGui::Begin("Inspector", nullptr, fixed);
  ImGui::Text("GeoMatch Studio inspector");
  FilesPanel(gui);
  KeypointPanel(gui);
  JointPanel(gui);
  IkPanel(gui);
  ShakePanel(gui);
  DatasetPanel(gui);
  PredictionPanel(gui);
  ViewPanel(gui);
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(kPanelWidth, 0));
  ImGui::SetNextWindowSize(ImVec2(width - kPanelWidth, height - kStatusHeight));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::Begin("Viewport", nullptr, fixed | ImGuiWindowFlags_NoScrollbar);
  Viewport(gui);
  ImGui::End();
  ImGui::PopStyleVar();

  ImGui::SetNextWindowPos(ImVec2(0, height - kStatusHeight));
  ImGui::SetNextWindowSize(ImVec2(float(width), kStatusHeight));
  ImGui::Begin("Status", nullptr, fixed | ImGuiWindowFlags_NoScrollbar);
  ImGui::Text("%5.1f FPS", ImGui::GetIO().Framerate);
  ImGui::SameLine();
  if (gui.state.editor().Dirty()) {
    ImGui::TextColored(ImVec4(1, 0.7f, 0.2f, 1), "[unsaved]");
    ImGui::SameLine();
  }
  if (gui.error) {
    ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "%s", gui.state.message().c_str());
  } else {
    ImGui::TextUnformatted(gui.state.message().c_str());
  }
  ImGui::End();
  Shortcuts(gui);
  CloseDialog(gui);
}

}  // namespace

int RunInspector(const InspectorOptions& options, const DataRoot& data) {
  InspectorState state(data);
  // Load before opening the window, so bad arguments fail fast with one line.
  if (!options.hand.empty()) state.LoadHand(options.hand);
  if (!options.object.empty()) state.LoadObject(options.object);
  if (!options.keypoints.empty()) state.OpenKeypoints(options.keypoints);
  if (!options.contacts.empty()) state.OpenContacts(options.contacts);
  if (options.solve_ik) state.SolveIk();
  if (!options.pose.empty()) {
    try {
      state.SetPoseJson(ReadJsonFile(options.pose).dump());
    } catch (const Error& e) {
      ThrowFileError(options.pose, e.what());
    }
  }
  if (!options.dataset.empty()) {
    state.OpenDataset(options.dataset);
    if (!options.dataset_hand.empty() || !options.dataset_object.empty()) {
      const auto& m = state.dataset()->manifest();
      const std::string hand = options.dataset_hand.empty() ? m.hands.begin()->first : options.dataset_hand;
      const std::string object = options.dataset_object.empty() ? m.objects.begin()->first : options.dataset_object;
      state.ShowDatasetGrasp(hand, object, options.dataset_index);
    }
  }
  if (!options.prediction.empty()) {
    state.OpenPrediction(options.prediction);
    if (options.prediction_step >= 0) state.ShowPredictionStep(0, options.prediction_step);
  }
  if (options.shake) {
    state.RunShake();
    if (options.shake_time >= 0) state.shake_time = options.shake_time;
  }

  auto context = render::CreateContext("glfw", {options.width, options.height, true, "GeoMatch Studio inspector"});
  render::Renderer renderer(*context);
  auto* window = static_cast<GLFWwindow*>(context->NativeWindow());
  Gui gui(state, renderer, options);
  if (const GraspRecord* r = state.dataset_grasp()) {
    // The panel's choices follow the grasp shown at start.
    auto index_of = [](const auto& map, const std::string& key) {
      return static_cast<int>(std::distance(map.begin(), map.find(key)));
    };
    gui.dataset_hand = index_of(state.dataset()->manifest().hands, r->hand);
    gui.dataset_object = index_of(state.dataset()->manifest().objects, r->object);
  }
  glfwSetWindowUserPointer(window, &gui);
  glfwSetDropCallback(window, [](GLFWwindow* w, int count, const char** paths) {
    Gui& g = *static_cast<Gui*>(glfwGetWindowUserPointer(w));
    for (int i = 0; i < count; ++i) {
      Try(g, [&] {
        g.state.OpenFile(paths[i]);
        g.recent.Add(paths[i]);
        g.fit_pending = true;
      });
    }
  });

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // the layout is fixed; nothing to remember
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  std::vector<double> frame_ms;
  int frame = 0;
  const bool automated = options.run_frames > 0 || options.bench_frames > 0;
  while (!gui.want_quit) {
    if (glfwWindowShouldClose(window)) {
      glfwSetWindowShouldClose(window, GLFW_FALSE);
      if (state.editor().Dirty() && !automated) {
        gui.confirm_close = true;
      } else {
        break;
      }
    }
    const auto start = std::chrono::steady_clock::now();
    glfwPollEvents();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    int fb_w = 0, fb_h = 0, win_w = 0, win_h = 0;
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    glfwGetWindowSize(window, &win_w, &win_h);
    if (options.bench_frames > 0) state.camera.Orbit(0.02f, 0);
    Frame(gui, win_w, win_h);
    ImGui::Render();
    renderer.BeginWindowFrame(fb_w, fb_h);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    ++frame;
    const bool last = automated && frame >= std::max(options.run_frames, options.bench_frames);
    if (last && !options.screenshot.empty()) render::WritePng(options.screenshot, renderer.ReadWindow(fb_w, fb_h));
    context->SwapBuffers();
    frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (last) break;
  }
  if (options.bench_frames > 0 && frame_ms.size() > 2) {
    std::vector<double> sorted(frame_ms.begin() + 2, frame_ms.end());  // skip the warm-up frames
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::cout << "inspector frame time over " << sorted.size() << " orbiting frames at " << options.width << "x"
              << options.height << ": median " << median << " ms (" << 1000.0 / median << " FPS), p90 "
              << sorted[sorted.size() * 9 / 10] << " ms; viewport " << gui.view_w << "x" << gui.view_h << "\n";
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  return 0;
}

}  // namespace geomatch::app
