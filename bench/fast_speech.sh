#!/usr/bin/env bash
# Fast synthetic speech (200-300 words per minute) with exact word times, aligned by the default
# ("auto") and by the acoustic aligner alone (docs/accuracy.md, Fast speech). The takes are made
# here by bench/fast_takes.py from Debian's synthesizers: eSpeak NG at rates 180-340 (word times
# from its library's events, bench/espeak_times.c), festival (kal_diphone, ked_diphone, slt_hts)
# and flite (slt, rms, awb, kal16) at duration stretches 0.6-0.8 (segment times); only takes at
# 200-300 words per minute over their speech are kept (index.tsv in the set lists them all).
#
#   bash bench/fast_speech.sh [path/to/speaku2]     # SETS="espeak synth" KEEP=dir ALIGNERS="auto acoustic"
#
# Needs (Debian): espeak-ng libespeak-ng-dev festival festvox-kallpc16k festvox-kdlpc16k
# festvox-us-slt-hts flite sox (apt-get install ...).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/apps/speaku2}"
read -r -a sets <<< "${SETS:-espeak synth}"
read -r -a aligners <<< "${ALIGNERS:-auto acoustic}"
[ -x "$bin" ] || { echo "fast_speech: no speaku2 at $bin (build first)" >&2; exit 2; }
for tool in espeak-ng festival flite sox cc; do
  command -v "$tool" >/dev/null || { echo "fast_speech: $tool is missing (see the header of $0)" >&2; exit 2; }
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
out="${KEEP:-$tmp}"
cc -O2 -o "$tmp/espeak_times" "$root/bench/espeak_times.c" -lespeak-ng
for set in "${sets[@]}"; do
  dir="$out/fast-$set"
  if [ ! -f "$dir/index.tsv" ]; then
    if [ "$set" = espeak ]; then
      python3 "$root/bench/fast_takes.py" "$dir" --stretch "" --espeak-helper "$tmp/espeak_times" \
        --espeak-rates 180,220,260,300,340 2>/dev/null
    else
      python3 "$root/bench/fast_takes.py" "$dir" --stretch 0.6,0.7,0.8 2>/dev/null
    fi
  fi
  awk -F'\t' -v s="$set" 'NR > 1 && $8 == 1 { n++; sum += $7 } END { printf "fast-%s: %d takes, %.0f words per minute on average\n", s, n, sum / n }' "$dir/index.tsv"
done
echo
first=1
for set in "${sets[@]}"; do
  for a in "${aligners[@]}"; do
    rc=0
    "$bin" eval -q --data "$out/fast-$set" --aligner "$a" > "$tmp/t.md" || rc=$?
    [ "$rc" -eq 0 ] || [ "$rc" -eq 4 ] || { echo "fast_speech: eval failed ($rc)" >&2; exit 1; }
    # `auto` is named by the aligner it resolves to: say which row is which.
    if [ "$first" -eq 1 ]; then head -2 "$tmp/t.md" | sed 's/^| set | aligner |/| set | --aligner |/'; first=0; fi
    tail -n +3 "$tmp/t.md" | awk -F'|' -v a="$a" 'BEGIN { OFS = "|" } { $3 = " " a " "; print }'
  done
done
echo
echo "(commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%Y-%m-%d))"
