#pragma once
// Small RAII wrappers over GL 4.5 objects (direct state access). Internal to render/.
#include <epoxy/gl.h>

#include <string>
#include <utility>

namespace orrery::render::gl {

template <void (*Delete)(GLuint)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

void delete_buffer(GLuint id);
void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_program(GLuint id);

using Buffer = Handle<delete_buffer>;
using Texture = Handle<delete_texture>;
using Framebuffer = Handle<delete_framebuffer>;
using VertexArray = Handle<delete_vertex_array>;

Buffer make_buffer();
Texture make_texture(GLenum target);
Framebuffer make_framebuffer();
VertexArray make_vertex_array();

// A linked program from embedded shader files. Throws orrery::Error with the driver's
// log mapped back to file:line.
class Program {
 public:
  Program() = default;
  Program(const std::string& vertex_path, const std::string& fragment_path,
          const std::string& defines = "");
  GLuint id() const { return program_.id(); }
  GLint uniform(const char* name) const { return glGetUniformLocation(program_.id(), name); }

 private:
  Handle<delete_program> program_;
};

// Checks glGetError and throws orrery::Error naming `where`.
void check_error(const char* where);

}  // namespace orrery::render::gl
