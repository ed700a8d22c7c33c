orrery_add_module(NAME atmosphere
  SOURCES src/atmosphere_module.cpp
  PUBLIC_DEPS orrery::core)
