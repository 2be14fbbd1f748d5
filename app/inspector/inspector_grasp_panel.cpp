// The inspector's grasp-debugging panels: the grasps table (sorted, filtered, stepped with keys),
// why the chosen grasp failed, the physics overlays' switches, the recording's time, and the
// compare view's choice.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>

#include "app/inspector/inspector_gui_parts.h"

namespace geomatch::app::gui_detail {
namespace {

const ImVec4 kHeld(0.45f, 0.9f, 0.45f, 1), kFailed(1, 0.45f, 0.35f, 1);

// A filter's menu: "all" (empty) or one of the column's values.
bool FilterCombo(const char* label, std::string* value, const std::vector<std::string>& values) {
  bool changed = false;
  ImGui::SetNextItemWidth(110);
  if (ImGui::BeginCombo(label, value->empty() ? "all" : value->c_str())) {
    if (ImGui::Selectable("all", value->empty())) changed = !value->empty(), value->clear();
    for (const std::string& v : values) {
      if (ImGui::Selectable(v.empty() ? "(none)" : v.c_str(), *value == v)) changed = *value != v, *value = v;
    }
    ImGui::EndCombo();
  }
  return changed;
}

void Cell(const GraspRow& r, GraspColumn c) {
  auto number = [](const std::optional<double>& v, const char* format, double unit = 1) {
    if (v) ImGui::Text(format, unit * *v);
    else ImGui::TextDisabled("-");
  };
  switch (c) {
    case GraspColumn::kIndex: break;  // the row's Selectable
    case GraspColumn::kHand: ImGui::TextUnformatted(r.hand.c_str()); break;
    case GraspColumn::kObject: ImGui::TextUnformatted(r.object.c_str()); break;
    case GraspColumn::kMethod: ImGui::TextUnformatted(r.method.c_str()); break;
    case GraspColumn::kHeld:
      if (r.held) ImGui::TextColored(*r.held ? kHeld : kFailed, *r.held ? "yes" : "no");
      else ImGui::TextDisabled("-");
      break;
    case GraspColumn::kProbability: number(r.probability, "%.2f"); break;
    case GraspColumn::kSettle: number(r.settle, "%.1f", 1000); break;
    case GraspColumn::kCause: ImGui::TextUnformatted(r.cause.c_str()); break;
    case GraspColumn::kEpsilon: number(r.epsilon, "%.4f"); break;
  }
}

void Filters(Gui& gui) {
  InspectorState& s = gui.state;
  GraspFilter f = s.grasps().filter();
  bool changed = ImGui::Checkbox("failures only (F)", &f.failures_only);
  changed |= FilterCombo("hand##gf", &f.hand, s.grasps().Values(GraspColumn::kHand));
  ImGui::SameLine();
  changed |= FilterCombo("method##gf", &f.method, s.grasps().Values(GraspColumn::kMethod));
  changed |= FilterCombo("object##gf", &f.object, s.grasps().Values(GraspColumn::kObject));
  if (changed) s.FilterGrasps(f);
  ImGui::SameLine();
  ImGui::TextDisabled("%zu of %zu", s.grasps().VisibleRows().size(), s.grasps().rows().size());
}

}  // namespace

// Shows a row (or steps to one) and fits the view when the hand or object changed with it.
void ShowRow(Gui& gui, int row, int delta) {
  InspectorState& s = gui.state;
  const std::string before = s.object_name() + "|" + (s.hand() ? s.hand()->name() : "");
  Try(gui, [&] {
    if (delta == 0) s.SelectGrasp(row);
    else s.StepGrasp(delta);
  });
  gui.fit_pending |= before != s.object_name() + "|" + (s.hand() ? s.hand()->name() : "");
}

bool Gui::Pressed(int key, int mods) const {
  for (const auto& [k, m] : pressed_keys) {
    if (k == key && (m & mods) == mods && (mods != 0 || !(m & GLFW_MOD_CONTROL))) return true;
  }
  return false;
}

void GraspTable(Gui& gui) {
  InspectorState& s = gui.state;
  Filters(gui);
  ImGui::TextDisabled("Keys: J or Down next, K or Up previous, L where it failed, C compare");
  const ImGuiTableFlags flags = ImGuiTableFlags_Sortable | ImGuiTableFlags_ScrollY | ImGuiTableFlags_ScrollX |
                                ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersV | ImGuiTableFlags_SizingFixedFit;
  if (!ImGui::BeginTable("grasps", kGraspColumns, flags, ImVec2(0, 230))) return;
  ImGui::TableSetupScrollFreeze(1, 1);
  for (int c = 0; c < kGraspColumns; ++c) {
    ImGui::TableSetupColumn(GraspColumnName(static_cast<GraspColumn>(c)), c == 0 ? ImGuiTableColumnFlags_DefaultSort : 0,
                            0, static_cast<ImGuiID>(c));
  }
  ImGui::TableHeadersRow();
  if (ImGuiTableSortSpecs* specs = ImGui::TableGetSortSpecs(); specs && specs->SpecsDirty && specs->SpecsCount > 0) {
    s.SortGrasps(static_cast<GraspColumn>(specs->Specs[0].ColumnUserID),
                 specs->Specs[0].SortDirection == ImGuiSortDirection_Ascending);
    specs->SpecsDirty = false;
  }
  const std::vector<int>& visible = s.grasps().VisibleRows();
  const float row_height = ImGui::GetTextLineHeightWithSpacing();
  if (gui.scroll_to_selected) {
    // Keep the row the keys moved to in sight (the clipper draws only the rows in sight).
    const auto at = std::find(visible.begin(), visible.end(), s.selected_grasp());
    if (at != visible.end()) {
      const float y = row_height * static_cast<float>(at - visible.begin());
      const float top = ImGui::GetScrollY(), height = ImGui::GetWindowHeight() - 2 * row_height;
      if (y < top || y > top + height) ImGui::SetScrollY(std::max(0.0f, y - 0.5f * height));
    }
    gui.scroll_to_selected = false;
  }
  ImGuiListClipper clipper;
  clipper.Begin(static_cast<int>(visible.size()), row_height);
  while (clipper.Step()) {
    for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) {
      const GraspRow& r = s.grasps().rows()[visible[i]];
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      const std::string label = std::to_string(r.index) + (visible[i] == s.compare_row() ? " B" : "");
      if (ImGui::Selectable(label.c_str(), visible[i] == s.selected_grasp(), ImGuiSelectableFlags_SpanAllColumns)) {
        ShowRow(gui, visible[i], 0);
      }
      for (int c = 1; c < kGraspColumns; ++c) {
        ImGui::TableSetColumnIndex(c);
        Cell(r, static_cast<GraspColumn>(c));
      }
    }
  }
  ImGui::EndTable();
}

