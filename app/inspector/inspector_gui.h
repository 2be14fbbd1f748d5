#pragma once
// The inspector's window: Dear ImGui panels over InspectorState, the renderer's picture in a
// viewport, and an automation mode for tests and benchmarks under Xvfb.
#include <string>

#include "core/data/catalog.h"

namespace geomatch::app {

struct InspectorOptions {
  std::string hand, object, keypoints, contacts;
  bool solve_ik = false;    // solve IK for the contacts before the first frame
  std::string pose;         // pose JSON to start from
  std::string dataset;      // data set to open; with dataset_hand/object, the first grasp is shown
  std::string dataset_hand, dataset_object;
  int dataset_index = 0;
  std::string prediction;   // likelihood maps (geomatch predict --maps) to open
  int prediction_step = -1; // >= 0: show the first grasp at this step (0..6)
  bool shake = false;       // run the shake test on the start pose before the first frame
  double shake_time = -1;   // with shake: show the recording at this time (s)
  std::string protocol = "gendexgrasp";  // the shake panel's physics test
  std::string grasps, report;  // a grasps file for the table, and its eval report
  int grasp_row = -1;          // >= 0: choose this row (the grasp's index) at start
  bool failures_only = false;  // start with the table filtered to failures
  int compare_row = -1;        // >= 0: view B shows this row
  std::string compare_engine = "ode";
  std::string state_file;      // automation: a JSON summary of what is shown, rewritten as it changes
  bool wait_recordings = false;  // with run_frames: count frames only once the recordings are ready
  int width = 1280, height = 800;
  int run_frames = 0;       // > 0: quit after this many frames (automation)
  std::string screenshot;   // with run_frames: PNG of the whole window at the end
  int bench_frames = 0;     // > 0: orbit the camera every frame and report frame times
};

// Runs the window until closed (or the automation frames are done). Returns the exit code.
int RunInspector(const InspectorOptions& options, const DataRoot& data);

}  // namespace geomatch::app
