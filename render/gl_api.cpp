#include "render/gl_api.h"

#include "core/common/error.h"

namespace geomatch::render {

void GlApi::Load(GlProcLoader loader, void* user) {
#define GEOMATCH_GL_LOAD(upper, fn)                                                  \
  fn = reinterpret_cast<PFNGL##upper##PROC>(loader("gl" #fn, user));                 \
  if (!fn) throw Error("OpenGL context lacks gl" #fn " (need OpenGL 3.3 core)");
  GEOMATCH_GL_FUNCTIONS(GEOMATCH_GL_LOAD)
#undef GEOMATCH_GL_LOAD
}

}  // namespace geomatch::render
