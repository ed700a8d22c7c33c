#pragma once
// The headless GL context every render test shares (one per test process). A machine that
// cannot make one fails the tests with the context's own message; nothing skips.
#include <memory>

#include "orrery/render/context.h"

namespace orrery::test {
inline render::GlContext& gl_context() {
  static std::unique_ptr<render::GlContext> ctx = render::GlContext::create_headless();
  return *ctx;
}
}  // namespace orrery::test
