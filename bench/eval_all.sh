#!/usr/bin/env bash
# The accuracy table of docs/accuracy.md in one run: every aligner on every labelled set of
# ../shared/data (dev: lj_, mfa_, praatio_; synth: all voices), scored by `speaku2 eval`.
#
#   bash bench/eval_all.sh                      # build/apps/speaku2, ../shared/data
#   SPEAKU2=/work/build-x/apps/speaku2 DATA=/path/to/data JOBS=2 bash bench/eval_all.sh
#   ALIGNERS="energy acoustic" bash bench/eval_all.sh
#   PER_FILE=1 bash bench/eval_all.sh           # also one table per (set, aligner) with every file
#   EXCLUDE_REFERENCE_ERRORS=1 bash bench/eval_all.sh  # leave out bench/reference_errors.tsv's files
#   CALIBRATE_FOLDS=2 bash bench/eval_all.sh    # also each set calibrated to its own labels,
#                                               # out of sample (eval --calibrate-folds; docs/calibration.md)
#
# Prints one Markdown table, rows grouped by set, one row per aligner. Columns: boundaries are
# word starts and ends of the words matched between script and labels; "missed" counts labelled
# words with no matching script word or on files that failed; viseme agreement is the fraction
# of 10 ms frames (100 fps) whose viseme group (schema 16) equals the one from the label phones;
# RTF = time of reading + aligning / audio time (one core per set; sets run in parallel, JOBS
# at a time, so RTF rises when JOBS exceeds the free cores).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${SPEAKU2:-$root/build/apps/speaku2}"
data="${DATA:-$root/../shared/data}"
jobs="${JOBS:-$(nproc)}"
read -r -a aligners <<< "${ALIGNERS:-naive energy acoustic acoustic-fast}"

[ -x "$bin" ] || { echo "eval_all: no speaku2 at $bin (build first, or set SPEAKU2=)" >&2; exit 2; }
[ -d "$data/dev" ] && [ -d "$data/synth" ] || { echo "eval_all: no dev/ and synth/ in $data (set DATA=)" >&2; exit 2; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# One job per (aligner, set): the slow sets (lj_, synth) then run side by side.
jobs_list=()
for a in "${aligners[@]}"; do
  for set in lj_ mfa_ praatio_ synth; do jobs_list+=("$a $set"); done
done

run_one() {
  local a="$1" set="$2" args
  if [ "$set" = synth ]; then
    args=(--data "$data/synth")
  else
    args=(--data "$data/dev" --prefix "$set")
  fi
  [ -n "${PER_FILE:-}" ] && args+=(--per-file)
  [ -n "${CALIBRATE_FOLDS:-}" ] && args+=(--calibrate-folds "$CALIBRATE_FOLDS")
  if [ -n "${EXCLUDE_REFERENCE_ERRORS:-}" ]; then
    local name
    while IFS=$'\t' read -r name _; do
      case "$name" in ''|'#'*) continue ;; esac
      # Only names of this set (and folder) exist there; --exclude rejects unknown names.
      if [ -f "${args[1]}/$name.wav" ] && { [ "$set" = synth ] || [[ "$name" == "$set"* ]]; }; then
        args+=(--exclude "$name")
      fi
    done < "$root/bench/reference_errors.tsv"
  fi
  "$bin" eval "${args[@]}" --aligner "$a" > "$tmp/$a.$set.md" 2> "$tmp/$a.$set.err" ||
    { echo "eval_all: '$a' on $set failed:" >&2; cat "$tmp/$a.$set.err" >&2; return 1; }
}

start=$(date +%s)
running=0
failed=0
for job in "${jobs_list[@]}"; do
  # shellcheck disable=SC2086
  run_one $job &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
done
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
[ "$failed" -eq 0 ] || exit 1

rev="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
# The binary may be built from a tree with local changes: say so rather than cite a commit.
git -C "$root" diff --quiet HEAD -- core audio align apps 2>/dev/null || rev="$rev+local-changes"
excl=""
[ -n "${EXCLUDE_REFERENCE_ERRORS:-}" ] && excl=", without the files of bench/reference_errors.tsv"
echo "Accuracy of word boundaries against independent labels (bench/eval_all.sh, commit $rev, $(date -u +%Y-%m-%d), $(( $(date +%s) - start )) s wall with JOBS=$jobs$excl)"
echo
first="${aligners[0]}"
sed -n '1,2p' "$tmp/$first.lj_.md"
# Set rows only (the per-file tables follow a blank line).
for set in lj_ mfa_ praatio_ synth; do
  for a in "${aligners[@]}"; do sed -n '3,/^$/p' "$tmp/$a.$set.md" | sed '/^$/d'; done
done
if [ -n "${PER_FILE:-}" ]; then
  for set in lj_ mfa_ praatio_ synth; do
    for a in "${aligners[@]}"; do
      echo
      echo "Per file: $set, $a"
      echo
      sed -n '/^| file |/,$p' "$tmp/$a.$set.md"
    done
  done
fi
