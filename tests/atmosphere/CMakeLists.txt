orrery_add_test(NAME test_atmosphere
  SOURCES test_parameters.cpp test_reference.cpp test_tables.cpp test_evaluator.cpp
          test_atmosphere_system.cpp test_async_tables.cpp test_lut.cpp test_monte_carlo.cpp
          test_glsl_cpu.cpp
  DEPS orrery::atmosphere LABELS atmosphere TIMEOUT 120)
# test_glsl_cpu.cpp: the GLSL emulation's own routines (internal to atmosphere/).
target_include_directories(test_atmosphere PRIVATE "${PROJECT_SOURCE_DIR}/atmosphere/src")
# The calibration rows ship in data/ (data/README.md): never ../shared.
target_compile_definitions(test_atmosphere PRIVATE
  ORRERY_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# `orrery eval` end to end (exit codes, nothing written on failure, calibration rows).
if(TARGET orrery)
  orrery_add_test(NAME test_atmosphere_eval_cli
    SOURCES test_eval_cli.cpp
    DEPS orrery::core LABELS atmosphere TIMEOUT 120)
  add_dependencies(test_atmosphere_eval_cli orrery)
  target_compile_definitions(test_atmosphere_eval_cli PRIVATE
    ORRERY_EXE="$<TARGET_FILE:orrery>" ORRERY_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()
