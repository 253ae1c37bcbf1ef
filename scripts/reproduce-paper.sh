#!/usr/bin/env bash
# Reproduces the paper's section 4 (Tables 1-4) on the stand-in scenes of
# ../shared/scenes: for each trial configuration it builds the .rc5d file
# (rc5d-cpu build --report), prints its Table 2 (rc5d-cpu info), measures
# the error and the ray shooting (rc5d-cpu eval: primary rays, Tables 3
# and 4; diffuse and random rays as well), times 5D against the BVH and
# Embree on the same rays (bench/shoot_bench), and writes docs/results.md
# with our figures beside the paper's and the difference picture of each
# trial's worst view.
#
#   scripts/reproduce-paper.sh [--build DIR] [--work DIR] [--trials 1,2,3]
#                              [--bench-trials 1,2,3] [--size WxH] [--reuse]
#                              [--results FILE]
#
# Trials (the paper's Table 1; stand-ins for its scenes):
#   1  oa_dm5 (40k triangles, interior)   cell depth 10, sample depth 6, size (A)
#   2  oa_dm5                             cell depth 15, sample depth 6, size (A)
#   3  oa_composite_dev (298k)            cell depth 12, sample depth 6, separation (B)
# each with error threshold 0.3: the paper leaves it to the user, and at
# sample depth 6 it builds 2 to 4 times as fast as the default 0.1 for a
# little more error (SamplingConfig::error_threshold's measurement).
# --reuse keeps a trial's .rc5d and build report from an earlier run in the
# work folder instead of building again. Builds use --threads 2.
# --bench-trials: the trials whose shoot_bench step runs (all by default;
# trial 3's loads two 2.7 GB trees per case, about 15 minutes in all, and
# eval already gives its rates).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
invocation="scripts/reproduce-paper.sh${*:+ $*}"
build="$root/build/release"
work="$root/out/paper"
results="$root/docs/results.md"
trials="1,2,3"
bench_trials=""
size="256x256"
reuse=0
while [ $# -gt 0 ]; do
    case "$1" in
        --build) build=$(cd "$2" && pwd); shift 2 ;;
        --work) work="$2"; shift 2 ;;
        --trials) trials="$2"; shift 2 ;;
        --bench-trials) bench_trials="$2"; shift 2 ;;
        --size) size="$2"; shift 2 ;;
        --results) results="$2"; shift 2 ;;
        --reuse) reuse=1; shift ;;
        -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
        *) echo "reproduce-paper.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done
scenes="${RC5D_SCENES_DIR:-$root/../shared/scenes}"
exe="$build/rc5d-cpu"
bench="$build/bench/shoot_bench"
if [ ! -x "$exe" ]; then
    echo "reproduce-paper.sh: $exe not found: build first (cmake --preset release && cmake --build --preset release)" >&2
    exit 2
fi
if [ ! -d "$scenes" ]; then
    echo "reproduce-paper.sh: the shared scenes are not in $scenes (set RC5D_SCENES_DIR)" >&2
    exit 2
fi
mkdir -p "$work" "$(dirname "$results")/results"
pictures="$(dirname "$results")/results"

# trial -> scene, depth, strategy; the paper's Tables 2-4 rows.
scene_of() { case "$1" in 1|2) echo oa_dm5 ;; 3) echo oa_composite_dev ;; esac; }
depth_of() { case "$1" in 1) echo 10 ;; 2) echo 15 ;; 3) echo 12 ;; esac; }
strategy_of() { case "$1" in 1|2) echo size ;; 3) echo separation ;; esac; }
threshold=0.3
paper_table2() {
    case "$1" in
        1) echo "| paper (roomsbig, 45k) | 0:25 | 5263 | 625 | 4944 | 9.9 | 10 | 4.7 | 6 | 29 MB (15x) | |" ;;
        2) echo "| paper (roomsbig, 45k) | 1:51 | 82192 | 318 | 2312 | 14.5 | 15 | 5.0 | 6 | 143 MB | |" ;;
        3) echo "| paper (hilltop, 485k) | 38:43 | 17972 | 535 | 14267 | 11.9 | 12 | 5 | 6 | 93 MB (2.5x) | |" ;;
    esac
}
paper_table3() {
    case "$1" in
        1) echo "| paper | 0.00% | 1.79% | 0.03% | 0.17% |" ;;
        2) echo "| paper | 0.00% | 9.58% | 0.22% | 0.98% |" ;;
        3) echo "| paper | 0.00% | 82.19% | 3.65% | 10.78% |" ;;
    esac
}
paper_table4() {
    case "$1" in
        1) echo "| paper | 594.94 | 75.51 | 40.46 | 1112.21 |" ;;
        2) echo "| paper | 126.20 | 356.57 | 40.46 | 1112.21 |" ;;
        3) echo "| paper | 290.34 | 1670.45 | 61.96 | 7827.63 |" ;;
    esac
}

