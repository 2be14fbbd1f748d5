# Writes OUTPUT, a C++ file defining geomatch::render::ShaderSource(name) over every file in
# SHADERS; run at build time (cmake -P) so editing a shader rebuilds the renderer.
string(REPLACE "|" ";" SHADERS "${SHADERS}")
set(body "")
set(table "")
foreach(file ${SHADERS})
  get_filename_component(name "${file}" NAME)
  file(READ "${file}" text)
  string(MAKE_C_IDENTIFIER "${name}" id)
  string(APPEND body "const char k_${id}[] = R\"GLSL(${text})GLSL\";\n")
  string(APPEND table "    {\"${name}\", k_${id}},\n")
endforeach()
file(WRITE "${OUTPUT}.tmp" "// Generated from shaders/ by cmake/EmbedShaders.cmake. Do not edit.\n"
  "#include <cstring>\n#include <string>\n\nnamespace geomatch::render {\nnamespace {\n${body}"
  "struct Entry { const char* name; const char* source; };\nconst Entry kShaders[] = {\n${table}};\n}  // namespace\n\n"
  "const char* ShaderSource(const std::string& name) {\n"
  "  for (const Entry& e : kShaders) {\n    if (name == e.name) return e.source;\n  }\n  return nullptr;\n}\n\n"
  "}  // namespace geomatch::render\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
