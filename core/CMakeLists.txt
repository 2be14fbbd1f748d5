# Each sub-folder is its own library with its own dependencies, so only the model pulls in LibTorch.
add_library(geomatch_common
  common/error.cpp
  common/atomic_file.cpp
  common/data_paths.cpp
  common/json_io.cpp
  common/rng.cpp
  common/xml_check.cpp
  common/process_pool.cpp
  common/subprocess.cpp
  common/zip_check.cpp
  common/input_file.cpp
  common/hash.cpp)
target_include_directories(geomatch_common PUBLIC ${PROJECT_SOURCE_DIR})
find_package(ZLIB REQUIRED)
target_link_libraries(geomatch_common PUBLIC nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB)
target_compile_definitions(geomatch_common PRIVATE
  GEOMATCH_ASSETS_DIR="${GEOMATCH_ASSETS_DIR}")

# Convex hulls (MuJoCo's convex pieces, the grasp-quality wrench spaces) with reentrant qhull
# (Debian: libqhull-dev).
find_path(GEOMATCH_QHULL_R_INCLUDE libqhull_r/libqhull_r.h)
find_library(GEOMATCH_QHULL_R_LIBRARY NAMES qhull_r)
if(NOT GEOMATCH_QHULL_R_INCLUDE OR NOT GEOMATCH_QHULL_R_LIBRARY)
  message(FATAL_ERROR "reentrant qhull (libqhull_r/libqhull_r.h, libqhull_r.so) not found: "
    "install libqhull-dev (scripts/setup.sh) or set GEOMATCH_QHULL_R_INCLUDE and GEOMATCH_QHULL_R_LIBRARY")
endif()

add_library(geomatch_geometry
  geometry/convex_hull.cpp
  geometry/inference_cloud.cpp
  geometry/tri_mesh.cpp
  geometry/mesh_io.cpp
  geometry/primitives.cpp
  geometry/surface_sampler.cpp
  geometry/kd_tree.cpp
  geometry/knn_graph.cpp
  geometry/point_cloud_io.cpp
  geometry/ray_pick.cpp
  geometry/surface_distance.cpp
  geometry/sdf_grid.cpp
  geometry/surface_field.cpp
  geometry/normal_estimation.cpp)
target_include_directories(geomatch_geometry PUBLIC ${NANOFLANN_INCLUDE_DIR})
target_include_directories(geomatch_geometry PRIVATE ${GEOMATCH_QHULL_R_INCLUDE})
target_link_libraries(geomatch_geometry PUBLIC geomatch_common Eigen3::Eigen PRIVATE assimp::assimp ${GEOMATCH_QHULL_R_LIBRARY})

add_library(geomatch_hand
  hand/mesh_resolver.cpp
  hand/hand_profile.cpp
  hand/hand_model.cpp
  hand/rotation6d.cpp
  hand/kinematics.cpp
  hand/keypoints.cpp
  hand/hand_cloud.cpp
  hand/keypoint_suggest.cpp
  hand/keypoint_reach.cpp
  hand/hand_checks.cpp
  hand/linkage_check.cpp
  hand/hand_ref.cpp)
target_link_libraries(geomatch_hand PUBLIC geomatch_geometry PRIVATE PkgConfig::URDFDOM)

# File formats: one reader and one writer per file the commands exchange (grasps, likelihood
# maps, poses, contacts).
add_library(geomatch_formats
  formats/grasps_file.cpp
  formats/likelihood_maps_file.cpp
  formats/pose_file.cpp
  formats/contacts_file.cpp
  formats/report_file.cpp
  formats/joint_grasps_file.cpp
  formats/dexgraspnet_qpos.cpp)
target_link_libraries(geomatch_formats PUBLIC geomatch_hand)

add_library(geomatch_data
  data/catalog.cpp
  data/grasp_dataset.cpp
  data/contact_labels.cpp
  data/multidex.cpp
  data/dataset_from_grasps.cpp)
target_link_libraries(geomatch_data PUBLIC geomatch_hand geomatch_formats)

find_package(Ceres REQUIRED)
add_library(geomatch_ik
  ik/ik_solver.cpp
  ik/grasp_touch.cpp
  ik/pose_step.cpp)
