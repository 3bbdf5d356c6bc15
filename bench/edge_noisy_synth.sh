#!/usr/bin/env bash
# A noisy copy of the dev synth set, for tuning how edges next to silence hold in noise
# (core/data/edges/en.tsv, extrapolate_*) without touching the check set of
# bench/edge_check_set.sh: each synth take mixed with pink noise LEVEL dB below its RMS (the
# check set's recipe: speech RMS over noise RMS, both over the whole take), labels copied.
# Repeatable (sox -R). In sample: the synth set is a tuning set.
#
#   bash bench/edge_noisy_synth.sh ../shared/data/synth /tmp/synth20        # 20 dB SNR
#   LEVEL=30 bash bench/edge_noisy_synth.sh ../shared/data/synth /tmp/synth30
#   EXTRA=/tmp/synth20 SETS=synth bash bench/edge_kinds.sh build/apps/speaku2 ../shared/data
set -euo pipefail

src="${1:?usage: edge_noisy_synth.sh SYNTH_DIR OUT}"
out="${2:?usage: edge_noisy_synth.sh SYNTH_DIR OUT}"
level="${LEVEL:-20}"
command -v sox > /dev/null || { echo "edge_noisy_synth: needs sox (apt-get install sox)" >&2; exit 2; }
ls "$src"/*.wav > /dev/null 2>&1 || { echo "edge_noisy_synth: no .wav in $src" >&2; exit 2; }
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
n=0
for f in "$src"/*.wav; do
  b="$(basename "$f" .wav)"
  for ext in txt words.tsv phones.tsv; do [ -f "$src/$b.$ext" ] && cp "$src/$b.$ext" "$out/"; done
  dur=$(soxi -D "$f")
  rms=$(sox "$f" -n stat 2>&1 | awk '/RMS     amplitude/ { print $3 }')
  sox -R -n -r 16000 -c 1 -b 16 "$tmp/pink.wav" synth "$dur" pinknoise vol 0.1
  pinkrms=$(sox "$tmp/pink.wav" -n stat 2>&1 | awk '/RMS     amplitude/ { print $3 }')
  vol=$(awk -v s="$rms" -v r="$pinkrms" -v l="$level" 'BEGIN { printf "%.8f", s / r / 10^(l / 20) }')
  sox -R -V1 -m -v 1 "$f" -v "$vol" "$tmp/pink.wav" -b 16 "$out/$b.wav"
  n=$((n + 1))
done
echo "edge_noisy_synth: $n takes at $level dB SNR in $out"
