# Precompute time vs error against the exact reference (issue 3). Not a test:
#   build-*/bench/atmosphere/bench_atmosphere_precompute --out DIR
add_executable(bench_atmosphere_precompute bench_atmosphere_precompute.cpp)
target_link_libraries(bench_atmosphere_precompute PRIVATE orrery::atmosphere)
orrery_warnings(bench_atmosphere_precompute)
