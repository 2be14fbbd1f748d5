#version 330 core
// Lit triangle meshes: positions only; the fragment shader derives flat normals.
layout(location = 0) in vec3 a_position;
uniform mat4 u_model_view;
uniform mat4 u_projection;
out vec3 v_position_view;

void main() {
  vec4 p = u_model_view * vec4(a_position, 1.0);
  v_position_view = p.xyz;
  gl_Position = u_projection * p;
}
