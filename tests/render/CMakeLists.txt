orrery_add_test(NAME test_render
  SOURCES test_gl_basic.cpp test_shader_library.cpp test_sky_images.cpp test_gpu_cpu.cpp test_terrain_render.cpp
  DEPS orrery::render orrery::atmosphere orrery::terrain orrery::core LABELS "render;gl")
