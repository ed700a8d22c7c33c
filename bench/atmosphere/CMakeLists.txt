# Precompute time vs error against the exact reference (issue 3). Not a test:
#   build-*/bench/atmosphere/bench_atmosphere_precompute --out DIR
add_executable(bench_atmosphere_precompute bench_atmosphere_precompute.cpp)
target_link_libraries(bench_atmosphere_precompute PRIVATE orrery::atmosphere)
orrery_warnings(bench_atmosphere_precompute)
# Every method (paper 3D, improved 3D, lut) per class of views, error vs time (issue 12):
#   build-*/bench/atmosphere/bench_lut_accuracy --out DIR [--rows N] [--quick]
add_executable(bench_lut_accuracy bench_lut_accuracy.cpp)
target_link_libraries(bench_lut_accuracy PRIVATE orrery::atmosphere)
orrery_warnings(bench_lut_accuracy)
# The lut method's per-frame and per-change costs (issue 12): bench_lut_frame [--repeat N]
add_executable(bench_lut_frame bench_lut_frame.cpp)
target_link_libraries(bench_lut_frame PRIVATE orrery::atmosphere)
orrery_warnings(bench_lut_frame)
# The multiple part alone against the Monte Carlo (issue 12): bench_lut_multiple [--samples N] [--rows N]
add_executable(bench_lut_multiple bench_lut_multiple.cpp)
target_link_libraries(bench_lut_multiple PRIVATE orrery::atmosphere)
orrery_warnings(bench_lut_multiple)
# The sky view's multiple table: its azimuths against the converged method, and its cost
# (issue 12): bench_sky_view_multiple [--out DIR] [--rows N] [--repeat N]
add_executable(bench_sky_view_multiple bench_sky_view_multiple.cpp)
target_link_libraries(bench_sky_view_multiple PRIVATE orrery::atmosphere)
orrery_warnings(bench_sky_view_multiple)
