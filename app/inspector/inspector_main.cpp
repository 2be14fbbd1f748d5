// geomatch-inspector: the desktop app. Loads hands and objects, annotates keypoints, shows
// grasps. Automation for tests and benchmarks: --run-frames N --screenshot out.png, --bench-frames N.
#include <iostream>

#include <CLI/CLI.hpp>

#include "app/inspector/inspector_gui.h"
#include "core/common/data_paths.h"
#include "core/common/error.h"

int main(int argc, char** argv) {
  CLI::App app{"GeoMatch Studio inspector: annotate hand keypoints and debug grasps", "geomatch-inspector"};
  geomatch::app::InspectorOptions o;
  std::string data, size = "1280x800";
  app.add_option("--hand", o.hand, "hand name or URDF to open");
  app.add_option("--object", o.object, "object name or mesh to open");
  app.add_option("--keypoints", o.keypoints, "keypoint JSON to open (default: the hand's own)");
  app.add_option("--contacts", o.contacts, "contacts JSON: IK targets to show");
  app.add_flag("--solve-ik", o.solve_ik, "solve IK for --contacts at start");
  app.add_option("--q", o.pose, "pose JSON {\"q\": [...]} to start from");
  auto* shake = app.add_flag("--shake", o.shake, "run the shake test on the start pose");
  app.add_option("--shake-time", o.shake_time, "with --shake: show the recording at this time (s)")->needs(shake);
  app.add_option("--protocol", o.protocol, "physics test of the shake panel: gendexgrasp or gravity")
      ->check(CLI::IsMember({"gendexgrasp", "gravity"}))
      ->capture_default_str();
  auto* dataset = app.add_option("--dataset", o.dataset, "grasp data set (geomatch synth) to browse");
  app.add_option("--dataset-hand", o.dataset_hand, "with --dataset: show this hand's grasps")->needs(dataset);
  app.add_option("--dataset-object", o.dataset_object, "with --dataset: on this object")->needs(dataset);
  app.add_option("--dataset-index", o.dataset_index, "with --dataset: grasp number (from 0)")->needs(dataset);
  auto* maps = app.add_option("--predictions", o.prediction, "likelihood maps from geomatch predict --maps");
  app.add_option("--prediction-step", o.prediction_step, "with --predictions: show grasp 0 at this step (0..6)")
      ->needs(maps);
  auto* grasps = app.add_option("--grasps", o.grasps, "grasps file to list in the grasps table");
  app.add_option("--report", o.report, "with --grasps: its eval report (geomatch eval)")->needs(grasps);
  app.add_option("--grasp", o.grasp_row, "with --grasps: show the grasp of this index at start")->needs(grasps);
  app.add_flag("--failures-only", o.failures_only, "with --grasps: list only the grasps that failed")->needs(grasps);
  app.add_option("--compare", o.compare_row, "with --grasps: show this grasp index beside it (view B)")->needs(grasps);
  app.add_option("--compare-engine", o.compare_engine, "with --compare: view B's engine, ode or mujoco")
      ->check(CLI::IsMember({"ode", "mujoco"}))
      ->capture_default_str();
  app.add_option("--state-file", o.state_file, "automation: keep a JSON summary of what is shown in this file");
  app.add_flag("--wait-recordings", o.wait_recordings, "with --run-frames: count frames once the recordings are ready");
  app.add_option("--data", data, "data-set folder; default $GEOMATCH_DATA");
  app.add_option("--size", size, "window size WIDTHxHEIGHT")->capture_default_str();
  app.add_option("--run-frames", o.run_frames, "quit after N frames (automation)");
  app.add_option("--screenshot", o.screenshot, "with --run-frames: write a PNG of the window at the end");
  app.add_option("--bench-frames", o.bench_frames, "orbit the camera for N frames and report frame times");
  CLI11_PARSE(app, argc, argv);
  try {
    if (std::sscanf(size.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 320 || o.height < 240) {
      throw geomatch::Error("bad --size '" + size + "' (want WIDTHxHEIGHT, at least 320x240)");
    }
    return geomatch::app::RunInspector(o, geomatch::DataDir(data));
  } catch (const geomatch::Error& e) {
    std::cerr << "geomatch-inspector: error: " << e.what() << "\n";
    return 1;
  }
}
