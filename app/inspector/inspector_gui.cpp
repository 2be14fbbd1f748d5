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
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "render/gl_context.h"
#include "render/renderer.h"

#include "app/inspector/inspector_gui_parts.h"

namespace geomatch::app {
namespace {

using namespace gui_detail;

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
  // A recording that arrives, the overlays' switches and view B change the picture too.
  const PhysicsOverlays& o = s.overlays;
  sig += "rec" + std::to_string(reinterpret_cast<uintptr_t>(s.recording())) + std::to_string(o.contacts) +
         std::to_string(o.forces) + std::to_string(o.cones) + std::to_string(o.trails) + std::to_string(o.penetration) +
         "cmp" + std::to_string(s.compare_row()) + std::to_string(reinterpret_cast<uintptr_t>(s.compare_recording())) +
         std::to_string(static_cast<int>(s.compare_state()));
  sig += std::to_string(s.editor().version()) + "|" + std::to_string(s.selected_slot) + s.object_name() +
         std::to_string(s.pick_palm) + std::to_string(s.show_cloud) + std::to_string(s.show_keypoints) +
         std::to_string(s.show_object) + std::to_string(s.paint_heatmap) + std::to_string(gui.view_w) + "x" + std::to_string(gui.view_h) +
         (s.hand() ? s.hand()->name() : "");
  return sig;
}

// Orbit, pan and zoom the camera (shared by both views) with the mouse over the last image.
bool CameraInput(Gui& gui) {
  if (!ImGui::IsItemHovered()) return false;
  InspectorState& s = gui.state;
  const ImGuiIO& io = ImGui::GetIO();
  if (io.MouseWheel != 0) s.camera.Zoom(std::pow(0.88f, io.MouseWheel));
  const bool pan = ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
                   (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && io.KeyShift);
  if (pan) {
    s.camera.Pan(io.MouseDelta.x / gui.view_w, io.MouseDelta.y / gui.view_h);
  } else if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
    s.camera.Orbit(-io.MouseDelta.x * 0.01f, io.MouseDelta.y * 0.01f);
  }
  return true;
}

// View B: the compare grasp, drawn by its own renderer (each keeps its picture until ImGui
// draws it), redrawn when anything it shows changes.
void CompareViewport(Gui& gui) {
  const std::string signature = Signature(gui);
  if (!gui.compare_renderer) gui.compare_renderer = std::make_unique<render::Renderer>(*gui.context);
  if (signature != gui.compare_signature || !gui.compare_texture) {
    gui.compare_texture = gui.compare_renderer->RenderToTexture(gui.state.BuildCompareScene(), gui.view_w, gui.view_h);
    gui.compare_signature = signature;
  }
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(gui.compare_texture)),
               ImVec2(float(gui.view_w), float(gui.view_h)), ImVec2(0, 1), ImVec2(1, 0));
  CameraInput(gui);
}

void Viewport(Gui& gui) {
  InspectorState& s = gui.state;
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const bool split = s.comparing();
  constexpr int kGap = 4;
  gui.view_w = std::max(16, split ? (static_cast<int>(avail.x) - kGap) / 2 : static_cast<int>(avail.x));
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
  const bool hovered = CameraInput(gui);
  if (split) {
    ImGui::SameLine(0, kGap);
    CompareViewport(gui);
  }
  // Clicks edit the keypoints: not while a grasp of the table is shown, where a stray click
  // would leave edits that then stop the stepping.
  if (!hovered || s.selected_grasp() >= 0) return;
  const ImGuiIO& io = ImGui::GetIO();
  // The hover marker: the vertex and link a click would pick (ray cast only when the mouse moves).
  if (!ImGui::IsAnyMouseDown() && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0)) {
    const auto hover = s.HoverPixel(gui.view_w, gui.view_h, io.MousePos.x - origin.x, io.MousePos.y - origin.y);
    char text[160] = "";
    if (hover) {
      std::snprintf(text, sizeof text, "%s (%.1f, %.1f, %.1f) mm -> %s", hover->link.c_str(), 1000 * hover->p_link.x(),
                    1000 * hover->p_link.y(), 1000 * hover->p_link.z(),
                    s.pick_palm ? "palm centre" : ("keypoint " + std::to_string(s.selected_slot)).c_str());
    }
    gui.hover_text = text;
  }
  if (!gui.hover_text.empty() && !ImGui::IsAnyMouseDown()) ImGui::SetTooltip("%s", gui.hover_text.c_str());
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
  GraspKeys(gui);
  if (!io.WantTextInput && gui.Pressed(GLFW_KEY_F12)) gui.screenshot_pending = true;
  if (gui.Pressed(GLFW_KEY_Q, GLFW_MOD_CONTROL)) glfwSetWindowShouldClose(glfwGetCurrentContext(), GLFW_TRUE);
  gui.pressed_keys.clear();
  if (io.WantTextInput || !io.KeyCtrl) return;
  // ImGui 1.86's GLFW backend reports keys by their GLFW codes.
  if (ImGui::IsKeyPressed(GLFW_KEY_Z)) gui.state.UndoKeypoints();
  if (ImGui::IsKeyPressed(GLFW_KEY_Y)) gui.state.RedoKeypoints();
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

