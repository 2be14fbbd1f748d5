find_package(benchmark REQUIRED)
add_executable(bench_kinematics bench_kinematics.cpp bench_main.cpp)
target_link_libraries(bench_kinematics PRIVATE geomatch_data benchmark::benchmark)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE geomatch_data geomatch_scene benchmark::benchmark)
target_compile_definitions(bench_render PRIVATE GEOMATCH_CLI="$<TARGET_FILE:geomatch>")
add_dependencies(bench_render geomatch)

add_executable(bench_ik bench_ik.cpp bench_main.cpp)
target_link_libraries(bench_ik PRIVATE geomatch_data geomatch_ik benchmark::benchmark)

add_executable(bench_sim bench_sim.cpp bench_main.cpp)
target_link_libraries(bench_sim PRIVATE geomatch_data geomatch_ik geomatch_sim benchmark::benchmark)

# LibTorch: the one benchmark that needs it (the others start without its 0.55 s).
add_executable(bench_predict bench_predict.cpp bench_main.cpp)
target_link_libraries(bench_predict PRIVATE geomatch_model geomatch_ik geomatch_formats geomatch_data benchmark::benchmark)

# The inspector's grasps table and row switching (InspectorState; no window, no physics).
add_executable(bench_inspector bench_inspector.cpp)
target_link_libraries(bench_inspector PRIVATE geomatch_inspector_state benchmark::benchmark)

# What very finely tessellated hand meshes cost, stage by stage (issue 47; plain timing, no
# Google Benchmark: each stage runs once on the original and once on the dense copy).
add_executable(bench_dense_hand bench_dense_hand.cpp)
target_link_libraries(bench_dense_hand PRIVATE geomatch_data geomatch_synth)

# The self-collision matrix under several seeds: samples, seconds, pairs a seed flips (issue 47).
add_executable(bench_collision_matrix bench_collision_matrix.cpp)
target_link_libraries(bench_collision_matrix PRIVATE geomatch_data geomatch_synth)
