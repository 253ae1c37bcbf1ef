#!/usr/bin/env bash
# Instructions inside SoftRenderer's SIMD path (render_simd: front end and
# drawing, AVX2 under valgrind) for the bench's rooms and bunny point-sample
# views at 32^2, 8 fixed iterations a case: repeatable on a noisy machine.
#   scripts/callgrind/raster_point_views.sh [build/release]
set -euo pipefail
build=${1:-build/release}
shim=$(mktemp -d)/libno_rdtscp.so
g++ -shared -fPIC -O1 -o "$shim" "$(dirname "$0")/no_rdtscp.cpp"
for scene in rooms bunny; do
    for subset in 1000 10000 all; do
        log=$(mktemp)
        RC5D_BENCH_ITERATIONS=8 LD_PRELOAD="$shim" valgrind --tool=callgrind \
            --toggle-collect='*render_simd*' --callgrind-out-file=/dev/null \
            "$build/bench/raster_bench" --benchmark_filter="soft/$scene/point/$subset/32/" \
            >"$log" 2>&1
        echo "$scene/point/$subset/32 $(grep -o 'Collected : [0-9]*' "$log" | awk '{print $3}')"
        rm -f "$log"
    done
done
