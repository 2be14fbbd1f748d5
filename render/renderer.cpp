#include "render/renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/common/error.h"
#include "render/camera.h"
#include "render/label_layout.h"
#include "render/text.h"

namespace geomatch::render {

struct Renderer::Program {
  const GlApi& gl;
  GLuint id = 0;
  Program(const GlApi& api, const std::string& vert, const std::string& frag) : gl(api) {
    const GLuint vs = Compile(GL_VERTEX_SHADER, vert);
    const GLuint fs = Compile(GL_FRAGMENT_SHADER, frag);
    id = gl.CreateProgram();
    gl.AttachShader(id, vs);
    gl.AttachShader(id, fs);
    gl.LinkProgram(id);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetProgramInfoLog(id, sizeof(log), nullptr, log);
      throw Error("shaders " + vert + " + " + frag + " fail to link: " + OneLine(log));
    }
  }
  ~Program() { gl.DeleteProgram(id); }
  GLint Uniform(const char* name) const { return gl.GetUniformLocation(id, name); }

 private:
  static std::string OneLine(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    return s;
  }
  GLuint Compile(GLenum type, const std::string& name) {
    const char* source = ShaderSource(name);
    if (!source) throw Error("shader " + name + " is not embedded in this build");
    const GLuint shader = gl.CreateShader(type);
    gl.ShaderSource(shader, 1, &source, nullptr);
    gl.CompileShader(shader);
    GLint ok = 0;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetShaderInfoLog(shader, sizeof(log), nullptr, log);
      gl.DeleteShader(shader);
      throw Error("shader " + name + " fails to compile: " + OneLine(log));
    }
    return shader;
  }
};

struct Renderer::GpuMesh {
  std::weak_ptr<const MeshGeometry> owner;
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;
  bool colored = false;  // per-vertex colours (attribute 1)
};

struct Renderer::Targets {
  int width = 0, height = 0;
  GLuint msaa_fbo = 0, color_rb = 0, depth_rb = 0;
  GLuint resolve_fbo = 0, resolve_tex = 0;
};

namespace {

void SetMatrix(const GlApi& gl, GLint location, const Eigen::Matrix4f& m) {
  gl.UniformMatrix4fv(location, 1, GL_FALSE, m.data());  // Eigen is column-major, as GL wants
}

// Grid spacing: a power of ten giving roughly 10-20 cells across the scene.
float GridStep(float extent) {
  const float step = std::pow(10.0f, std::floor(std::log10(std::max(extent, 1e-4f) / 8)));
  return extent / step > 20 ? step * 2 : step;
}

}  // namespace

Renderer::Renderer(GlContext& context, int samples)
    : context_(context), gl_((context.MakeCurrent(), context.Gl())) {
  mesh_program_ = std::make_unique<Program>(gl_, "mesh.vert", "mesh.frag");
  sphere_program_ = std::make_unique<Program>(gl_, "sphere.vert", "sphere.frag");
  line_program_ = std::make_unique<Program>(gl_, "line.vert", "line.frag");
  overlay_program_ = std::make_unique<Program>(gl_, "overlay.vert", "line.frag");
  GLint max_samples = 0;
  gl_.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = std::clamp(samples, 1, std::max(max_samples, 1));

  const float quad[] = {-1, -1, 1, -1, 1, 1, -1, -1, 1, 1, -1, 1};
  gl_.GenVertexArrays(1, &quad_vao_);
  gl_.BindVertexArray(quad_vao_);
  gl_.GenBuffers(1, &quad_vbo_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, quad_vbo_);
  gl_.BufferData(GL_ARRAY_BUFFER, sizeof(quad), quad, GL_STATIC_DRAW);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl_.GenBuffers(1, &instance_vbo_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, instance_vbo_);
  const GLsizei stride = 8 * sizeof(float);  // centre 3, radius 1, colour 4
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  gl_.VertexAttribDivisor(1, 1);
  gl_.EnableVertexAttribArray(2);
  gl_.VertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
  gl_.VertexAttribDivisor(2, 1);
  gl_.EnableVertexAttribArray(3);
  gl_.VertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(4 * sizeof(float)));
  gl_.VertexAttribDivisor(3, 1);

  // Lines and overlay share one streaming buffer: position (3 or 2 floats) + colour (4).
  gl_.GenVertexArrays(1, &dynamic_vao_);
  gl_.GenBuffers(1, &dynamic_vbo_);
  gl_.BindVertexArray(0);
}

