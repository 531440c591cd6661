// Compiling and linking the embedded shaders.
#include "gl_program.hpp"

#include <string>
#include <vector>

#include "aer/error.hpp"

namespace aer::gl {

namespace {

// The driver's log of a shader or program: get_iv/get_log are glGetShaderiv/glGetShaderInfoLog or
// glGetProgramiv/glGetProgramInfoLog.
template <typename GetIv, typename GetLog>
std::string infoLog(GLuint object, GetIv get_iv, GetLog get_log) {
  GLint log_length = 0;
  get_iv(object, GL_INFO_LOG_LENGTH, &log_length);
  std::vector<char> log(static_cast<size_t>(log_length > 1 ? log_length : 1), '\0');
  get_log(object, log_length, nullptr, log.data());
  return log.data();
}

GLuint compile(GLenum stage, std::string_view file, std::string_view defines) {
  const std::string_view embedded = shaderSource(file);
  if (embedded.empty()) throw Error("internal: shader " + std::string(file) + " is not embedded");
  std::string text(embedded);
  // `#include "name"` lines take the embedded file's text, one level deep (the surface colour's
  // snippets, which several stages share).
  for (size_t at = text.find("#include \""); at != std::string::npos;
       at = text.find("#include \"", at)) {
    const size_t open = at + 10, close = text.find('"', open);
    if (close == std::string::npos)
      throw Error("internal: shader " + std::string(file) + ": bad #include");
    const std::string name = text.substr(open, close - open);
    const std::string_view included = shaderSource(name);
    if (included.empty())
      throw Error("internal: shader " + std::string(file) + " includes " + name + ", not embedded");
    const size_t line_end = text.find('\n', close);
    text.replace(at, (line_end == std::string::npos ? text.size() : line_end + 1) - at,
                 std::string(included));
    at += included.size();
  }
  if (!defines.empty()) {
    const size_t line_end = text.find('\n');  // after "#version ..."
    text.insert(line_end == std::string::npos ? text.size() : line_end + 1, defines);
  }
  const GLuint shader = glCreateShader(stage);
  const GLchar* source = text.data();
  const GLint length = static_cast<GLint>(text.size());
  glShaderSource(shader, 1, &source, &length);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = infoLog(shader, glGetShaderiv, glGetShaderInfoLog);
    glDeleteShader(shader);
    throw Error("OpenGL driver rejected shader " + std::string(file) + ": " + log);
  }
  return shader;
}

}  // namespace

Program::Program(std::string_view vertex_file, std::string_view fragment_file,
                 std::string_view defines) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex_file, defines);
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, fragment_file, defines);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  id_ = glCreateProgram();
  glAttachShader(id_, vs);
  glAttachShader(id_, fs);
  glLinkProgram(id_);
  glDetachShader(id_, vs);
  glDetachShader(id_, fs);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    const std::string log = infoLog(id_, glGetProgramiv, glGetProgramInfoLog);
    glDeleteProgram(id_);
    id_ = 0;
    throw Error("OpenGL driver cannot link " + std::string(vertex_file) + " + " +
                std::string(fragment_file) + ": " + log);
  }
}

Program::~Program() {
  if (id_ != 0) glDeleteProgram(id_);
}

Program& Program::operator=(Program&& other) noexcept {
  if (this != &other) {
    if (id_ != 0) glDeleteProgram(id_);
    id_ = other.id_;
    other.id_ = 0;
  }
  return *this;
}

}  // namespace aer::gl