target_link_libraries(geomatch_ik PUBLIC geomatch_hand geomatch_formats PRIVATE Ceres::ceres)

pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
add_library(geomatch_sim
  sim/sim_options.cpp
  sim/sim_assets.cpp
  sim/shake.cpp
  sim/ode_world.cpp
  sim/mujoco_world.cpp
  sim/convex_decomposition.cpp
  sim/sim_contacts.cpp
  sim/ode_util.cpp)
# The second engine (Debian: libmujoco-dev), and the convex pieces MuJoCo's collisions need:
# HACD (libbullet-extras-dev) after meshoptimizer's simplification (libmeshoptimizer-dev).
find_package(mujoco REQUIRED)
find_package(meshoptimizer REQUIRED)
find_path(GEOMATCH_HACD_INCLUDE HACD/hacdHACD.h PATH_SUFFIXES bullet REQUIRED)
find_library(GEOMATCH_HACD_LIBRARY NAMES HACD REQUIRED)
target_include_directories(geomatch_sim PRIVATE ${GEOMATCH_HACD_INCLUDE})
target_link_libraries(geomatch_sim PUBLIC geomatch_hand PRIVATE PkgConfig::ODE mujoco::mujoco meshoptimizer::meshoptimizer
  ${GEOMATCH_HACD_LIBRARY})

add_library(geomatch_eval
  eval/grasp_eval.cpp
  eval/shake_batch.cpp
  eval/report_merge.cpp
  eval/grasp_quality.cpp)
target_link_libraries(geomatch_eval PUBLIC geomatch_formats geomatch_sim geomatch_data)

# The self-collision matrix's override files are SRDF, read with TinyXML (Debian: libtinyxml-dev,
# which urdfdom already needs).
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
add_library(geomatch_synth
  synth/grasp_synth.cpp
  synth/synth_hand.cpp
  synth/finger_groups.cpp
  synth/collision_matrix.cpp
  synth/collision_matrix_io.cpp)
target_link_libraries(geomatch_synth PUBLIC geomatch_hand geomatch_ik geomatch_sim PRIVATE Ceres::ceres PkgConfig::TINYXML)

add_library(geomatch_baselines
  baselines/baselines.cpp)
target_link_libraries(geomatch_baselines PUBLIC geomatch_hand geomatch_ik PRIVATE geomatch_data)

# The network: the only library with LibTorch; linked by geomatch-learn and its tests only.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE GEOMATCH_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
add_library(geomatch_model_config model/model_config.cpp)
target_link_libraries(geomatch_model_config PUBLIC geomatch_common)
add_library(geomatch_model
  model/geomatch_net.cpp
  model/fused_ops.cpp
  model/row_kernels.cpp
  model/net_inputs.cpp
  model/training_set.cpp
  model/contact_metrics.cpp
  model/checkpoint.cpp
  model/training.cpp
  model/predict.cpp
  model/multidex_pickle.cpp)
# Debian's Ceres puts ATLAS's libf77blas among the direct dependencies of every program that links
# it, ahead of LibTorch's own libblas.so.3, so the dynamic linker bound LibTorch's sgemm_ to ATLAS:
# measured in geomatch-learn, 40 GFLOP/s where OpenBLAS gives 160-180. Naming OpenBLAS next to
# LibTorch puts it first in the lookup order of every program with the model.
find_library(GEOMATCH_OPENBLAS NAMES libopenblas.so.0 openblas REQUIRED)
target_link_libraries(geomatch_model PUBLIC geomatch_model_config geomatch_data geomatch_ik ${TORCH_LIBRARIES} ${GEOMATCH_OPENBLAS})
target_compile_definitions(geomatch_model PRIVATE GEOMATCH_GIT_REVISION="${GEOMATCH_GIT_REVISION}")
# Every LibTorch translation unit parses torch/torch.h; a precompiled header parses it once per
# target (measured here: a TU in 73 s without it, 36 s with it, on a loaded machine), and debug
# information for LibTorch's templates costs another 40% (24 s with -g0), so these TUs go without.
target_precompile_headers(geomatch_model PRIVATE <torch/torch.h>)
target_compile_options(geomatch_model PRIVATE -g0)
