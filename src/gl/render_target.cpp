#include "aer/render_target.hpp"

#include <string>

#include "aer/error.hpp"

namespace aer::gl {

void RenderTarget::release() {
  if (framebuffer != 0) glDeleteFramebuffers(1, &framebuffer);
  if (color != 0) glDeleteRenderbuffers(1, &color);
  if (depth != 0) glDeleteRenderbuffers(1, &depth);
  framebuffer = color = depth = 0;
  width = height = 0;
}

void RenderTarget::ensure(uint32_t w, uint32_t h) {
  if (framebuffer != 0 && w == width && h == height) return;
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (w == 0 || h == 0 || w > uint32_t(max_size) || h > uint32_t(max_size)) {
    throw Error("render size " + std::to_string(w) + "x" + std::to_string(h) +
                " is outside what the OpenGL driver supports (1.." + std::to_string(max_size) +
                " per side, supersampling included)");
  }
  release();
  glCreateRenderbuffers(1, &color);
  glNamedRenderbufferStorage(color, color_format, GLsizei(w), GLsizei(h));
  glCreateRenderbuffers(1, &depth);
  glNamedRenderbufferStorage(depth, GL_DEPTH_COMPONENT24, GLsizei(w), GLsizei(h));
  glCreateFramebuffers(1, &framebuffer);
  glNamedFramebufferRenderbuffer(framebuffer, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glNamedFramebufferRenderbuffer(framebuffer, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  const GLenum status = glCheckNamedFramebufferStatus(framebuffer, GL_FRAMEBUFFER);
  if (glGetError() == GL_OUT_OF_MEMORY) {
    release();
    throw Error("out of GPU memory for a " + std::to_string(w) + "x" + std::to_string(h) +
                " render target");
  }
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    release();
    throw Error("the OpenGL driver cannot render to a " + std::to_string(w) + "x" +
                std::to_string(h) + " offscreen target (framebuffer status " +
                std::to_string(status) + ")");
  }
  width = w;
  height = h;
}

}  // namespace aer::gl
