orrery_add_module(NAME render
  SOURCES src/render_module.cpp
  PUBLIC_DEPS orrery::core orrery::atmosphere orrery::terrain)