void GraspDetailsBody(Gui& gui);

void GraspDetails(Gui& gui) {
  InspectorState& s = gui.state;
  if (s.selected_grasp() < 0) {
    ImGui::TextDisabled("Choose a row to see the grasp and its test.");
    return;
  }
  ImGui::PushID("grasp");  // apart from the Shake panel's playback, which may show too
  GraspDetailsBody(gui);
  ImGui::PopID();
}

void GraspDetailsBody(Gui& gui) {
  InspectorState& s = gui.state;
  const GraspRow& r = s.grasps().rows()[s.selected_grasp()];
  ImGui::Text("#%d %s on %s%s", r.index, r.hand.c_str(), r.object.c_str(), r.method.empty() ? "" : (" (" + r.method + ")").c_str());
  switch (s.recording_state()) {
    case InspectorState::RecordingState::kRunning: ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "running..."); break;
    case InspectorState::RecordingState::kReady: ImGui::TextDisabled("recorded: play it below"); break;
    case InspectorState::RecordingState::kFailed: ImGui::TextColored(kFailed, "the test could not run"); break;
    case InspectorState::RecordingState::kNone: break;
  }
  const std::vector<std::string> why = s.Explain();
  for (size_t i = 0; i < why.size(); ++i) {
    const bool failed = i == 0 && r.held && !*r.held;
    if (failed) ImGui::PushStyleColor(ImGuiCol_Text, kFailed);
    ImGui::TextWrapped("%s", why[i].c_str());
    if (failed) ImGui::PopStyleColor();
  }
  PhysicsToggles(gui);
  if (s.shake() && ImGui::Button("Go to where it went wrong (L)")) Try(gui, [&] { s.ShowFailureMoment(); });
  Playback(gui);
  // Side by side: the chosen row (or another) as view B, under either engine.
  ImGui::Separator();
  ImGui::TextUnformatted("Compare (view B: same camera and time)");
  ImGui::SetNextItemWidth(90);
  ImGui::Combo("engine of B", &gui.compare_engine, "ode\0mujoco\0");
  ImGui::SameLine();
  if (ImGui::Button("Set B = this row (C)")) {
    Try(gui, [&] { s.SetCompare(s.selected_grasp(), gui.compare_engine ? Engine::kMujoco : Engine::kOde); });
  }
  if (!s.comparing()) return;
  ImGui::SameLine();
  if (ImGui::Button("Clear B")) {
    s.ClearCompare();
    return;
  }
  const GraspRow& b = s.grasps().rows()[s.compare_row()];
  ImGui::Text("B: #%d %s on %s, %s", b.index, b.hand.c_str(), b.object.c_str(), EngineName(s.compare_engine()));
  for (const std::string& line : s.ExplainCompare()) ImGui::TextWrapped("%s", line.c_str());
}

