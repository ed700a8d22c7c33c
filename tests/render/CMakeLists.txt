orrery_add_test(NAME test_render
  SOURCES test_gl_basic.cpp test_shader_library.cpp test_sky_images.cpp
  DEPS orrery::render orrery::core LABELS "render;gl")
