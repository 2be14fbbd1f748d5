# The headless CLI. It links no LibTorch, so every subcommand here starts instantly.
add_executable(geomatch
  main.cpp
  cli_util.cpp
  progress.cpp
  cmd_hand_info.cpp
  hand_info_parts.cpp
  hand_sweep.cpp
  synth_causes.cpp
  cmd_sample.cpp
  cmd_catalog.cpp
  demo/cmd_demo.cpp
  demo/demo_plan.cpp
  demo/demo_runner.cpp
  demo/demo_report.cpp
  demo/demo_tries.cpp
  demo/cmd_onboard.cpp
  cmd_make_object.cpp
  cmd_render.cpp
  render_sheet.cpp
  cmd_keypoints.cpp
  cmd_ik.cpp
  cmd_eval.cpp
  cmd_shake_bench.cpp
  cmd_synth.cpp
  cmd_dataset.cpp
  cmd_baseline.cpp
  cmd_grasps.cpp
  shake_report.cpp)
target_link_libraries(geomatch PRIVATE geomatch_data geomatch_scene geomatch_ik geomatch_sim geomatch_eval
  geomatch_synth geomatch_baselines CLI11::CLI11)

# The inspector: state and commands (testable without a window), then the ImGui front end.
add_library(geomatch_inspector_state
  inspector/keypoint_editor.cpp
  inspector/inspector_state.cpp
  inspector/inspector_annotation.cpp
  inspector/inspector_scene.cpp
  inspector/inspector_grasps.cpp
  inspector/grasp_table.cpp
  inspector/grasp_explain.cpp
  inspector/grasp_overlay.cpp
  inspector/shake_runner.cpp
  inspector/recent_files.cpp)
target_link_libraries(geomatch_inspector_state PUBLIC geomatch_data geomatch_scene geomatch_ik geomatch_sim
  geomatch_eval)

find_library(IMGUI_LIBRARY imgui REQUIRED)
find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui REQUIRED)
pkg_check_modules(GLFW_APP REQUIRED IMPORTED_TARGET glfw3)
add_executable(geomatch-inspector inspector/inspector_main.cpp inspector/inspector_gui.cpp inspector/inspector_panels.cpp
  inspector/inspector_grasp_panel.cpp)
target_include_directories(geomatch-inspector PRIVATE ${IMGUI_INCLUDE_DIR} ${IMGUI_INCLUDE_DIR}/backends)
target_link_libraries(geomatch-inspector PRIVATE geomatch_inspector_state CLI11::CLI11 ${IMGUI_LIBRARY}
  PkgConfig::GLFW_APP ${STB_LIBRARY} ${CMAKE_DL_LIBS})

# The network's commands: the only executable with LibTorch (train, predict, bench).
add_executable(geomatch-learn
  learn/main.cpp
  learn/cmd_train.cpp
  learn/cmd_contact_metrics.cpp
  learn/cmd_predict.cpp
  learn/cmd_bench.cpp
  learn/cmd_multidex.cpp
  cli_util.cpp
  progress.cpp
  shake_report.cpp)
target_link_libraries(geomatch-learn PRIVATE geomatch_model geomatch_ik geomatch_sim geomatch_synth geomatch_eval geomatch_render
  CLI11::CLI11)
target_precompile_headers(geomatch-learn PRIVATE <torch/torch.h>)
target_compile_options(geomatch-learn PRIVATE -g0)  # as core/model: LibTorch TUs build without debug info
