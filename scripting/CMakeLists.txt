pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4-c++)
orrery_add_module(NAME scripting
  SOURCES src/scripting_module.cpp
  PUBLIC_DEPS orrery::core orrery::atmosphere orrery::terrain orrery::render
  PRIVATE_DEPS PkgConfig::LUA)