# The value of a top-level or nested key of a pretty-printed JSON report
# (rc5d-cpu writes one key a line): json_value FILE KEY [PARENT].
json_value() {
    awk -v key="\"$2\":" -v parent="${3:-}" '
        parent != "" && index($0, "\"" parent "\":") { inside = 1; next }
        (parent == "" || inside) && index($0, key) {
            v = $0; sub(/^[^:]*: */, "", v); sub(/,$/, "", v); gsub(/"/, "", v); print v; exit
        }' "$1"
}
hms() { awk -v s="$1" 'BEGIN { printf "%d:%02d:%02d", s / 3600, (s % 3600) / 60, s % 60 }'; }
pct() { awk -v x="$1" 'BEGIN { printf "%.3f%%", 100 * x }'; }
num() { awk -v x="$1" -v f="$2" 'BEGIN { printf f, x }'; }

body=$(mktemp)
trap 'rm -f "$body"' EXIT
IFS=',' read -r -a chosen <<<"$trials"
for trial in "${chosen[@]}"; do
    scene=$(scene_of "$trial")
    if [ -z "$scene" ]; then echo "reproduce-paper.sh: no trial $trial (1, 2 or 3)" >&2; exit 2; fi
    obj="$scenes/$scene.obj"
    views="$scenes/$scene.views"
    vis="$work/trial$trial.rc5d"
    report="$work/trial$trial.build.json"
    depth=$(depth_of "$trial")
    strategy=$(strategy_of "$trial")
    if [ "$reuse" -eq 0 ] || [ ! -f "$vis" ] || [ ! -f "$report" ]; then
        echo "== trial $trial: build $scene, --max-depth $depth --sample-depth 6 --strategy $strategy --error-threshold $threshold" >&2
        "$exe" build "$obj" -o "$vis" --max-depth "$depth" --sample-depth 6 --strategy "$strategy" \
            --error-threshold "$threshold" --threads 2 --report "$report"
    fi
    echo "== trial $trial: info and eval" >&2
    "$exe" info "$vis"
    for rays in primary diffuse random; do
        diff_args=()
        if [ "$rays" = primary ]; then diff_args=(--diff-dir "$work/trial$trial-diff"); fi
        "$exe" eval "$obj" "$vis" --views "$views" --size "$size" --rays "$rays" \
            --report "$work/trial$trial.eval-$rays.json" "${diff_args[@]}" --threads 2
    done
    bench_table=""
    if [ -x "$bench" ] && [[ ",${bench_trials:-$trials}," == *",$trial,"* ]]; then
        echo "== trial $trial: shoot_bench (5D, BVH and Embree on the same rays, one thread)" >&2
        bench_table=$(RC5D_SHOOT_BENCH_ROOMS=0 RC5D_SHOOT_BENCH_FILES="$scene=$vis" "$bench" \
            --benchmark_filter="^(bvh|5d|5d-cursor|embree)/(primary|image)/" 2>/dev/null |
            awk '/ratio of each/ { on = 1 } on' || true)
    fi

    obj_bytes=$(stat -c %s "$obj")
    file_bytes=$(json_value "$report" file_bytes)
    primary="$work/trial$trial.eval-primary.json"
    worst=$(json_value "$primary" worst_group)
    cp "$work/trial$trial-diff/view-$worst.png" "$pictures/trial$trial-worst-view.png"
    {
        echo "## Trial $trial: $scene, cell depth $depth, sample depth 6, strategy $strategy"
        echo
        echo "Table 2, preprocessing (\`rc5d-cpu build --threads 2\`; file size against the OBJ's $(num "$obj_bytes" "%d") bytes):"
        echo
        echo "| | Time h:mm:ss | Cells | Tri/Cell ave. | max. | Cell depth ave. | max. | Sample depth ave. | max. | File | Peak memory |"
        echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        echo "| ours ($(json_value "$report" triangles) triangles) | $(hms "$(json_value "$report" seconds)") | $(json_value "$report" cells) | $(num "$(json_value "$report" avg triangles_per_cell)" "%.0f") | $(json_value "$report" max triangles_per_cell) | $(num "$(json_value "$report" avg cell_depth)" "%.1f") | $(json_value "$report" max cell_depth) | $(num "$(json_value "$report" avg sample_depth)" "%.1f") | $(json_value "$report" max sample_depth) | $(awk -v x="$file_bytes" 'BEGIN{printf "%.2f", x / 1e6}') MB ($(awk -v a="$file_bytes" -v b="$obj_bytes" 'BEGIN{printf "%.1fx", a / b}')) | $(awk -v p="$(json_value "$report" peak_rss_bytes)" -v c="$(json_value "$report" peak_bytes)" 'BEGIN { if (p != "") printf "%.0f MB", p / 1e6; else printf "%.0f MB (cache)", c / 1e6 }') |"
        paper_table2 "$trial"
        echo
        echo "Table 3, error of 5D ray shooting over the $(json_value "$primary" views) views (primary rays, $size each):"
        echo
        echo "| | Min. | Max. | Ave. | St. Dev. |"
        echo "|---|---:|---:|---:|---:|"
        for rays in primary diffuse random; do
            e="$work/trial$trial.eval-$rays.json"
            echo "| ours, $rays | $(pct "$(json_value "$e" min error)") | $(pct "$(json_value "$e" max error)") | $(pct "$(json_value "$e" avg error)") | $(pct "$(json_value "$e" std error)") |"
        done
        paper_table3 "$trial"
        echo
        echo "Table 4, ray shooting acceleration (primary rays; speed-up against naive's $(num "$(json_value "$primary" naive tests_per_ray)" "%.0f") tests per ray):"
        echo
        echo "| | 5D Int/Ray | 5D x Speedup | BVH Int/Ray | BVH x Speedup |"
        echo "|---|---:|---:|---:|---:|"
        echo "| ours | $(num "$(json_value "$primary" 5d tests_per_ray)" "%.2f") | $(num "$(json_value "$primary" 5d speedup_vs_naive)" "%.0f") | $(num "$(json_value "$primary" bvh tests_per_ray)" "%.2f") | $(num "$(json_value "$primary" bvh speedup_vs_naive)" "%.0f") |"
        paper_table4 "$trial"
        echo
        echo "Rays per second on the same primary rays, pixel by pixel (\`rc5d-cpu eval\`, fastest of 3 passes; 5D through a cursor, which lets a ray in the last ray's cell skip the walk):"
        echo
        echo "| | BVH, 1 thread | 5D, 1 thread | 5D / BVH | Embree, 1 thread | 5D / Embree | BVH, all threads | 5D, all threads |"
        echo "|---|---:|---:|---:|---:|---:|---:|---:|"
        b1=$(json_value "$primary" bvh rays_per_second)
        f1=$(json_value "$primary" 5d rays_per_second)
        e1=$(json_value "$primary" embree rays_per_second)
        mr() { awk -v x="$1" 'BEGIN { if (x == "null" || x == "") printf "-"; else printf "%.2f", x / 1e6 }'; }
        ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b == "null" || b == "" || b == 0) printf "-"; else printf "%.2f", a / b }'; }
        echo "| Mrays/s | $(mr "$b1") | $(mr "$f1") | $(ratio "$f1" "$b1") | $(mr "$e1") | $(ratio "$f1" "$e1") | $(mr "$(json_value "$primary" bvh rays_per_second_all_threads)") | $(mr "$(json_value "$primary" 5d rays_per_second_all_threads)") |"
        if [ -n "$bench_table" ]; then
            echo
            echo "\`bench/shoot_bench\`, one thread (Mrays/s): \`primary\` is 200,000 pixels of the views drawn at random, \`image\` every pixel of each view in order at 256 x 256 (as eval shoots them); \`5d-cursor\` shoots through a \`VisibilityTree::Cursor\`, as eval's 5D timing does, \`5d\` walks the tree for every ray:"
            echo
            echo '```'
            echo "$bench_table"
            echo '```'
        fi
        echo
        echo "The worst view (view $worst): the reference on the left, 5D on the right, wrong pixels in magenta."
        echo
        echo "![trial $trial, worst view](results/trial$trial-worst-view.png)"
        echo
    } >>"$body"
