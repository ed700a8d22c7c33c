orrery_add_module(NAME atmosphere
  SOURCES src/parameters.cpp src/presets.cpp src/reference.cpp src/tables.cpp
          src/evaluator.cpp src/lut.cpp src/view_classes.cpp src/monte_carlo.cpp src/atmosphere_system.cpp src/points_csv.cpp src/quality.cpp
  PUBLIC_DEPS orrery::core)

# The shaders compiled as C++ (evaluate.glsl, lut.glsl) never read errno: without it a
# square root or an exponential needs no slow path for the errno of a negative or
# overflowing argument, and the values are the same bits (BENCHMARKS.md, session 10).
set_source_files_properties(src/lut.cpp src/evaluator.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
