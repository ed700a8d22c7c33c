#include <epoxy/gl.h>
// GLFW after epoxy so it does not pull in its own GL header.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <string>

#include "orrery/core/error.h"
#include "orrery/render/context.h"

namespace orrery::render {
namespace {

class GlfwWindow final : public Window {
 public:
  GlfwWindow(int width, int height, const std::string& title, bool visible) {
    glfwSetErrorCallback(nullptr);
    if (!glfwInit()) {
      const char* msg = nullptr;
      glfwGetError(&msg);
      throw Error(std::string("cannot open a window: GLFW init failed (") + (msg ? msg : "no display?") +
                  "); set DISPLAY (e.g. run under Xvfb); orrery render and orrery run --headless need no display");
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) {
      const char* msg = nullptr;
      glfwGetError(&msg);
      glfwTerminate();
      throw Error(std::string("cannot open a 4.5 core window: ") + (msg ? msg : "unknown GLFW error"));
    }
    make_current();
    glfwSwapInterval(1);
  }
  ~GlfwWindow() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  void make_current() override { glfwMakeContextCurrent(window_); }
  bool has_default_framebuffer() const override { return true; }
  void swap_buffers() override { glfwSwapBuffers(window_); }
  bool should_close() const override { return glfwWindowShouldClose(window_); }
  void poll_events() override { glfwPollEvents(); }
  void framebuffer_size(int& w, int& h) const override { glfwGetFramebufferSize(window_, &w, &h); }
  void* native_handle() const override { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::unique_ptr<Window> Window::create(int width, int height, const std::string& title, bool visible) {
  return std::make_unique<GlfwWindow>(width, height, title, visible);
}

}  // namespace orrery::render
