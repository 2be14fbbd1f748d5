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

# Every loader of outside input against the fuzz corpus (and, with GEOMATCH_FUZZ, libFuzzer).
add_subdirectory(fuzz)

# The style guide's size rules (no file over 500 lines, no function over 100 outside tests/).
find_program(CTAGS ctags)
if(CTAGS)
  add_test(NAME Style.NoFileOver500LinesNoFunctionOver100 COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_size.sh)
  set_tests_properties(Style.NoFileOver500LinesNoFunctionOver100 PROPERTIES LABELS unit)
endif()

# docs/COMMANDS.md is the programs' --help (scripts/gen_commands.sh); fails when it is stale.
# Not in the sanitizer build, whose unit_tests target builds neither program.
if(NOT GEOMATCH_SANITIZE)
  add_test(NAME Docs.CommandsMatchHelp COMMAND ${PROJECT_SOURCE_DIR}/scripts/gen_commands.sh --check ${PROJECT_SOURCE_DIR}/docs/COMMANDS.md $<TARGET_FILE:geomatch> $<TARGET_FILE:geomatch-learn>)
  set_tests_properties(Docs.CommandsMatchHelp PROPERTIES LABELS unit)
endif()

# One test program per core library, its sources mirroring core/<folder>/ (test_<file>.cpp).
geomatch_add_test(test_common LABEL unit SOURCES core/common/test_process_pool.cpp core/common/test_zip_check.cpp)
target_compile_definitions(test_common PRIVATE GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
geomatch_add_test(test_geometry LABEL unit SOURCES
  core/geometry/test_tri_mesh.cpp core/geometry/test_mesh_io.cpp core/geometry/test_surface_sampler.cpp
  core/geometry/test_knn_graph.cpp core/geometry/test_point_cloud_io.cpp core/geometry/test_surface_distance.cpp
  core/geometry/test_sdf_grid.cpp core/geometry/test_surface_field.cpp)
geomatch_add_test(test_hand LABEL unit SOURCES
  core/hand/test_rotation6d.cpp core/hand/test_kinematics.cpp core/hand/test_hand_model.cpp
  core/hand/test_keypoints.cpp core/hand/test_hand_cloud.cpp core/hand/test_hand_connectivity.cpp
  core/hand/test_mimic.cpp core/hand/test_linkage.cpp)
geomatch_add_test(test_formats LABEL unit SOURCES
  core/formats/test_grasps_file.cpp core/formats/test_likelihood_maps_file.cpp core/formats/test_pose_file.cpp
  core/formats/test_contacts_file.cpp core/formats/test_report_file.cpp core/formats/test_joint_grasps_file.cpp
  LIBS geomatch_formats)
geomatch_add_test(test_data LABEL unit SOURCES
  core/data/test_catalog.cpp core/data/test_grasp_dataset.cpp core/data/test_multidex.cpp
  core/data/test_dataset_from_grasps.cpp)
geomatch_add_test(test_eval LABEL unit SOURCES core/eval/test_grasp_eval.cpp core/eval/test_shake_batch.cpp
  core/eval/test_grasp_quality.cpp LIBS geomatch_eval)
geomatch_add_test(test_ik LABEL unit SOURCES core/ik/test_ik_solver.cpp core/ik/test_pose_step.cpp LIBS geomatch_ik)
geomatch_add_test(test_sim LABEL unit SOURCES core/sim/test_shake.cpp core/sim/test_ode_verdicts.cpp
  core/sim/test_mujoco_world.cpp core/sim/test_convex_decomposition.cpp LIBS geomatch_sim)
target_compile_definitions(test_sim PRIVATE GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
geomatch_add_test(test_synth LABEL unit SOURCES core/synth/test_grasp_synth.cpp core/synth/test_collision_matrix.cpp
  LIBS geomatch_synth)
geomatch_add_test(test_baselines LABEL unit SOURCES core/baselines/test_baselines.cpp LIBS geomatch_baselines geomatch_sim)
# LibTorch tests: label "model" (the sanitizer run skips them: LibTorch is not built with ASan).
geomatch_add_test(test_model LABEL model SOURCES core/model/test_model.cpp core/model/test_multidex_pickle.cpp
  core/model/test_fused_ops.cpp
  LIBS geomatch_model geomatch_ik)
target_compile_definitions(test_model PRIVATE GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_precompile_headers(test_model PRIVATE <torch/torch.h>)
target_compile_options(test_model PRIVATE -g0)

# Rendering runs on Mesa's llvmpipe JIT, which the sanitizers do not cover: label "render".
if(NOT GEOMATCH_SANITIZE)
  geomatch_add_test(test_inspector_state LABEL render SOURCES app/test_inspector_state.cpp
    app/test_inspector_grasps.cpp LIBS geomatch_inspector_state)
  target_compile_definitions(test_inspector_state PRIVATE GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The real app under a virtual display: start on a bundled hand, run frames, screenshot.
  add_executable(check_png render/check_png.cpp)
  target_link_libraries(check_png PRIVATE geomatch_render)
  geomatch_add_test(test_render LABEL render SOURCES render/test_render.cpp render/test_sheet_gltf.cpp
    LIBS geomatch_scene assimp::assimp)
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
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_inspector_gui.cmake)
    set_tests_properties(Inspector.StartsRunsFramesAndScreenshots.xvfb PROPERTIES LABELS "e2e;render")
    # The grasp debugger driven with keys (xdotool) on an eval of 304 bundled-hand grasps.
    add_test(NAME Inspector.DebugsAFailedGraspWithKeys.xvfb
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/run_inspector_debug_gui.sh $<TARGET_FILE:geomatch>
                     $<TARGET_FILE:geomatch-inspector> $<TARGET_FILE:check_png> ${CMAKE_CURRENT_BINARY_DIR}/inspector_debug)
    set_tests_properties(Inspector.DebugsAFailedGraspWithKeys.xvfb PROPERTIES LABELS "e2e;render" SKIP_RETURN_CODE 77
                         TIMEOUT 600)
  endif()

  geomatch_add_test(test_cli LABEL e2e SOURCES app/test_cli.cpp LIBS geomatch_render)
  target_compile_definitions(test_cli PRIVATE GEOMATCH_CLI="$<TARGET_FILE:geomatch>" GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_cli geomatch geomatch-learn)
  # Hands as their makers publish them (issue 47): geomatch only, no LibTorch to build.
  geomatch_add_test(test_cli_hands LABEL e2e SOURCES app/test_cli_hands.cpp LIBS geomatch_render)
  target_compile_definitions(test_cli_hands PRIVATE GEOMATCH_CLI="$<TARGET_FILE:geomatch>" GEOMATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_cli_hands geomatch)
endif()

# The Python module against the command line (pytest; tests/python).
if(TARGET geomatch_python)
  add_test(NAME Python.pytest
           COMMAND ${GEOMATCH_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.pytest PROPERTIES LABELS "python;e2e"
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GEOMATCH_CLI=$<TARGET_FILE:geomatch>;PYTHONDONTWRITEBYTECODE=1")
  add_dependencies(geomatch_python geomatch)
endif()

# The cluster scripts (scripts/slurm) on a real one-node Slurm that the test starts and stops;
# skipped (exit 77) where Slurm is not installed or cannot start.
if(NOT GEOMATCH_SANITIZE)
  add_test(NAME Slurm.ArraysMatchOneMachineAndSurviveRequeue
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm.sh $<TARGET_FILE:geomatch> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Slurm.ArraysMatchOneMachineAndSurviveRequeue PROPERTIES
    LABELS "e2e;slurm" SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()

# The command-line bad-input corpus (tests/badinput/cases.txt): one ctest per case,
# BadInput.<case>, each checking the one-line error, the exit status and that nothing was written.
if(NOT GEOMATCH_SANITIZE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/badinput/cases.txt)
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/badinput/cases.txt badinput_cases REGEX "^case ")
  foreach(line IN LISTS badinput_cases)
    string(SUBSTRING "${line}" 5 -1 case_name)
    add_test(NAME BadInput.${case_name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/badinput/run_case.sh $<TARGET_FILE:geomatch> ${PROJECT_SOURCE_DIR} ${case_name})
    set_tests_properties(BadInput.${case_name} PROPERTIES LABELS e2e SKIP_RETURN_CODE 77 TIMEOUT 300)
  endforeach()
endif()