// Load hand while the keypoints have unsaved edits: save them (to the save path) or discard them.
void LoadDialog(Gui& gui) {
  if (gui.confirm_load) {
    ImGui::OpenPopup("Unsaved keypoints before loading");
    gui.confirm_load = false;
  }
  if (!ImGui::BeginPopupModal("Unsaved keypoints before loading", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("The keypoints of %s have unsaved changes.", gui.state.hand() ? gui.state.hand()->name().c_str() : "");
  auto load = [&](bool discard) {
    Try(gui, [&] {
      gui.state.LoadHand(gui.hand_input, discard);
      gui.recent.Add(gui.hand_input);
      gui.fit_pending = true;
    });
  };
  if (ImGui::Button("Save, then load")) {
    Try(gui, [&] { gui.state.SaveKeypoints(gui.save_path); });
    if (!gui.error) load(false);
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Discard and load")) {
    load(true);
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void Frame(Gui& gui, int width, int height) {
  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoBringToFrontOnFocus;
  const float panel = gui.state.has_grasps() ? kWidePanelWidth : kPanelWidth;
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(panel, height - kStatusHeight));
  ImGui::Begin("Inspector", nullptr, fixed);
  ImGui::Text("GeoMatch Studio inspector");
  FilesPanel(gui);
  GraspsPanel(gui);
  KeypointPanel(gui);
  JointPanel(gui);
  IkPanel(gui);
  ShakePanel(gui);
  DatasetPanel(gui);
  PredictionPanel(gui);
  ViewPanel(gui);
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(panel, 0));
  ImGui::SetNextWindowSize(ImVec2(width - panel, height - kStatusHeight));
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
  AdvancePlayback(gui);
  Shortcuts(gui);
  CloseDialog(gui);
  LoadDialog(gui);
}

// Loads what the command line names before the window opens, so bad arguments fail fast with
// one line.
void ApplyStartOptions(InspectorState& state, const InspectorOptions& options) {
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
  if (!options.grasps.empty()) {
    state.OpenGrasps(options.grasps, options.report);
    if (options.failures_only) {
      GraspFilter failures;
      failures.failures_only = true;
      state.FilterGrasps(failures);
    }
    if (options.grasp_row >= 0) state.SelectGrasp(options.grasp_row);
    if (options.compare_row >= 0) state.SetCompare(options.compare_row, ParseEngine(options.compare_engine));
  } else {
    state.SetProtocol(ParseProtocol(options.protocol));
  }
  if (options.shake) {
    state.RunShake();
    if (options.shake_time >= 0) state.shake_time = options.shake_time;
  }

}

bool Testing(const InspectorState& s) {
  using State = InspectorState::RecordingState;
  return s.recording_state() == State::kRunning || s.compare_state() == State::kRunning;
}

// F12: the window as a PNG, at --screenshot's path when one was given.
void TakeScreenshot(Gui& gui, const render::Image& image) {
  gui.screenshot_pending = false;
  const std::string name = !gui.options.screenshot.empty() ? gui.options.screenshot
                                                            : "inspector_" + std::to_string(std::time(nullptr)) + ".png";
  Try(gui, [&] {
    render::WritePng(name, image);
    gui.state.SetMessage("saved " + name);
  });
}

// --state-file: what is shown, for scripted tests; rewritten (atomically) when it changes.
void WriteStateFile(Gui& gui) {
  nlohmann::json summary = gui.state.Summary();
  const std::string text = summary.dump(2);
  // Every few frames even unchanged: the frame count tells a script its keys were seen.
  if (text == gui.last_state_dump && gui.frames_drawn % 4 != 0) return;
  summary["frame"] = gui.frames_drawn;
  WriteTextAtomically(gui.options.state_file, summary.dump(2));
  gui.last_state_dump = text;
}

void PrintFrameTimes(const std::vector<double>& frame_ms, const InspectorOptions& options, const Gui& gui) {
  if (frame_ms.size() <= 2) return;
  std::vector<double> sorted(frame_ms.begin() + 2, frame_ms.end());  // skip the warm-up frames
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::cout << "inspector frame time over " << sorted.size() << " orbiting frames at " << options.width << "x"
            << options.height << ": median " << median << " ms (" << 1000.0 / median << " FPS), p90 "
            << sorted[sorted.size() * 9 / 10] << " ms; viewport " << gui.view_w << "x" << gui.view_h << "\n";
}

}  // namespace

int RunInspector(const InspectorOptions& options, const DataRoot& data) {
  InspectorState state(data);
  ApplyStartOptions(state, options);

  auto context = render::CreateContext("glfw", {options.width, options.height, true, "GeoMatch Studio inspector"});
  render::Renderer renderer(*context);
  auto* window = static_cast<GLFWwindow*>(context->NativeWindow());
  Gui gui(state, renderer, options);
  gui.context = context.get();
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

  // Before ImGui's backend installs its own callback, which then calls this one first.
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action == GLFW_PRESS || action == GLFW_REPEAT) {
      static_cast<Gui*>(glfwGetWindowUserPointer(w))->pressed_keys.emplace_back(key, mods);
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
    state.PollRecordings();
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
    // --wait-recordings: the automation's frames count once the background tests are done.
    if (!options.wait_recordings || !Testing(state)) ++frame;
    const bool last = automated && frame >= std::max(options.run_frames, options.bench_frames);
    if (last && !options.screenshot.empty()) render::WritePng(options.screenshot, renderer.ReadWindow(fb_w, fb_h));
    if (gui.screenshot_pending) TakeScreenshot(gui, renderer.ReadWindow(fb_w, fb_h));
    ++gui.frames_drawn;
    if (!options.state_file.empty()) WriteStateFile(gui);
    context->SwapBuffers();
    frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (last) break;
  }
  if (options.bench_frames > 0) PrintFrameTimes(frame_ms, options, gui);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  return 0;
}

}  // namespace geomatch::app
