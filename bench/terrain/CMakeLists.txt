add_executable(bench_terrain_lod bench_terrain_lod.cpp)
target_link_libraries(bench_terrain_lod PRIVATE orrery::terrain orrery::core)
orrery_warnings(bench_terrain_lod)