Renderer::~Renderer() {
  context_.MakeCurrent();
  for (auto& [key, mesh] : meshes_) {
    gl_.DeleteVertexArrays(1, &mesh->vao);
    gl_.DeleteBuffers(1, &mesh->vbo);
    gl_.DeleteBuffers(1, &mesh->ebo);
  }
  if (targets_) {
    gl_.DeleteFramebuffers(1, &targets_->msaa_fbo);
    gl_.DeleteFramebuffers(1, &targets_->resolve_fbo);
    gl_.DeleteRenderbuffers(1, &targets_->color_rb);
    gl_.DeleteRenderbuffers(1, &targets_->depth_rb);
    gl_.DeleteTextures(1, &targets_->resolve_tex);
  }
  gl_.DeleteBuffers(1, &quad_vbo_);
  gl_.DeleteBuffers(1, &instance_vbo_);
  gl_.DeleteBuffers(1, &dynamic_vbo_);
  gl_.DeleteVertexArrays(1, &quad_vao_);
  gl_.DeleteVertexArrays(1, &dynamic_vao_);
}

std::string Renderer::DriverInfo() const {
  auto str = [&](GLenum e) {
    const GLubyte* s = gl_.GetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_VENDOR) + " | " + str(GL_RENDERER) + " | " + str(GL_VERSION);
}

void Renderer::EnsureTargets(int width, int height) {
  if (targets_ && targets_->width == width && targets_->height == height) return;
  if (!targets_) {
    targets_ = std::make_unique<Targets>();
    gl_.GenFramebuffers(1, &targets_->msaa_fbo);
    gl_.GenFramebuffers(1, &targets_->resolve_fbo);
    gl_.GenRenderbuffers(1, &targets_->color_rb);
    gl_.GenRenderbuffers(1, &targets_->depth_rb);
    gl_.GenTextures(1, &targets_->resolve_tex);
  }
  targets_->width = width;
  targets_->height = height;
  gl_.BindRenderbuffer(GL_RENDERBUFFER, targets_->color_rb);
  gl_.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, targets_->depth_rb);
  gl_.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, width, height);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, targets_->msaa_fbo);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, targets_->color_rb);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, targets_->depth_rb);
  if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw Error("renderer: multisampled framebuffer " + std::to_string(width) + "x" +
                std::to_string(height) + " is incomplete");
  }
  gl_.BindTexture(GL_TEXTURE_2D, targets_->resolve_tex);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, targets_->resolve_fbo);
  gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, targets_->resolve_tex, 0);
  if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw Error("renderer: resolve framebuffer is incomplete");
  }
}

Renderer::GpuMesh& Renderer::Upload(const std::shared_ptr<const MeshGeometry>& geometry) {
  auto& slot = meshes_[geometry.get()];
  if (slot && slot->owner.lock() == geometry) return *slot;
  if (!slot) {
    slot = std::make_unique<GpuMesh>();
    gl_.GenVertexArrays(1, &slot->vao);
    gl_.GenBuffers(1, &slot->vbo);
    gl_.GenBuffers(1, &slot->ebo);
  }
  slot->owner = geometry;
  slot->count = static_cast<GLsizei>(geometry->indices.size());
  gl_.BindVertexArray(slot->vao);
  gl_.BindBuffer(GL_ARRAY_BUFFER, slot->vbo);
  // Positions, then the colours if there are one per vertex.
  slot->colored = !geometry->colors.empty() && geometry->colors.size() == geometry->positions.size();
  std::vector<float> packed;  // only a coloured mesh needs the copy
  if (slot->colored) {
    packed = geometry->positions;
    packed.insert(packed.end(), geometry->colors.begin(), geometry->colors.end());
  }
  const std::vector<float>& data = slot->colored ? packed : geometry->positions;
  gl_.BufferData(GL_ARRAY_BUFFER, data.size() * sizeof(float), data.data(), GL_STATIC_DRAW);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  if (slot->colored) {
    gl_.EnableVertexAttribArray(1);
    gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float),
                            reinterpret_cast<const void*>(geometry->positions.size() * sizeof(float)));
  } else {
    gl_.DisableVertexAttribArray(1);
  }
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, slot->ebo);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, geometry->indices.size() * sizeof(uint32_t), geometry->indices.data(), GL_STATIC_DRAW);
  gl_.BindVertexArray(0);
  return *slot;
}

