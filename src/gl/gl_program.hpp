#pragma once
// Internal to aer_gl: shader programs built from the embedded GLSL files (src/gl/shaders).
#include <epoxy/gl.h>

#include <string>
#include <string_view>

namespace aer::gl {

// Text of an embedded shader by file name ("aer.frag.glsl"); empty when there is none.
// Defined in the generated shaders.cpp (cmake/embed_text.cmake).
std::string_view shaderSource(std::string_view file_name);

// A linked program; deletes itself. Throws aer::Error with the driver's log on a compile or link
// error (a bug in aer, or a driver that lacks something GLSL 4.50 requires).
class Program {
 public:
  Program() = default;
  // defines: lines inserted after each stage's #version line, e.g. "#define AER_WORDS 2\n".
  Program(std::string_view vertex_file, std::string_view fragment_file,
          std::string_view defines = {});
  ~Program();
  Program(Program&& other) noexcept : id_(other.id_) { other.id_ = 0; }
  Program& operator=(Program&& other) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  GLuint id() const { return id_; }
  // Location of a uniform declared in the shader; -1 when the compiler dropped it (unused).
  GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

}  // namespace aer::gl
