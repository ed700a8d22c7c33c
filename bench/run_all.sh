#!/usr/bin/env bash
# Runs every benchmark (make bench). Benchmarks are not tests: they take minutes, and the
# numbers they print go into BENCHMARKS.md beside the command that produced them.
# Usage: bench/run_all.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
build=${1:-build}
out=${2:-bench/results}
mkdir -p "$out"
echo "== atmosphere precompute (error vs time) =="
"$build/bench/atmosphere/bench_atmosphere_precompute" --out "$out/atmosphere"
echo "== every atmosphere method per class of views, and multiple scattering against the Monte Carlo =="
"$build/bench/atmosphere/bench_lut_accuracy" --out "$out/lut" --rows 100
"$build/bench/atmosphere/bench_lut_frame" --repeat 5 | tee "$out/lut_frame.txt"
"$build/bench/atmosphere/bench_lut_frame" --repeat 5 --threads 2 | tee -a "$out/lut_frame.txt"
echo "== the multiple part alone against the Monte Carlo: the second order's shape, and Hillaire's isotropic closure =="
"$build/bench/atmosphere/bench_lut_multiple" --samples 40000 --rows 8 | tee "$out/lut_multiple.txt"
"$build/bench/atmosphere/bench_lut_multiple" --samples 40000 --rows 8 --isotropic | tee "$out/lut_multiple_isotropic.txt"
echo "== the sky view's multiple table: its azimuths against the converged method, and their cost =="
"$build/bench/atmosphere/bench_sky_view_multiple" --out "$out/sky_view_multiple" --repeat 9
echo "== the limb's sky from just outside the atmosphere (the space sky-view table) against the reference =="
bench/atmosphere/limb_rows.py "$build/apps/orrery/orrery" | tee "$out/limb_rows.md"
bench/atmosphere/limb_rows.py --far "$build/apps/orrery/orrery" | tee -a "$out/limb_rows.md"
echo "== terrain LOD =="
"$build/bench/terrain/bench_terrain_lod" earth | tee "$out/terrain_earth.txt"
"$build/bench/terrain/bench_terrain_lod" mars | tee "$out/terrain_mars.txt"
echo "== paper Table 2 (atmosphere on two spheres, tables vs ray marching) =="
"$build/bench/render/bench_table2" --out "$out/render" --frames 3
echo "== paper Table 1 (whole system, with and without the atmosphere) =="
"$build/bench/render/bench_table1" --out "$out/render" --frames 10
echo "== every Figure 4 scene against the exact reference, per pixel (issue 13) =="
"$build/bench/render/bench_figure4_reference" --out "$out/render" --width 120 --height 90
echo "== the aerial-perspective volume's knobs: error against the reference vs update time =="
bench/render/aerial_knobs.sh "$build" "$out/render"
echo "== a moving far viewer: LutSpec::space_redraw_tolerance, its frame time against its error =="
"$build/bench/render/bench_space_redraw" --out "$out/render" --frames 30 | tee "$out/render/space_redraw.md"
echo "== the Figure 4 frame with every method (lut twice, none, tables; ORRERY_OLD=binary for a side-by-side) =="
bench/render/frame_table.sh "$build/apps/orrery/orrery" "${ORRERY_OLD:-$build/apps/orrery/orrery}" | tee "$out/render/frame_table.md"
echo "== drawing into a host framebuffer (issue 17) =="
"$build/bench/render/bench_host_target" --frames 9 | tee "$out/host_target.txt"
echo "results in $out"