void Renderer::EvictUnusedMeshes() {
  for (auto it = meshes_.begin(); it != meshes_.end();) {
    if (it->second->owner.expired()) {
      gl_.DeleteVertexArrays(1, &it->second->vao);
      gl_.DeleteBuffers(1, &it->second->vbo);
      gl_.DeleteBuffers(1, &it->second->ebo);
      it = meshes_.erase(it);
    } else {
      ++it;
    }
  }
}

void Renderer::DrawMeshes(const Scene& scene, const Eigen::Matrix4f& view, const Eigen::Matrix4f& proj,
                          bool transparent) {
  std::vector<const MeshDraw*> items;
  for (const MeshDraw& m : scene.meshes) {
    if (m.geometry && !m.geometry->indices.empty() && (m.color[3] < 1.0f) == transparent) items.push_back(&m);
  }
  if (items.empty()) return;
  if (transparent) {
    // Back to front by the distance of each mesh's origin from the eye.
    auto depth = [&](const MeshDraw* m) { return (view * m->model).col(3).z(); };
    std::stable_sort(items.begin(), items.end(), [&](auto* a, auto* b) { return depth(a) < depth(b); });
    gl_.Enable(GL_BLEND);
    gl_.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl_.DepthMask(GL_FALSE);
  }
  gl_.UseProgram(mesh_program_->id);
  SetMatrix(gl_, mesh_program_->Uniform("u_projection"), proj);
  const GLint mv = mesh_program_->Uniform("u_model_view");
  const GLint color = mesh_program_->Uniform("u_color");
  const GLint vertex_colors = mesh_program_->Uniform("u_vertex_colors");
  for (const MeshDraw* m : items) {
    GpuMesh& gpu = Upload(m->geometry);
    SetMatrix(gl_, mv, view * m->model);
    gl_.Uniform4f(color, m->color[0], m->color[1], m->color[2], m->color[3]);
    gl_.Uniform1f(vertex_colors, gpu.colored ? 1.0f : 0.0f);
    gl_.BindVertexArray(gpu.vao);
    gl_.DrawElements(GL_TRIANGLES, gpu.count, GL_UNSIGNED_INT, nullptr);
  }
  if (transparent) {
    gl_.DepthMask(GL_TRUE);
    gl_.Disable(GL_BLEND);
  }
}

void Renderer::DrawSpheres(const Scene& scene, const Eigen::Matrix4f& view, const Eigen::Matrix4f& proj,
                           bool outlines) {
  std::vector<float> data;
  auto add = [&](const Eigen::Vector3f& p, float r, const Eigen::Vector3f& rgb, float a) {
    data.insert(data.end(), {p.x(), p.y(), p.z(), r, rgb.x(), rgb.y(), rgb.z(), a});
  };
  for (const PointSetDraw& set : scene.points) {
    if (outlines) break;
    const float span = set.scalar_max - set.scalar_min;
    for (size_t i = 0; i < set.positions.size(); ++i) {
      if (i < set.scalars.size()) {
        const float t = span > 0 ? (set.scalars[i] - set.scalar_min) / span : 0.5f;
        add(set.positions[i], set.radius, MapColor(set.colormap, t), 1);
      } else {
        add(set.positions[i], set.radius, set.color.head<3>(), 1);
      }
    }
  }
  for (const MarkerDraw& m : scene.markers) {
    if (!outlines || m.outline_hidden) add(m.position, m.radius, m.color.head<3>(), 1);
  }
  if (data.empty()) return;
  gl_.UseProgram(sphere_program_->id);
  SetMatrix(gl_, sphere_program_->Uniform("u_view"), view);
  SetMatrix(gl_, sphere_program_->Uniform("u_projection"), proj);
  gl_.Uniform1f(sphere_program_->Uniform("u_ring"), outlines ? 1.0f : 0.0f);
  // The outline pass goes over everything drawn so far, hidden or not.
  if (outlines) gl_.Disable(GL_DEPTH_TEST);
  gl_.BindVertexArray(quad_vao_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, instance_vbo_);
  gl_.BufferData(GL_ARRAY_BUFFER, data.size() * sizeof(float), data.data(), GL_STREAM_DRAW);
  gl_.DrawArraysInstanced(GL_TRIANGLES, 0, 6, static_cast<GLsizei>(data.size() / 8));
  if (outlines) gl_.Enable(GL_DEPTH_TEST);
}

