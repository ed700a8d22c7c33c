#!/usr/bin/env bash
# The benchmarks' command lines as a user meets them: `--help` prints the usage and exits 0
# (without running anything), and a bad argument is a message naming it, exit 2, never an
# uncaught exception or a run with a value read as 0.
#   bench_cli.sh BENCH_BINARY...
set -u
fail=0
check() {  # want_rc pattern binary args...
  local want=$1 pattern=$2
  shift 2
  local out rc
  out=$(timeout 60 "$@" 2>&1)
  rc=$?
  if [ "$rc" != "$want" ] || ! grep -q -- "$pattern" <<<"$out" || grep -q "terminate called" <<<"$out"; then
    echo "FAIL: $* -> rc $rc (want $want, output matching '$pattern'):"
    head -5 <<<"$out"
    fail=1
  else
    echo "ok: $(basename "$1") ${*:2} -> $rc"
  fi
}
for b in "$@"; do
  [ -x "$b" ] || { echo "FAIL: $b is not built"; fail=1; continue; }
  check 0 "usage:" "$b" --help
  check 0 "usage:" "$b" -h
  case $(basename "$b") in
    bench_terrain_lod)
      check 2 "planet 'venus' is not earth or mars" "$b" venus
      check 2 "frames_per_segment = 'abc'" "$b" earth abc
      check 2 "pixel_error = 'nan'" "$b" earth 300 nan ;;
    bench_lut_frame)
      check 2 "bad option --repeat (no value)" "$b" --repeat
      check 2 "bad option --threads -1" "$b" --threads -1 ;;
    bench_table1|bench_table2|bench_host_target|bench_figure4_reference)
      check 2 "--frames = '0' is not an integer" "$b" --frames 0 ;;
    bench_height_samples)
      check 2 "bad arguments" "$b" 12abc ;;
    bench_sky_view_multiple)
      check 2 "bad option --rows 0" "$b" --rows 0 ;;
  esac
done
exit $fail
