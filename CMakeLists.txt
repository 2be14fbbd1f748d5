cmake_minimum_required(VERSION 3.25)
project(geomatch_studio VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(GEOMATCH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GEOMATCH_BUILD_TESTS "Build the tests" ON)
option(GEOMATCH_BUILD_BENCH "Build the benchmarks" ON)
# The sanitizer build only needs the fast, LibTorch-free unit tests.
option(GEOMATCH_WITH_TORCH "Build the LibTorch parts (model, training, prediction)" ON)

if(GEOMATCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

set(GEOMATCH_ASSETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")
set(GEOMATCH_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(core)
add_subdirectory(app)

if(GEOMATCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOMATCH_BUILD_BENCH AND NOT GEOMATCH_SANITIZE)
  add_subdirectory(bench)
endif()
