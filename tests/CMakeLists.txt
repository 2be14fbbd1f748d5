find_package(GTest REQUIRED)
include(GoogleTest)

add_library(geomatch_test_util STATIC test_util.cpp)
target_link_libraries(geomatch_test_util PUBLIC geomatch_data GTest::gtest)

# `unit_tests` builds just the unit-labelled tests (the sanitizer run needs nothing else).
add_custom_target(unit_tests)

# geomatch_add_test(<name> LABEL <unit|e2e> SOURCES ... LIBS ...)
function(geomatch_add_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(T_LABEL STREQUAL "unit")
    add_dependencies(unit_tests ${name})
  endif()
  target_link_libraries(${name} PRIVATE geomatch_test_util GTest::gtest_main ${T_LIBS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

geomatch_add_test(test_common LABEL unit SOURCES test_process_pool.cpp)
geomatch_add_test(test_geometry LABEL unit SOURCES
  test_tri_mesh.cpp test_mesh_io.cpp test_surface_sampler.cpp test_knn_graph.cpp
  test_point_cloud_io.cpp test_surface_distance.cpp test_sdf_grid.cpp)
geomatch_add_test(test_hand LABEL unit SOURCES
  test_rotation6d.cpp test_kinematics.cpp test_hand_model.cpp test_keypoints.cpp
  test_hand_cloud.cpp test_catalog.cpp test_hand_connectivity.cpp test_grasp_dataset.cpp
  test_multidex.cpp)
geomatch_add_test(test_sim LABEL unit SOURCES test_sim.cpp LIBS geomatch_sim)
# LibTorch tests: label "model" (the sanitizer run skips them: LibTorch is not built with ASan).
geomatch_add_test(test_model LABEL model SOURCES test_model.cpp test_multidex_pickle.cpp LIBS geomatch_model geomatch_ik)
target_compile_definitions(test_model PRIVATE GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
geomatch_add_test(test_synth LABEL unit SOURCES test_synth.cpp LIBS geomatch_synth)
geomatch_add_test(test_ik LABEL unit SOURCES test_ik.cpp test_contacts_io.cpp LIBS geomatch_ik)
geomatch_add_test(test_baselines LABEL unit SOURCES test_baselines.cpp LIBS geomatch_baselines geomatch_sim)

# Rendering runs on Mesa's llvmpipe JIT, which the sanitizers do not cover: label "render".
if(NOT GEOMATCH_SANITIZE)
  geomatch_add_test(test_inspector_state LABEL render SOURCES test_inspector_state.cpp
    LIBS geomatch_inspector_state)
  # The real app under a virtual display: start on a bundled hand, run frames, screenshot.
  add_executable(check_png check_png.cpp)
  target_link_libraries(check_png PRIVATE geomatch_render)
  geomatch_add_test(test_render LABEL render SOURCES test_render.cpp LIBS geomatch_app_scene)
  target_compile_definitions(test_render PRIVATE GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  find_program(XVFB_RUN xvfb-run)
  if(XVFB_RUN)
    # The same pixels through a GLFW window on a virtual X display.
    add_test(NAME RenderBackends.GlfwMatchesOsMesa.xvfb
             COMMAND ${XVFB_RUN} -a -s "-screen 0 1024x768x24" $<TARGET_FILE:test_render>
                     --gtest_filter=RenderBackends.GlfwMatchesOsMesa)
    set_tests_properties(RenderBackends.GlfwMatchesOsMesa.xvfb PROPERTIES LABELS render)
    add_test(NAME Inspector.StartsRunsFramesAndScreenshots.xvfb
             COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${XVFB_RUN} -DINSPECTOR=$<TARGET_FILE:geomatch-inspector>
                     -DCHECK=$<TARGET_FILE:check_png> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/inspector_shot.png
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/run_inspector_gui.cmake)
    set_tests_properties(Inspector.StartsRunsFramesAndScreenshots.xvfb PROPERTIES LABELS "e2e;render")
  endif()

  geomatch_add_test(test_cli LABEL e2e SOURCES test_cli.cpp LIBS geomatch_render)
  target_compile_definitions(test_cli PRIVATE GEOMATCH_CLI="$<TARGET_FILE:geomatch>" GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_cli geomatch geomatch-learn)
endif()
