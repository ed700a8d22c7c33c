add_executable(bench_table2 bench_table2.cpp)
target_link_libraries(bench_table2 PRIVATE orrery::render orrery::core)
orrery_warnings(bench_table2)
