# OpenGL 3.3 core renderer. All gl* calls go through GlApi, loaded from the current context's
# proc-address function, so OSMesa and GLFW (libGL via GLX) never clash at link time.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
find_library(STB_LIBRARY stb REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
find_package(ZLIB REQUIRED)

file(GLOB GEOMATCH_SHADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert
     ${PROJECT_SOURCE_DIR}/shaders/*.frag)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
string(REPLACE ";" "|" shader_list "${GEOMATCH_SHADERS}")
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded} "-DSHADERS=${shader_list}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  DEPENDS ${GEOMATCH_SHADERS} ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

add_library(geomatch_render
  gl_api.cpp
  gl_context.cpp
  osmesa_context.cpp
  glfw_context.cpp
  camera.cpp
  colormap.cpp
  image.cpp
  text.cpp
  plot.cpp
  renderer.cpp
  gltf_export.cpp
  label_layout.cpp
  ${embedded})
target_include_directories(geomatch_render PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(geomatch_render
  PUBLIC Eigen3::Eigen
  PRIVATE geomatch_common assimp::assimp PkgConfig::OSMESA PkgConfig::GLFW ${STB_LIBRARY} ZLIB::ZLIB)
