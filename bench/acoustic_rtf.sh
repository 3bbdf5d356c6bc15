#!/usr/bin/env bash
# Whole-process real-time factor of `speaku2 align --aligner acoustic` on a one-minute file:
# model loading, word pass and phone pass included. Dev LJ clips are concatenated with sox until
# the file is at least 60 s long (whole clips, so the script still matches), then the CLI is run
# RUNS times; the median CPU time (user + sys, one core: the aligner is single-threaded) and the
# median wall time are divided by the audio length. CPU time is the figure to quote on a shared
# machine; wall time is shown too.
#
# Usage: bench/acoustic_rtf.sh path/to/speaku2 [data dir, default ../shared/data/dev] [runs, default 5]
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

cpu=()
wall=()
for ((i = 0; i < runs; i++)); do
  /usr/bin/time -f "%U %S %e" -o "$work/time.txt" \
    "$bin" align "$work/minute.wav" --script "$work/script.txt" --aligner "$aligner" \
    --words "$work/words.tsv" --phones "$work/phones.tsv" -q
  read -r u s e < "$work/time.txt"
  cpu+=("$(awk -v u="$u" -v s="$s" 'BEGIN{print u + s}')")
  wall+=("$e")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END{print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
mc=$(median "${cpu[@]}")
mw=$(median "${wall[@]}")
echo "cpu s per run: ${cpu[*]}"
echo "wall s per run: ${wall[*]}"
awk -v c="$mc" -v w="$mw" -v a="$audio" 'BEGIN{printf "median cpu %.2f s -> RTF %.4f; median wall %.2f s -> RTF %.4f\n", c, c / a, w, w / a}'
echo "words: $(wc -l < "$work/words.tsv"), phones: $(wc -l < "$work/phones.tsv")"