void Renderer::DrawLines(const Scene& scene, const Eigen::Matrix4f& view_proj) {
  std::vector<float> data;  // x y z r g b a
  auto add = [&](const Eigen::Vector3f& p, const Eigen::Vector4f& c) {
    data.insert(data.end(), {p.x(), p.y(), p.z(), c[0], c[1], c[2], c[3]});
  };
  const Bounds3f bounds = SceneBounds(scene);
  if (scene.grid && !bounds.Empty()) {
    const Eigen::Vector3f centre = 0.5f * (bounds.min + bounds.max);
    const float extent = 1.6f * std::max((bounds.max - bounds.min).head<2>().maxCoeff(), 1e-3f);
    const float step = GridStep(extent);
    const int n = static_cast<int>(std::ceil(extent / step / 2));
    const float z = bounds.min.z() - 1e-4f;
    const float x0 = std::round(centre.x() / step) * step, y0 = std::round(centre.y() / step) * step;
    const Eigen::Vector4f minor(0.80f, 0.80f, 0.82f, 1), major(0.62f, 0.62f, 0.66f, 1);
    for (int i = -n; i <= n; ++i) {
      const Eigen::Vector4f& c = (i % 5 == 0) ? major : minor;
      add({x0 + i * step, y0 - n * step, z}, c);
      add({x0 + i * step, y0 + n * step, z}, c);
      add({x0 - n * step, y0 + i * step, z}, c);
      add({x0 + n * step, y0 + i * step, z}, c);
    }
  }
  for (const LineSetDraw& set : scene.lines) {
    for (size_t i = 0; i + 1 < set.points.size(); i += 2) {
      add(set.points[i], set.color);
      add(set.points[i + 1], set.color);
    }
  }
  if (data.empty()) return;
  gl_.UseProgram(line_program_->id);
  SetMatrix(gl_, line_program_->Uniform("u_view_projection"), view_proj);
  gl_.BindVertexArray(dynamic_vao_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, dynamic_vbo_);
  gl_.BufferData(GL_ARRAY_BUFFER, data.size() * sizeof(float), data.data(), GL_STREAM_DRAW);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  gl_.DrawArrays(GL_LINES, 0, static_cast<GLsizei>(data.size() / 7));
}

void Renderer::DrawOverlay(const Scene& scene, const Eigen::Matrix4f& view_proj, int width, int height) {
  std::vector<OverlayVertex> v;
  const Eigen::Vector4f ink(0.08f, 0.08f, 0.1f, 1);
  // Labels keep off the colour bar and the texts (legends).
  std::vector<LabelRect> keep_clear;
  if (scene.colorbar) {
    // The bar with its value labels (up to about 7 characters), and its title above.
    const float title = TextWidth(scene.colorbar->title, 2);
    keep_clear.push_back({{width - 150.0f, height * 0.2f - 10}, {150.0f, height * 0.6f + 20}});
    keep_clear.push_back({{width - 36.0f - title, height * 0.2f - 30}, {title + 36.0f, 20.0f}});
  }
  for (const TextDraw& t : scene.texts) keep_clear.push_back({t.pixel, {TextWidth(t.text, t.scale), 8 * t.scale}});
  AppendMarkerLabels(v, scene.markers, view_proj, width, height, keep_clear);
  if (scene.colorbar) {
    const ColorBarDraw& bar = *scene.colorbar;
    const float x0 = width - 60.0f, x1 = width - 36.0f;
    const float y0 = height * 0.2f, y1 = height * 0.8f;
    const int steps = 32;
    for (int i = 0; i < steps; ++i) {
      const float t_top = 1 - float(i) / steps, t_bottom = 1 - float(i + 1) / steps;
      const Eigen::Vector4f ct = MapColor(bar.colormap, t_top).homogeneous();
      const Eigen::Vector4f cb = MapColor(bar.colormap, t_bottom).homogeneous();
      const float ya = y0 + (y1 - y0) * i / steps, yb = y0 + (y1 - y0) * (i + 1) / steps;
      AppendRect(v, x0, ya, x1, yb, ct, ct, cb, cb);
    }
    // Enough decimals to tell the three labels apart, no more.
    const float range = std::max(std::abs(bar.max - bar.min), 1e-30f);
    const int decimals = std::clamp(2 - static_cast<int>(std::floor(std::log10(range))), 0, 12);
    auto label = [&](float value, float y) {
      char text[48];
      std::snprintf(text, sizeof(text), "%.*f", decimals, value);
      AppendText(v, text, x0 - 8 - TextWidth(text, 2), y - 7, 2, ink);
    };
    label(bar.max, y0);
    label(bar.min, y1);
    label(0.5f * (bar.min + bar.max), 0.5f * (y0 + y1));
    if (!bar.title.empty()) AppendText(v, bar.title, std::min(x1 - TextWidth(bar.title, 2), x0), y0 - 28, 2, ink);
  }
  for (const RectDraw& r : scene.rects) {
    AppendRect(v, r.min.x(), r.min.y(), r.max.x(), r.max.y(), r.color, r.color, r.color, r.color);
  }
  for (const TextDraw& t : scene.texts) AppendText(v, t.text, t.pixel.x(), t.pixel.y(), t.scale, t.color);
  if (v.empty()) return;
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Enable(GL_BLEND);
  gl_.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl_.UseProgram(overlay_program_->id);
  gl_.Uniform2f(overlay_program_->Uniform("u_viewport"), float(width), float(height));
  gl_.BindVertexArray(dynamic_vao_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, dynamic_vbo_);
  gl_.BufferData(GL_ARRAY_BUFFER, v.size() * sizeof(OverlayVertex), v.data(), GL_STREAM_DRAW);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(OverlayVertex), nullptr);
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(OverlayVertex), reinterpret_cast<void*>(2 * sizeof(float)));
  gl_.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(v.size()));
  gl_.Disable(GL_BLEND);
  gl_.Enable(GL_DEPTH_TEST);
}

