#version 330 core
// Two-sided Blinn-Phong with a head light and a fill light, in view space.
in vec3 v_position_view;
in vec3 v_color;
uniform vec4 u_color;
uniform float u_vertex_colors;  // 1: the per-vertex colours, 0: u_color
out vec4 frag_color;

vec3 Shade(vec3 n, vec3 view_dir, vec3 base) {
  vec3 key = normalize(vec3(-0.3, 0.6, 1.0));
  vec3 fill = normalize(vec3(0.6, -0.3, 0.4));
  float diffuse = 0.65 * max(dot(n, key), 0.0) + 0.25 * max(dot(n, fill), 0.0);
  float specular = 0.25 * pow(max(dot(n, normalize(key + view_dir)), 0.0), 32.0);
  return base * (0.28 + diffuse) + vec3(specular);
}

void main() {
  vec3 n = normalize(cross(dFdx(v_position_view), dFdy(v_position_view)));
  vec3 view_dir = normalize(-v_position_view);
  if (dot(n, view_dir) < 0.0) n = -n;
  vec3 base = u_vertex_colors > 0.5 ? v_color : u_color.rgb;
  frag_color = vec4(Shade(n, view_dir, base), u_color.a);
}
