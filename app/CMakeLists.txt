# The headless CLI. It links no LibTorch, so every subcommand here starts instantly.
add_library(geomatch_app_scene scene_builder.cpp)
target_link_libraries(geomatch_app_scene PUBLIC geomatch_hand geomatch_render)

add_executable(geomatch
  main.cpp
  cli_util.cpp
  cmd_hand_info.cpp
  cmd_sample.cpp
  cmd_catalog.cpp
  cmd_demo.cpp
  cmd_make_object.cpp
  cmd_render.cpp
  cmd_keypoints.cpp)
target_link_libraries(geomatch PRIVATE geomatch_data geomatch_app_scene CLI11::CLI11)
