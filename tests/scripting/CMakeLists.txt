orrery_add_test(NAME test_params_loader
  SOURCES test_params_loader.cpp
  DEPS orrery::scripting LABELS scripting TIMEOUT 60)
