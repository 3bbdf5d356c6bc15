#!/usr/bin/env bash
# How well the flags predict errors (docs/accuracy.md, Flags): for every dev set (lj_, mfa_,
# praatio_) and the synthetic set, `speaku2 eval --flags`: matched words, words more than 50 ms
# off at their start or end, flagged words, precision (flagged words that are off) and recall
# (off words that are flagged), and how many files' notes say "the script may not be this
# recording's" (with their correct scripts: each one is a false alarm). FAST=dir adds the sets
# bench/fast_speech.sh made there (KEEP=dir). The files of bench/reference_errors.tsv (wrong
# reference labels) are left out. Then the flag's weights fitted again by bench/fit_flags.py
# on the same evidence (eval --flag-evidence), 2-fold by file: the figures out of sample.
# EVIDENCE=dir keeps the evidence tables there, for `python3 bench/fit_flags.py dir/*.tsv
# --write core/data/flags/timing.tsv`.
#
#   bash bench/flag_accuracy.sh [path/to/speaku2] [data dir, default ../shared/data] [aligner, default auto]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/apps/speaku2}"
data="${2:-$root/../shared/data}"
aligner="${3:-auto}"
[ -x "$bin" ] || { echo "flag_accuracy: no speaku2 at $bin (build first)" >&2; exit 2; }
[ -d "$data/dev" ] && [ -d "$data/synth" ] || { echo "flag_accuracy: no dev/ and synth/ in $data" >&2; exit 2; }
refs=()
while IFS=$'\t' read -r name _; do
  [[ -z "$name" || "$name" == \#* ]] || refs+=("$name")
done < "$root/bench/reference_errors.tsv"
runs=("--data $data/dev --prefix lj_" "--data $data/dev --prefix mfa_" "--data $data/dev --prefix praatio_" "--data $data/synth")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ -n "${FAST:-}" ]; then
  for d in "$FAST"/fast-*; do [ -d "$d" ] && runs+=("--data $d"); done
fi
first=1
n=0
for r in "${runs[@]}"; do
  rc=0
  n=$((n + 1))
  read -r _ dir _ prefix <<< "$r"
  excl=()  # the reference errors this run scores
  for name in "${refs[@]}"; do
    [[ -f "$dir/$name.wav" && "$name" == "${prefix:-}"* ]] && excl+=(--exclude "$name")
  done
  # shellcheck disable=SC2086
  table=$("$bin" eval -q --flags $r --aligner "$aligner" "${excl[@]}" --flag-evidence "$tmp/evidence$n.tsv" |
          sed -n '/^Flags against errors:/,$p' | tail -n +3) || rc=$?
  [ "$rc" -eq 0 ] || [ "$rc" -eq 4 ] || { echo "flag_accuracy: eval $r failed ($rc)" >&2; exit 1; }
  if [ "$first" -eq 1 ]; then head -2 <<< "$table"; first=0; fi
  tail -n +3 <<< "$table"
done
echo
echo "(commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown), aligner $aligner)"
echo
python3 "$root/bench/fit_flags.py" "$tmp"/evidence*.tsv | sed '/^In sample/,$d'
if [ -n "${EVIDENCE:-}" ]; then mkdir -p "$EVIDENCE" && cp "$tmp"/evidence*.tsv "$EVIDENCE"/; fi
