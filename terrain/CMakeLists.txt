orrery_add_module(NAME terrain
  SOURCES src/terrain_module.cpp
  PUBLIC_DEPS orrery::core)
