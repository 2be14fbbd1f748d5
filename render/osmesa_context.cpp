// Offscreen OpenGL through Mesa's OSMesa (llvmpipe): no display, no GPU.
#include <GL/osmesa.h>

#include <vector>

#include "core/common/error.h"
#include "render/gl_context.h"

namespace geomatch::render {
namespace {

class OsMesaContext : public GlContext {
 public:
  explicit OsMesaContext(const ContextOptions& options) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_) throw Error("osmesa: cannot create an OpenGL 3.3 core context");
    // The renderer draws into its own framebuffer objects; the default buffer is never shown.
    buffer_.resize(4 * 16 * 16);
    MakeCurrent();
  }
  ~OsMesaContext() override { OSMesaDestroyContext(context_); }

  void MakeCurrent() override {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, 16, 16)) {
      throw Error("osmesa: cannot make the context current");
    }
  }
  GlProc GetProcAddress(const char* name) override {
    return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name));
  }
  bool Headless() const override { return true; }
  std::string Name() const override { return "osmesa"; }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> CreateOsMesaContext(const ContextOptions& options) {
  return std::make_unique<OsMesaContext>(options);
}

}  // namespace geomatch::render
