#!/usr/bin/env bash
# Batch throughput in audio-hours per hour (audio duration / wall-clock time) for --jobs 1 and
# --jobs 2 on a folder of recordings (default: the dev set), the median of RUNS runs each, and
# the ratio jobs2/jobs1 (target >= 1.8 on a machine with two idle cores).
#
#   bench/batch_throughput.sh [SPEAKU2] [DATA_DIR] [RUNS] [-- extra batch options]
#   bench/batch_throughput.sh build/apps/speaku2 ../shared/data/dev 3 -- --aligner energy
#
# Prints one line per run and a summary; the load average before and after is printed too,
# because on a shared machine the ratio only means something when the other cores are idle.
set -euo pipefail
bin=${1:-build/apps/speaku2}
data=${2:-../shared/data/dev}
runs=${3:-3}
shift $(( $# < 3 ? $# : 3 ))
[[ "${1:-}" == "--" ]] && shift
extra=("$@")

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "speaku2: $bin"
echo "data:    $data ($(find "$data" -maxdepth 1 -iname '*.wav' | wc -l) recordings)"
echo "options: --format words ${extra[*]:-}"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)  cores: $(nproc)"

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

# audio-hours per hour of wall-clock time (the figure asked for) and per hour of CPU time
# (user + sys): when the CPU figure holds for --jobs 2 but the wall figure does not scale, the
# workers are waiting for cores other processes hold, not for each other.
declare -A med medcpu
TIMEFORMAT='%R %U %S'
for jobs in 1 2; do
  rates=()
  cpurates=()
  for r in $(seq 1 "$runs"); do
    out="$tmp/j$jobs-r$r"
    { time "$bin" batch "$data" -o "$out" --jobs "$jobs" --progress none --format words \
        "${extra[@]}" >"$tmp/log" 2>&1 || { rc=$?; [[ $rc -eq 4 ]] || { cat "$tmp/log" >&2; exit $rc; }; }; } \
      2>"$tmp/time"
    read -r wall user sys <"$tmp/time"
    audio=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["totals"]["audio_sec"])' \
            "$out/batch-summary.json")
    rate=$(python3 -c "print(f'{$audio / $wall:.2f}')")
    cpurate=$(python3 -c "print(f'{$audio / ($user + $sys):.2f}')")
    printf 'jobs %d run %d: %.1f s audio in %.2f s wall (%.2f s CPU) = %s audio-hours/hour (%s per CPU-hour)\n' \
      "$jobs" "$r" "$audio" "$wall" "$(python3 -c "print($user + $sys)")" "$rate" "$cpurate"
    rates+=("$rate")
    cpurates+=("$cpurate")
    rm -rf "$out"
  done
  med[$jobs]=$(printf '%s\n' "${rates[@]}" | median)
  medcpu[$jobs]=$(printf '%s\n' "${cpurates[@]}" | median)
  echo "jobs $jobs: median ${med[$jobs]} audio-hours/hour (${medcpu[$jobs]} per CPU-hour) over $runs runs"
done
echo "ratio jobs2/jobs1: $(python3 -c "print(f'{${med[2]} / ${med[1]}:.2f}')") (target >= 1.8)"
echo "CPU efficiency jobs2/jobs1: $(python3 -c "print(f'{${medcpu[2]} / ${medcpu[1]}:.2f}')")"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
