#pragma once
// The OpenGL 3.3 core functions the renderer uses, as a table of pointers loaded from the
// current context. Only render/ includes this header.
#include <GL/glcorearb.h>

#include <string>

namespace geomatch::render {

using GlProc = void (*)();  // also declared in gl_context.h
using GlProcLoader = GlProc (*)(const char* name, void* user);

#define GEOMATCH_GL_FUNCTIONS(X)                                                              \
  X(GETSTRING, GetString) X(GETINTEGERV, GetIntegerv) X(GETERROR, GetError)                    \
  X(VIEWPORT, Viewport) X(CLEARCOLOR, ClearColor) X(CLEAR, Clear) X(ENABLE, Enable)            \
  X(DISABLE, Disable) X(BLENDFUNC, BlendFunc) X(DEPTHMASK, DepthMask) X(DEPTHFUNC, DepthFunc)  \
  X(FINISH, Finish) X(LINEWIDTH, LineWidth) X(POLYGONOFFSET, PolygonOffset)                    \
  X(PIXELSTOREI, PixelStorei) X(READPIXELS, ReadPixels)                                        \
  X(GENBUFFERS, GenBuffers) X(DELETEBUFFERS, DeleteBuffers) X(BINDBUFFER, BindBuffer)          \
  X(BUFFERDATA, BufferData) X(GENVERTEXARRAYS, GenVertexArrays)                                \
  X(DELETEVERTEXARRAYS, DeleteVertexArrays) X(BINDVERTEXARRAY, BindVertexArray)                \
  X(ENABLEVERTEXATTRIBARRAY, EnableVertexAttribArray) X(DISABLEVERTEXATTRIBARRAY, DisableVertexAttribArray) \
  X(VERTEXATTRIBPOINTER, VertexAttribPointer) X(VERTEXATTRIBDIVISOR, VertexAttribDivisor)      \
  X(CREATESHADER, CreateShader) X(SHADERSOURCE, ShaderSource) X(COMPILESHADER, CompileShader)  \
  X(GETSHADERIV, GetShaderiv) X(GETSHADERINFOLOG, GetShaderInfoLog)                            \
  X(DELETESHADER, DeleteShader) X(CREATEPROGRAM, CreateProgram) X(ATTACHSHADER, AttachShader)  \
  X(LINKPROGRAM, LinkProgram) X(GETPROGRAMIV, GetProgramiv)                                    \
  X(GETPROGRAMINFOLOG, GetProgramInfoLog) X(DELETEPROGRAM, DeleteProgram)                      \
  X(USEPROGRAM, UseProgram) X(GETUNIFORMLOCATION, GetUniformLocation) X(UNIFORM1F, Uniform1f)  \
  X(UNIFORM2F, Uniform2f) X(UNIFORM3F, Uniform3f) X(UNIFORM4F, Uniform4f)                      \
  X(UNIFORMMATRIX4FV, UniformMatrix4fv) X(DRAWARRAYS, DrawArrays)                              \
  X(DRAWELEMENTS, DrawElements) X(DRAWARRAYSINSTANCED, DrawArraysInstanced)                    \
  X(GENFRAMEBUFFERS, GenFramebuffers) X(DELETEFRAMEBUFFERS, DeleteFramebuffers)                \
  X(BINDFRAMEBUFFER, BindFramebuffer) X(FRAMEBUFFERRENDERBUFFER, FramebufferRenderbuffer)      \
  X(FRAMEBUFFERTEXTURE2D, FramebufferTexture2D)                                                \
  X(CHECKFRAMEBUFFERSTATUS, CheckFramebufferStatus) X(GENRENDERBUFFERS, GenRenderbuffers)      \
  X(DELETERENDERBUFFERS, DeleteRenderbuffers) X(BINDRENDERBUFFER, BindRenderbuffer)            \
  X(RENDERBUFFERSTORAGEMULTISAMPLE, RenderbufferStorageMultisample)                            \
  X(BLITFRAMEBUFFER, BlitFramebuffer) X(GENTEXTURES, GenTextures)                              \
  X(DELETETEXTURES, DeleteTextures) X(BINDTEXTURE, BindTexture) X(TEXIMAGE2D, TexImage2D)      \
  X(TEXPARAMETERI, TexParameteri)

struct GlApi {
#define GEOMATCH_GL_MEMBER(upper, name) PFNGL##upper##PROC name = nullptr;
  GEOMATCH_GL_FUNCTIONS(GEOMATCH_GL_MEMBER)
#undef GEOMATCH_GL_MEMBER

  // Loads every function; throws geomatch::Error naming the first one the context lacks.
  void Load(GlProcLoader loader, void* user);
};

}  // namespace geomatch::render
