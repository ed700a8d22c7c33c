#include "gl_util.h"

#include "orrery/core/error.h"
#include "orrery/render/shader_library.h"

namespace orrery::render::gl {

void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_texture(GLuint id) { glDeleteTextures(1, &id); }
void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_program(GLuint id) { glDeleteProgram(id); }

Buffer make_buffer() {
  GLuint id = 0;
  glCreateBuffers(1, &id);
  return Buffer(id);
}
Texture make_texture(GLenum target) {
  GLuint id = 0;
  glCreateTextures(target, 1, &id);
  return Texture(id);
}
Framebuffer make_framebuffer() {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  return Framebuffer(id);
}
VertexArray make_vertex_array() {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  return VertexArray(id);
}

static GLuint compile(GLenum stage, const ExpandedShader& src, const std::string& path) {
  GLuint s = glCreateShader(stage);
  const char* text = src.text.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw Error("shader compile error in " + path + ":\n" + map_shader_log(log, src));
  }
  return s;
}

Program::Program(const std::string& vertex_path, const std::string& fragment_path,
                 const std::string& defines) {
  ExpandedShader vs = expand_shader(vertex_path, defines);
  ExpandedShader fs = expand_shader(fragment_path, defines);
  GLuint v = compile(GL_VERTEX_SHADER, vs, vertex_path);
  GLuint f = 0;
  try {
    f = compile(GL_FRAGMENT_SHADER, fs, fragment_path);
  } catch (...) {
    glDeleteShader(v);
    throw;
  }
  GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    throw Error("shader link error (" + vertex_path + " + " + fragment_path + "):\n" + log);
  }
  program_ = Handle<delete_program>(p);
}

void check_error(const char* where) {
  GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw Error(std::string("OpenGL error 0x") + std::to_string(e) + " in " + where);
}

}  // namespace orrery::render::gl
