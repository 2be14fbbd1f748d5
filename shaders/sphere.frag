#version 330 core
// Ray-sphere intersection per fragment: exact silhouette, normal and depth.
in vec3 v_quad_view;
flat in vec3 v_center_view;
flat in float v_radius;
flat in vec4 v_color;
uniform mat4 u_projection;
uniform float u_ring;  // 1: the outline pass, a ring at the silhouette in the marker's colour
out vec4 frag_color;

void main() {
  vec3 d = normalize(v_quad_view);  // ray from the eye (view-space origin)
  float b = dot(d, v_center_view);
  float disc = b * b - dot(v_center_view, v_center_view) + v_radius * v_radius;
  if (disc < 0.0) discard;
  if (u_ring > 0.5) {
    // How far from the centre the ray passes, as a fraction of the radius: 1 at the silhouette.
    float r = sqrt(max(dot(v_center_view, v_center_view) - b * b, 0.0)) / v_radius;
    if (r < 0.7) discard;
    frag_color = r > 0.9 ? vec4(0.05, 0.05, 0.07, 1.0) : vec4(v_color.rgb, 1.0);
    gl_FragDepth = 0.0;
    return;
  }
  vec3 hit = d * (b - sqrt(disc));
  vec3 n = (hit - v_center_view) / v_radius;
  vec4 clip = u_projection * vec4(hit, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
  vec3 key = normalize(vec3(-0.3, 0.6, 1.0));
  float diffuse = 0.7 * max(dot(n, key), 0.0) + 0.2 * max(n.z, 0.0);
  float specular = 0.3 * pow(max(dot(n, normalize(key - d)), 0.0), 40.0);
  frag_color = vec4(v_color.rgb * (0.35 + diffuse) + vec3(specular), v_color.a);
}
