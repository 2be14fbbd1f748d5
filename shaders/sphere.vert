#version 330 core
// Sphere impostors: one camera-facing quad per instance, just in front of the sphere.
layout(location = 0) in vec2 a_corner;   // [-1, 1]^2
layout(location = 1) in vec3 i_center;   // world
layout(location = 2) in float i_radius;  // metres
layout(location = 3) in vec4 i_color;
uniform mat4 u_view;
uniform mat4 u_projection;
out vec3 v_quad_view;
flat out vec3 v_center_view;
flat out float v_radius;
flat out vec4 v_color;

void main() {
  vec3 c = (u_view * vec4(i_center, 1.0)).xyz;
  // The quad sits on the sphere's near side, grown so its silhouette fits in perspective.
  vec3 to_eye = normalize(-c);
  vec3 right = normalize(cross(vec3(0.0, 1.0, 0.0), to_eye));
  vec3 up = cross(to_eye, right);
  vec3 p = c + to_eye * i_radius + (a_corner.x * right + a_corner.y * up) * (i_radius * 1.6);
  v_quad_view = p;
  v_center_view = c;
  v_radius = i_radius;
  v_color = i_color;
  gl_Position = u_projection * vec4(p, 1.0);
}
