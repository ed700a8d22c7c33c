#pragma once
// A GL 4.5 core context, obtained three ways: provided by the host (wrap the current
// one), a GLFW window, or headless through EGL (Mesa llvmpipe: no X server, no GPU).
// No GL types in this header.
#include <memory>
#include <string>

namespace orrery::render {

class GlContext {
 public:
  virtual ~GlContext();
  // Headless EGL context (surfaceless platform; falls back to the default EGL display).
  // Throws orrery::Error with the EGL error when no 4.5 core context can be made.
  static std::unique_ptr<GlContext> create_headless();
  // The host's context, current on this thread; Orrery never destroys it.
  static std::unique_ptr<GlContext> wrap_current();

  virtual void make_current() = 0;
  virtual bool has_default_framebuffer() const { return false; }
  virtual void swap_buffers() {}
  // GL_RENDERER / GL_VERSION of the context (for logs and benchmarks).
  std::string renderer() const;
  std::string version() const;
};

// A GLFW window with its GL 4.5 core context. Needs a display (X or Xvfb).
class Window : public GlContext {
 public:
  static std::unique_ptr<Window> create(int width, int height, const std::string& title,
                                        bool visible = true);
  virtual bool should_close() const = 0;
  virtual void poll_events() = 0;
  virtual void framebuffer_size(int& width, int& height) const = 0;
  virtual void* native_handle() const = 0;  // GLFWwindow*, for hosts that add input
};

}  // namespace orrery::render
