#pragma once
// One small interface over the ways to get an OpenGL 3.3 core context. The renderer always draws
// into its own framebuffer, so a window and an offscreen context give the same pixels; they
// differ only here, in how the context is made.
#include <memory>
#include <string>
#include <vector>


namespace geomatch::render {

struct GlApi;  // render/gl_api.h; kept out of here so context files may include <GL/gl.h>
using GlProc = void (*)();

class GlContext {
 public:
  virtual ~GlContext();
  virtual void MakeCurrent() = 0;
  virtual GlProc GetProcAddress(const char* name) = 0;
  virtual void SwapBuffers() {}
  virtual bool Headless() const = 0;
  virtual std::string Name() const = 0;  // "osmesa" or "glfw"
  // The window behind a GLFW context (GLFWwindow*), nullptr for offscreen contexts.
  virtual void* NativeWindow() { return nullptr; }

  // Loads the GL function table of this context (after MakeCurrent).
  const GlApi& Gl();
  GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

 private:
  std::shared_ptr<GlApi> gl_;
};

struct ContextOptions {
  int width = 640;   // window or offscreen buffer size, pixels
  int height = 480;
  bool visible = false;  // GLFW only: show the window
  std::string title = "GeoMatch Studio";
};

// Backend names: "osmesa" (offscreen, no display), "glfw" (a window; needs a display),
// "auto" (glfw if a display is set and a window can be made, else osmesa). Unknown names and
// failures throw geomatch::Error listing the valid names or the reason.
std::unique_ptr<GlContext> CreateContext(const std::string& backend, const ContextOptions& options);
std::vector<std::string> ContextBackends();

// Implementations (each in its own file).
std::unique_ptr<GlContext> CreateOsMesaContext(const ContextOptions& options);
std::unique_ptr<GlContext> CreateGlfwContext(const ContextOptions& options);

}  // namespace geomatch::render
