# Benchmarks are not tests: they are built here and run by hand or by `make bench`,
# and their results are recorded in BENCHMARKS.md with the command that produced them.
foreach(dir atmosphere terrain render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The benchmarks' command lines (--help, bad arguments) are tested; their timings are not.
if(ORRERY_BUILD_TESTS)
  add_test(NAME bench.cli COMMAND bash ${PROJECT_SOURCE_DIR}/tests/apps/bench_cli.sh
           $<TARGET_FILE:bench_terrain_lod> $<TARGET_FILE:bench_height_samples> $<TARGET_FILE:terrain_preview>
           $<TARGET_FILE:bench_lut_frame> $<TARGET_FILE:bench_lut_accuracy> $<TARGET_FILE:bench_lut_multiple>
           $<TARGET_FILE:bench_sky_view_multiple> $<TARGET_FILE:bench_atmosphere_precompute>
           $<TARGET_FILE:bench_table1> $<TARGET_FILE:bench_table2> $<TARGET_FILE:bench_host_target>
           $<TARGET_FILE:bench_figure4_reference>)
  set_tests_properties(bench.cli PROPERTIES LABELS cli TIMEOUT 300)
endif()
