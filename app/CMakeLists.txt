# The headless CLI. It links no LibTorch, so every subcommand here starts instantly.
add_executable(geomatch
  main.cpp
  cli_util.cpp
  cmd_hand_info.cpp
  cmd_sample.cpp
  cmd_catalog.cpp
  cmd_demo.cpp
  cmd_make_object.cpp)
target_link_libraries(geomatch PRIVATE geomatch_data CLI11::CLI11)