done

{
    echo "# Results: the paper's section 4 on this machine"
    echo
    echo "Made by \`$invocation\` on $(date -u +%Y-%m-%d), commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)."
    echo "Machine: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GB", $2 / 1e6}' /proc/meminfo) memory; builds with \`--threads 2\`."
    echo "The paper's machine: a dual Pentium 4 1.7 GHz with a GeForce 4 Ti 4600; its scenes (roomsbig, hilltop) are not available, so oa_dm5 and oa_composite_dev of \`../shared/scenes\` stand in for them."
    echo
    echo "Table 1, the trials' input parameters (the paper's scene and size in brackets):"
    echo
    echo "| Trial | Scene | Size | Cell depth | Sample depth | Strategy | Error threshold | In this run |"
    echo "|---|---|---:|---:|---:|---|---:|---|"
    for t in 1 2 3; do
        sc=$(scene_of "$t")
        tris=$(grep -c '^f ' "$scenes/$sc.obj" || true)
        case "$t" in 1|2) paper="roomsbig, 45k" ;; 3) paper="hilltop, 485k" ;; esac
        ran=no
        for c in "${chosen[@]}"; do [ "$c" = "$t" ] && ran=yes; done
        echo "| $t | $sc ($paper) | $tris faces | $(depth_of "$t") | 6 | $(strategy_of "$t") ($( [ "$(strategy_of "$t")" = size ] && echo A || echo B)) | $threshold | $ran |"
    done
    echo
    cat "$body"
} >"$results"
echo "wrote $results" >&2
