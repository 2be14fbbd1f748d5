#pragma once
// Draws a Scene into the renderer's own multisampled framebuffer with OpenGL 3.3 core, then
// resolves it to a texture (for a window to show) and/or reads it back as an Image. The same
// scene gives the same pixels whichever context it runs in.
#include <map>
#include <memory>
#include <string>

#include "render/gl_api.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/scene.h"

namespace geomatch::render {

class Renderer {
 public:
  // Compiles the embedded shaders in `context` (made current); throws geomatch::Error with the
  // GLSL log when one fails, or when the context is not OpenGL 3.3 core capable.
  // `samples`: multisample anti-aliasing samples per pixel (1 = off), capped by the driver.
  explicit Renderer(GlContext& context, int samples = 4);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws `scene` at width x height pixels and reads it back (top row first).
  Image Render(const Scene& scene, int width, int height);
  // Draws and resolves only; returns the GL texture holding the picture (valid until the next
  // call), for a GUI to show without a read-back.
  unsigned RenderToTexture(const Scene& scene, int width, int height);

  // For windows: binds the window's own framebuffer, sets the viewport and clears it, so the
  // GUI can draw (ImGui's backend does its own drawing after this).
  void BeginWindowFrame(int framebuffer_width, int framebuffer_height);
  // Reads the window's framebuffer (what the user sees), e.g. for a screenshot of the whole app.
  Image ReadWindow(int framebuffer_width, int framebuffer_height);

  // "vendor | renderer | version" of the context, e.g. "Mesa | llvmpipe (LLVM 15...) | 4.5 (Core Profile) Mesa 22.3.6".
  std::string DriverInfo() const;
  int Samples() const { return samples_; }

 private:
  struct Program;
  struct GpuMesh;
  struct Targets;
  void EnsureTargets(int width, int height);
  void Draw(const Scene& scene, int width, int height);
  void DrawMeshes(const Scene& scene, const Eigen::Matrix4f& view, const Eigen::Matrix4f& proj, bool transparent);
  // outlines: the outline pass of the markers that ask for one (MarkerDraw::outline_hidden).
  void DrawSpheres(const Scene& scene, const Eigen::Matrix4f& view, const Eigen::Matrix4f& proj, bool outlines);
  void DrawLines(const Scene& scene, const Eigen::Matrix4f& view_proj);
  void DrawOverlay(const Scene& scene, const Eigen::Matrix4f& view_proj, int width, int height);
  GpuMesh& Upload(const std::shared_ptr<const MeshGeometry>& geometry);
  void EvictUnusedMeshes();
  Image ReadBack(unsigned framebuffer, int width, int height);

  GlContext& context_;
  const GlApi& gl_;
  std::unique_ptr<Program> mesh_program_, sphere_program_, line_program_, overlay_program_;
  std::map<const MeshGeometry*, std::unique_ptr<GpuMesh>> meshes_;
  std::unique_ptr<Targets> targets_;
  unsigned quad_vao_ = 0, quad_vbo_ = 0, instance_vbo_ = 0;
  unsigned dynamic_vao_ = 0, dynamic_vbo_ = 0;
  int samples_ = 4;
};

// The embedded source of shaders/<name>, or nullptr (generated at build time).
const char* ShaderSource(const std::string& name);

}  // namespace geomatch::render
