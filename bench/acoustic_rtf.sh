#!/usr/bin/env bash
# Whole-process real-time factor of `speaku2 align --aligner acoustic` on a one-minute file:
# model loading, word pass and phone pass included. Dev LJ clips are concatenated with sox until
# the file is at least 60 s long (whole clips, so the script still matches), then the CLI is run
# RUNS times; the median CPU time (user + sys, one core: the aligner is single-threaded) and the
# median wall time are divided by the audio length. CPU time is the figure to quote on a shared
# machine; wall time is shown too.
#
# Usage: bench/acoustic_rtf.sh path/to/speaku2 [data dir, default ../shared/data/dev] [runs, default 5]
#   BASELINE=path/to/other/speaku2 ...: also runs that binary, alternating with the first on
#   every run (a shared machine's load then falls on both alike), and prints its medians and
#   the ratio of the CPU medians (first / baseline).
set -euo pipefail
bin=${1:?usage: acoustic_rtf.sh path/to/speaku2 [data dir] [runs]}
data=${2:-$(dirname "$0")/../../shared/data/dev}
runs=${3:-5}
aligner=${ALIGNER:-acoustic}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

wavs=()
: > "$work/script.txt"
total=0
for wav in "$data"/lj_LJ001-*.wav; do
  wavs+=("$wav")
  cat "${wav%.wav}.txt" >> "$work/script.txt"
  echo >> "$work/script.txt"
  total=$(sox --i -D "$wav" | awk -v t="$total" '{print t + $1}')
  if awk -v t="$total" 'BEGIN{exit !(t >= 60)}'; then break; fi
done
sox "${wavs[@]}" "$work/minute.wav"
audio=$(sox --i -D "$work/minute.wav")
echo "audio: ${#wavs[@]} clips, ${audio} s; aligner ${aligner}; runs ${runs}"

baseline=${BASELINE:-}
cpu=()
wall=()
bcpu=()
bwall=()
one_run() {  # binary -> "cpu wall"
  /usr/bin/time -f "%U %S %e" -o "$work/time.txt" \
    "$1" align "$work/minute.wav" --script "$work/script.txt" --aligner "$aligner" \
    --words "$work/words.tsv" --phones "$work/phones.tsv" -q
  read -r u s e < "$work/time.txt"
  echo "$(awk -v u="$u" -v s="$s" 'BEGIN{print u + s}') $e"
}
for ((i = 0; i < runs; i++)); do
  read -r c w <<< "$(one_run "$bin")"
  cpu+=("$c")
  wall+=("$w")
  if [ -n "$baseline" ]; then
    read -r c w <<< "$(one_run "$baseline")"
    bcpu+=("$c")
    bwall+=("$w")
  fi
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END{print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
report() {  # label, then the cpu and wall arrays as "c1 c2 ..." "w1 w2 ..."
  local mc mw
  mc=$(median $2)
  mw=$(median $3)
  echo "$1 cpu s per run: $2"
  echo "$1 wall s per run: $3"
  awk -v l="$1" -v c="$mc" -v w="$mw" -v a="$audio" 'BEGIN{printf "%s median cpu %.2f s -> RTF %.4f; median wall %.2f s -> RTF %.4f\n", l, c, c / a, w, w / a}'
}
report "$bin" "${cpu[*]}" "${wall[*]}"
echo "words: $(wc -l < "$work/words.tsv"), phones: $(wc -l < "$work/phones.tsv") (last run)"
if [ -n "$baseline" ]; then
  report "$baseline" "${bcpu[*]}" "${bwall[*]}"
  awk -v a="$(median "${cpu[@]}")" -v b="$(median "${bcpu[@]}")" 'BEGIN{printf "ratio of cpu medians (first / baseline): %.2f\n", a / b}'
fi
