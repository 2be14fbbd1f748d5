#include "render/gl_context.h"

#include <cstdlib>

#include "core/common/error.h"
#include "render/gl_api.h"

namespace geomatch::render {

GlContext::GlContext() = default;
GlContext::~GlContext() = default;

const GlApi& GlContext::Gl() {
  if (!gl_) {
    auto api = std::make_shared<GlApi>();
    api->Load([](const char* name, void* self) { return static_cast<GlContext*>(self)->GetProcAddress(name); },
              this);
    gl_ = std::move(api);
  }
  return *gl_;
}

std::vector<std::string> ContextBackends() { return {"auto", "osmesa", "glfw"}; }

std::unique_ptr<GlContext> CreateContext(const std::string& backend, const ContextOptions& options) {
  if (backend == "osmesa") return CreateOsMesaContext(options);
  if (backend == "glfw") return CreateGlfwContext(options);
  if (backend == "auto") {
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((display && *display) || (wayland && *wayland)) {
      try {
        return CreateGlfwContext(options);
      } catch (const Error&) {
        // No usable window system after all: fall back to offscreen.
      }
    }
    return CreateOsMesaContext(options);
  }
  std::string names;
  for (const auto& n : ContextBackends()) names += (names.empty() ? "" : ", ") + n;
  throw Error("unknown render backend '" + backend + "' (valid: " + names + ")");
}

}  // namespace geomatch::render
