// The inspector's side panels: files, keypoints, joints, IK, shake test, data set, predictions, view.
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

#include "app/inspector/inspector_gui_parts.h"

namespace geomatch::app::gui_detail {

void FilesPanel(Gui& gui) {
  if (!ImGui::CollapsingHeader("Files", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::InputTextWithHint("##hand", "hand name or URDF", &gui.hand_input);
  ImGui::SameLine();
  if (ImGui::Button("Load hand")) {
    if (gui.state.editor().Dirty()) gui.confirm_load = true;  // LoadDialog asks, then loads
    else Try(gui, [&] {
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
  // A grasps file and, optionally, its eval report: the grasps table (the Grasps panel).
  ImGui::InputTextWithHint("##grasps", "grasps file (.json)", &gui.grasps_path);
  ImGui::InputTextWithHint("##report", "its eval report (optional)", &gui.report_path);
  ImGui::SameLine();
  if (ImGui::Button("Open grasps")) {
    Try(gui, [&] {
      gui.state.OpenGrasps(gui.grasps_path, gui.report_path);
      gui.recent.Add(gui.grasps_path);
    });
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
  if (ImGui::Button("Undo")) s.UndoKeypoints();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!s.editor().CanRedo());
  if (ImGui::Button("Redo")) s.RedoKeypoints();
  ImGui::EndDisabled();
  // Each hand its own save path, never a bundled file unless typed in.
  if (s.hand() && gui.save_path_hand != s.hand()->ref()) {
    gui.save_path = s.DefaultSavePath().string();
    gui.save_path_hand = s.hand()->ref();
  }
  ImGui::InputTextWithHint("##save", "keypoint file (.json)", &gui.save_path);
  if (ImGui::IsItemHovered() && !gui.save_path.empty()) ImGui::SetTooltip("%s", gui.save_path.c_str());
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
  int protocol = s.shake_options().protocol == Protocol::kGravity ? 1 : 0;
  if (ImGui::Combo("protocol", &protocol, "gendexgrasp (paper)\0gravity (DexGraspNet)\0")) {
    s.SetProtocol(protocol == 1 ? Protocol::kGravity : Protocol::kGenDexGrasp);
    gui.shake_playing = false;
  }
  if (protocol == 1) {
    ImGui::TextWrapped("Six trials from the grasp, gravity 9.8 m/s^2 along +-x, +-y, +-z for 1.67 s each; it "
                       "holds if hand and object still touch at the end of every trial.");
  } else {
    ImGui::TextWrapped("Refines the current grasp, settles it, then pushes the object along +-x, +-y, +-z "
                       "(0.5 m/s^2, 0.83 s each); it holds if no push moves the object 2 cm.");
  }
  if (ImGui::Button("Run shake test")) {
    Try(gui, [&] { s.RunShake(); });
    gui.shake_playing = false;
  }
  const ShakeResult* r = s.shake();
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
  if (s.shake_options().protocol == Protocol::kGravity) {
    ImGui::Text("start: %.1f mm inside; contacts at each trial's end:", 1000 * r->initial_penetration);
    ImGui::Text("  %d %d %d %d %d %d", r->trial_contacts[0], r->trial_contacts[1], r->trial_contacts[2],
                r->trial_contacts[3], r->trial_contacts[4], r->trial_contacts[5]);
  } else {
    ImGui::Text("start: %.1f mm inside, %d contacts after settling", 1000 * r->initial_penetration,
                r->contacts_after_settle);
    // A "held" grasp whose object slid or tipped into place during the settle is a lucky one.
    const bool lucky = r->settle_displacement > 0.01 || r->settle_rotation > 15 * M_PI / 180;
    ImGui::TextColored(lucky ? ImVec4(1, 0.7f, 0.2f, 1) : ImVec4(0.8f, 0.8f, 0.8f, 1),
                       "settle: object moved %.1f mm, turned %.1f deg%s", 1000 * r->settle_displacement,
                       r->settle_rotation * 180 / M_PI, lucky ? " (over 1 cm / 15 deg)" : "");
  }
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
  Playback(gui);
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
  if (s.grasps_from_dataset() && ImGui::TreeNodeEx("All kept grasps", ImGuiTreeNodeFlags_DefaultOpen)) {
    GraspTable(gui);
    GraspDetails(gui);
    ImGui::TreePop();
  }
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
  if (s.heatmap()) ImGui::Checkbox("heatmap on the object's surface (else dots)", &s.paint_heatmap);
  if (ImGui::Button("Screenshot of the viewport")) {
    Try(gui, [&] {
      const std::string name = "inspector_" + std::to_string(std::time(nullptr)) + ".png";
      render::WritePng(name, gui.renderer.Render(s.BuildScene(), gui.view_w, gui.view_h));
      s.SetMessage("saved " + name);
    });
  }
}

}  // namespace geomatch::app::gui_detail
