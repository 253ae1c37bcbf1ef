#!/usr/bin/env bash
# The paper's Table 1 trials (Sharpe et al. 2003) on the stand-in scenes of
# ../shared/scenes, each built with `rc5d-cpu build --report` and read back
# with `rc5d-cpu info --json`, then Table 2 for each beside the paper's row.
#
#   scripts/table1.sh [--trials 1,2,3] [--threads T] [BUILD_DIR [OUT_DIR]]
#
#   BUILD_DIR  where rc5d-cpu is (default build/release)
#   OUT_DIR    where the .rc5d files, reports and info JSON go
#              (default build/release/table1)
#   --trials   which trials to run, comma-separated (default 1,2,3)
#   --threads  build threads (default 2, the targets' machine)
#
# Trials (paper Table 1, on our stand-ins):
#   1  oa_dm5.obj            --max-depth 10 --sample-depth 6 --strategy size
#   2  oa_dm5.obj            --max-depth 15 --sample-depth 6 --strategy size
#   3  oa_composite_dev.obj  --max-depth 12 --sample-depth 6 --strategy separation
# each with --error-threshold 0.3 (the paper leaves the threshold to the
# user; at sample depth 6 it builds 2 to 4 times as fast as the default 0.1
# for a little more error: SamplingConfig::error_threshold's measurement).
# Every other parameter is the build's default. Time is the build's own
# wall time (the report's "seconds"); peak memory is the process's peak
# resident set (peak_rss_bytes) beside the sample cache's peak (peak_bytes).
# The paper's figures are from a 2003 graphics card and the real scenes,
# ours from this CPU and stand-ins: the columns compare shapes, not speed.
set -euo pipefail

trials=1,2,3
threads=2
positional=()
while (($# > 0)); do
    case "$1" in
        --trials) trials=${2:?--trials needs a list, e.g. 1,2}; shift 2 ;;
        --trials=*) trials=${1#--trials=}; shift ;;
        --threads) threads=${2:?--threads needs a number}; shift 2 ;;
        --threads=*) threads=${1#--threads=}; shift ;;
        -h|--help) sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) echo "table1.sh: unknown option $1" >&2; exit 2 ;;
        *) positional+=("$1"); shift ;;
    esac
done
if ((${#positional[@]} > 2)); then
    echo "table1.sh: at most two arguments (BUILD_DIR OUT_DIR), got ${#positional[@]}" >&2
    exit 2
fi

root=$(cd "$(dirname "$0")/.." && pwd)
build=${positional[0]:-$root/build/release}
out=${positional[1]:-$build/table1}
scenes=$root/../shared/scenes
tool=$build/rc5d-cpu

if [[ ! -d $scenes ]]; then
    echo "table1.sh: $scenes is missing: the trials need the stand-in scenes (oa_dm5.obj, oa_composite_dev.obj)" >&2
    exit 2
fi
if [[ ! -x $tool ]]; then
    echo "table1.sh: $tool is missing: build first (cmake --build $build)" >&2
    exit 2
fi
if ! command -v python3 >/dev/null; then
    echo "table1.sh: python3 is needed to read the JSON reports" >&2
    exit 2
fi
if [[ ! $threads =~ ^[0-9]+$ ]]; then
    echo "table1.sh: --threads must be a number, not $threads" >&2
    exit 2
fi

# Trial: scene and options (the paper's Table 2 rows are in the table's
# script below).
declare -A scene options
scene[1]=oa_dm5.obj
options[1]="--max-depth 10 --sample-depth 6 --strategy size --error-threshold 0.3"
scene[2]=oa_dm5.obj
options[2]="--max-depth 15 --sample-depth 6 --strategy size --error-threshold 0.3"
scene[3]=oa_composite_dev.obj
options[3]="--max-depth 12 --sample-depth 6 --strategy separation --error-threshold 0.3"

IFS=, read -r -a chosen <<<"$trials"
for t in "${chosen[@]}"; do
    if [[ -z ${scene[$t]+x} ]]; then
        echo "table1.sh: no trial '$t' (trials are 1, 2 and 3)" >&2
        exit 2
    fi
    if [[ ! -f $scenes/${scene[$t]} ]]; then
        echo "table1.sh: trial $t needs $scenes/${scene[$t]}, which is missing" >&2
        exit 2
    fi
done

mkdir -p "$out"
for t in "${chosen[@]}"; do
    echo "trial $t: rc5d-cpu build ${scene[$t]} ${options[$t]} --threads $threads" >&2
    # shellcheck disable=SC2086  # options are words
    "$tool" build "$scenes/${scene[$t]}" -o "$out/trial$t.rc5d" ${options[$t]} \
        --threads "$threads" --report "$out/trial$t.build.json" --quiet
    "$tool" info "$out/trial$t.rc5d" --json >"$out/trial$t.info.json"
done

# Table 2, ours and the paper's, a pair of rows per trial.
python3 - "$out" "$scenes" "${chosen[@]}" <<'EOF'
import json, os, sys
out, scenes, trials = sys.argv[1], sys.argv[2], sys.argv[3:]
scene = {"1": "oa_dm5.obj", "2": "oa_dm5.obj", "3": "oa_composite_dev.obj"}
paper = {
    "1": ("0:25", 5263, 625, 4944, 9.9, 10, 4.7, 6, 29),
    "2": ("1:51", 82192, 318, 2312, 14.5, 15, 5.0, 6, 143),
    "3": ("38:43", 17972, 535, 14267, 11.9, 12, 5, 6, 93),
}
head = ("trial", "time", "cells", "tri/cell avg", "max", "depth avg", "max",
        "sample avg", "max", "file MB", "file/OBJ", "peak RSS MB", "cache MB")
fmt = "{:<9} {:>8} {:>7} {:>12} {:>6} {:>9} {:>4} {:>10} {:>4} {:>8} {:>8} {:>11} {:>8}"
print(fmt.format(*head))
def hms(s):
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"
for t in trials:
    b = json.load(open(os.path.join(out, f"trial{t}.build.json")))
    i = json.load(open(os.path.join(out, f"trial{t}.info.json")))
    obj = os.path.getsize(os.path.join(scenes, scene[t]))
    mb = i["file_bytes"] / 1e6
    rss = b.get("peak_rss_bytes")
    print(fmt.format(
        f"{t} ours", hms(b["seconds"]), i["cells"],
        f'{i["triangles_per_cell"]["avg"]:.0f}', i["triangles_per_cell"]["max"],
        f'{i["cell_depth"]["avg"]:.1f}', i["cell_depth"]["max"],
        f'{i["sample_depth"]["avg"]:.2f}', i["sample_depth"]["max"],
        f"{mb:.2f}", f'{i["file_bytes"] / obj:.2f}',
        "-" if rss is None else f"{rss / 1e6:.0f}", f'{b["peak_bytes"] / 1e6:.0f}'))
    p = paper[t]
    print(fmt.format(f"{t} paper", f"{p[0]}:00", *p[1:], "15", "-", "-") if t == "1" else
          fmt.format(f"{t} paper", f"{p[0]}:00", *p[1:], "-", "-", "-"))
print("time: ours m:ss (h:mm:ss past an hour), the paper's h:mm:ss; "
      "the paper's file/OBJ ratio is stated for trial 1 only.")
EOF