void Renderer::Draw(const Scene& scene, int width, int height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw Error("renderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is out of range (1..16384)");
  }
  context_.MakeCurrent();
  EnsureTargets(width, height);
  EvictUnusedMeshes();
  gl_.BindFramebuffer(GL_FRAMEBUFFER, targets_->msaa_fbo);
  gl_.Viewport(0, 0, width, height);
  gl_.ClearColor(scene.background[0], scene.background[1], scene.background[2], 1);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_LESS);
  gl_.Enable(GL_MULTISAMPLE);
  const float aspect = float(width) / float(height);
  const Eigen::Matrix4f view = ViewMatrix(scene.camera);
  const Eigen::Matrix4f proj = ProjectionMatrix(scene.camera, aspect);
  DrawMeshes(scene, view, proj, false);
  DrawSpheres(scene, view, proj, false);
  DrawLines(scene, proj * view);
  DrawMeshes(scene, view, proj, true);
  DrawSpheres(scene, view, proj, true);
  DrawOverlay(scene, proj * view, width, height);
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, targets_->msaa_fbo);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, targets_->resolve_fbo);
  gl_.BlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_.BindVertexArray(0);
  if (const GLenum error = gl_.GetError(); error != GL_NO_ERROR) {
    throw Error("renderer: OpenGL error 0x" + [&] {
      char hex[16];
      std::snprintf(hex, sizeof(hex), "%04x", error);
      return std::string(hex);
    }());
  }
}

unsigned Renderer::RenderToTexture(const Scene& scene, int width, int height) {
  Draw(scene, width, height);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  return targets_->resolve_tex;
}

void Renderer::BeginWindowFrame(int framebuffer_width, int framebuffer_height) {
  context_.MakeCurrent();
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl_.Viewport(0, 0, framebuffer_width, framebuffer_height);
  gl_.ClearColor(0.12f, 0.12f, 0.14f, 1);
  gl_.Clear(GL_COLOR_BUFFER_BIT);
}

Image Renderer::ReadWindow(int framebuffer_width, int framebuffer_height) {
  context_.MakeCurrent();
  return ReadBack(0, framebuffer_width, framebuffer_height);
}

Image Renderer::Render(const Scene& scene, int width, int height) {
  Draw(scene, width, height);
  return ReadBack(targets_->resolve_fbo, width, height);
}

Image Renderer::ReadBack(unsigned framebuffer, int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.resize(static_cast<size_t>(width) * height * 4);
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  // BGRA is Mesa's native order (a plain copy); one pass then swizzles, makes alpha opaque and
  // flips rows, since GL's first row is the bottom one and images here start at the top.
  std::vector<uint8_t> bgra(image.rgba.size());
  gl_.ReadPixels(0, 0, width, height, GL_BGRA, GL_UNSIGNED_BYTE, bgra.data());
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  const size_t row = static_cast<size_t>(width) * 4;
  for (int y = 0; y < height; ++y) {
    const uint8_t* src = &bgra[(height - 1 - y) * row];
    uint8_t* dst = &image.rgba[y * row];
    for (int x = 0; x < width; ++x, src += 4, dst += 4) {
      dst[0] = src[2];
      dst[1] = src[1];
      dst[2] = src[0];
      dst[3] = 255;
    }
  }
  return image;
}

}  // namespace geomatch::render
