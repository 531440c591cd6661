#pragma once
// An offscreen colour + depth framebuffer (renderbuffers, DSA), shared by the renderer, the
// viewer's 3D view and the GL tests so that every size check and error message is the same.
// Needs a current OpenGL 4.5 context. Not RAII: release() before the context goes away.
// Errors (error.hpp): ensure() throws aer::Error for sizes the driver refuses or out of memory.
#include <epoxy/gl.h>

#include <cstdint>

namespace aer::gl {

struct RenderTarget {
  GLuint framebuffer = 0, color = 0, depth = 0;
  uint32_t width = 0, height = 0;
  GLenum color_format = GL_RGBA8;  // set before the first ensure (RGBA16F/R32UI targets exist)

  // Deletes the GL objects (if any); the target is then empty.
  void release();
  // Makes the target w x h, re-creating it only when the size changed. Throws aer::Error naming
  // the size when it is 0 or above GL_MAX_RENDERBUFFER_SIZE, when the driver runs out of memory
  // and when the framebuffer is incomplete; the target is then empty.
  void ensure(uint32_t w, uint32_t h);
};

}  // namespace aer::gl
