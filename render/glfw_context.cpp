// A window with an OpenGL 3.3 core context through GLFW (needs a display, e.g. Xvfb).
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <string>

#include "core/common/error.h"
#include "render/gl_context.h"

namespace geomatch::render {
namespace {

std::string last_glfw_error;

class GlfwContext : public GlContext {
 public:
  explicit GlfwContext(const ContextOptions& options) {
    glfwSetErrorCallback([](int, const char* text) { last_glfw_error = text; });
    if (!glfwInit()) throw Error("glfw: cannot initialise (" + last_glfw_error + "); is a display set?");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
    window_ = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      throw Error("glfw: cannot create an OpenGL 3.3 core window (" + last_glfw_error + ")");
    }
    MakeCurrent();
  }
  ~GlfwContext() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }

  void MakeCurrent() override { glfwMakeContextCurrent(window_); }
  GlProc GetProcAddress(const char* name) override { return glfwGetProcAddress(name); }
  void SwapBuffers() override { glfwSwapBuffers(window_); }
  bool Headless() const override { return false; }
  std::string Name() const override { return "glfw"; }
  void* NativeWindow() override { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::unique_ptr<GlContext> CreateGlfwContext(const ContextOptions& options) {
  return std::make_unique<GlfwContext>(options);
}

}  // namespace geomatch::render