void PhysicsToggles(Gui& gui) {
  PhysicsOverlays& o = gui.state.overlays;
  ImGui::Checkbox("contacts", &o.contacts);
  ImGui::SameLine();
  ImGui::Checkbox("forces", &o.forces);
  ImGui::SameLine();
  ImGui::Checkbox("friction cones", &o.cones);
  ImGui::Checkbox("trails", &o.trails);
  ImGui::SameLine();
  ImGui::Checkbox("penetration (start pose)", &o.penetration);
}

void Playback(Gui& gui) {
  InspectorState& s = gui.state;
  const ShakeResult* r = s.shake();
  if (!r || r->frames.empty()) return;
  ImGui::PushID("playback");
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
  ImGui::Text("%s, object moved %.1f mm so far", PhaseAt(s.recording()->options, s.shake_time).c_str(),
              1000 * s.ShakeDisplacementNow());
  ImGui::PopID();
}

void AdvancePlayback(Gui& gui) {
  InspectorState& s = gui.state;
  const ShakeResult* r = s.shake();
  if (!gui.shake_playing || !r || r->frames.empty()) return;
  const double end = r->frames.back().time;
  s.shake_time = std::min(end, s.shake_time + gui.shake_speed * ImGui::GetIO().DeltaTime);
  if (s.shake_time >= end) gui.shake_playing = false;
}

void GraspsPanel(Gui& gui) {
  InspectorState& s = gui.state;
  if (!s.has_grasps() || s.grasps_from_dataset()) return;
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Grasps")) return;
  GraspTable(gui);
  GraspDetails(gui);
}

void GraspKeys(Gui& gui) {
  InspectorState& s = gui.state;
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || !s.has_grasps()) return;
  auto step = [&](int delta) {
    ShowRow(gui, -1, delta);
    gui.scroll_to_selected = true;
  };
  if (gui.Pressed(GLFW_KEY_J) || gui.Pressed(GLFW_KEY_DOWN)) step(1);
  if (gui.Pressed(GLFW_KEY_K) || gui.Pressed(GLFW_KEY_UP)) step(-1);
  if (gui.Pressed(GLFW_KEY_F)) {
    GraspFilter f = s.grasps().filter();
    f.failures_only = !f.failures_only;
    s.FilterGrasps(f);
  }
  if (gui.Pressed(GLFW_KEY_L) && s.shake()) Try(gui, [&] { s.ShowFailureMoment(); });
  if (gui.Pressed(GLFW_KEY_C) && s.selected_grasp() >= 0) {
    Try(gui, [&] { s.SetCompare(s.selected_grasp(), gui.compare_engine ? Engine::kMujoco : Engine::kOde); });
  }
}

}  // namespace geomatch::app::gui_detail
