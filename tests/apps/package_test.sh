#!/usr/bin/env bash
# A host engine can find_package(orrery): install the build to a temporary prefix, build the
# small consumer in tests/package against it and run it.
set -eu
build="$1"; source_dir="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$source_dir/tests/package" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/consumer" -j2 >/dev/null
"$tmp/consumer/consumer" | tee "$tmp/out.txt"
grep -q "tables recomputed: 3" "$tmp/out.txt"
echo "package test passed"
