#version 330 core
// Lit triangle meshes: positions, and colours per vertex where the geometry has them (a field
// painted on the surface); the fragment shader derives flat normals.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_color;
uniform mat4 u_model_view;
uniform mat4 u_projection;
out vec3 v_position_view;
out vec3 v_color;

void main() {
  vec4 p = u_model_view * vec4(a_position, 1.0);
  v_position_view = p.xyz;
  v_color = a_color;
  gl_Position = u_projection * p;
}
