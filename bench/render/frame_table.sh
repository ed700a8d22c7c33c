#!/usr/bin/env bash
# The Figure 4 frame for every scene, a build against an older one, interleaved per scene so
# that the machine's drift falls on both alike: the old binary's lut frame, the new one's,
# the new one's `none` and `tables` frames, then the new one's and the old one's lut frame
# again (orrery render --frames 7: frame_ms, median of 7; 800 x 600). Prints a Markdown
# table. Benchmarks are not tests: run it by hand or from `make bench`.
#   bench/render/frame_table.sh NEW_ORRERY [OLD_ORRERY]
# Without OLD_ORRERY the old columns repeat the new binary.
set -euo pipefail
new=${1:?usage: frame_table.sh NEW_ORRERY [OLD_ORRERY]}
old=${2:-$new}
for b in "$new" "$old"; do
  [ -x "$b" ] || { echo "frame_table: $b is not an executable orrery binary" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
frame() {  # binary scene method -> frame_ms
  "$1" render --out "$tmp" --scene "$2" --frames 7 --method "$3" 2>&1 | awk -v s="$2" '$1 == s {print $7}'
}
echo "| scene | lut, old | lut, new | none | tables |"
echo "|---|---|---|---|---|"
for s in earth_space south_america_sunrise alps_sunrise alps_morning alps_midday mars_space valles_marineris; do
  a1=$(frame "$old" "$s" lut)
  b1=$(frame "$new" "$s" lut)
  n=$(frame "$new" "$s" none)
  t=$(frame "$new" "$s" tables)
  b2=$(frame "$new" "$s" lut)
  a2=$(frame "$old" "$s" lut)
  echo "| $s | $a1, $a2 | $b1, $b2 | $n | $t |"
done
