#pragma once
// The inspector window's parts (app/inspector, ImGui): the state the panels share and the panel
// functions, each over InspectorState; inspector_panels.cpp draws the side panels and
// inspector_gui.cpp the viewport, the frame and the window loop.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/inspector/inspector_gui.h"
#include "app/inspector/inspector_state.h"
#include "app/inspector/recent_files.h"
#include "render/renderer.h"

namespace geomatch::app::gui_detail {

constexpr float kPanelWidth = 350;
constexpr float kWidePanelWidth = 480;  // with a grasps table open: room for its columns
constexpr float kStatusHeight = 26;

struct Gui {
  Gui(InspectorState& s, render::Renderer& r, const InspectorOptions& o)
      : state(s), renderer(r), options(o), hand_input(o.hand), object_input(o.object), grasps_path(o.grasps),
        report_path(o.report), compare_engine(o.compare_engine == "mujoco") {}
  InspectorState& state;
  render::Renderer& renderer;
  const InspectorOptions& options;
  render::GlContext* context = nullptr;
  std::unique_ptr<render::Renderer> compare_renderer;  // view B's own targets, made when needed
  RecentFiles recent;
  std::string hand_input, object_input, save_path, contacts_path, dataset_path, prediction_path;
  std::string grasps_path, report_path;
  int compare_engine = 0;           // view B's engine: 0 ODE, 1 MuJoCo
  bool scroll_to_selected = false;  // the keys moved the selection: bring its row into sight
  std::string compare_signature;
  unsigned compare_texture = 0;
  std::string last_state_dump;      // --state-file: what was written last
  int frames_drawn = 0;
  bool screenshot_pending = false;  // F12: a PNG of the window after this frame
  // Keys pressed since the last frame (GLFW key, modifiers), from GLFW's callback: ImGui 1.86
  // sees only whether a key is down at each frame, and misses a tap shorter than a slow frame.
  std::vector<std::pair<int, int>> pressed_keys;
  // Whether `key` was pressed with (at least) `mods`; without mods, not with Ctrl.
  bool Pressed(int key, int mods = 0) const;
  int likelihood_keypoint = 0;
  int dataset_hand = 0, dataset_object = 0;
  bool error = false;
  bool confirm_close = false;
  bool confirm_load = false;     // Load hand with unsaved keypoints: ask first
  std::string save_path_hand;    // the hand (ref) save_path was chosen for
  std::string hover_text;        // what a click would pick, updated when the mouse moves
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

void FilesPanel(Gui& gui);
void KeypointPanel(Gui& gui);
void JointPanel(Gui& gui);
void IkPanel(Gui& gui);
void ShakePanel(Gui& gui);
void DatasetPanel(Gui& gui);
void PredictionPanel(Gui& gui);
void ViewPanel(Gui& gui);
// inspector_grasp_panel.cpp
void GraspsPanel(Gui& gui);
void GraspTable(Gui& gui);
void GraspDetails(Gui& gui);
void PhysicsToggles(Gui& gui);
void Playback(Gui& gui);         // the recording's time slider, play/pause and speed
void AdvancePlayback(Gui& gui);  // once per frame: moves the time while playing
void GraspKeys(Gui& gui);

}  // namespace geomatch::app::gui_detail
