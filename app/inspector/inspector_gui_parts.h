#pragma once
// The inspector window's parts (app/inspector, ImGui): the state the panels share and the panel
// functions, each over InspectorState; inspector_panels.cpp draws the side panels and
// inspector_gui.cpp the viewport, the frame and the window loop.
#include <string>

#include "app/inspector/inspector_gui.h"
#include "app/inspector/inspector_state.h"
#include "app/inspector/recent_files.h"
#include "render/renderer.h"

namespace geomatch::app::gui_detail {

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

}  // namespace geomatch::app::gui_detail
