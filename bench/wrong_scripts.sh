#!/usr/bin/env bash
# How the aligner treats a recording paired with the wrong script
# (docs/dev/acoustic-aligner-experiments.md, Method in detail, item 7): every lj_ clip of the dev
# set gets the script of the next clip (the last one the first's), then `speaku2 sync --review` runs
# on each pair and on each clip with its own script. Prints one line per run: the outcome (failed /
# ok), the reason, or the share of flagged words (the review's words to check) and whether sync's
# notes say "the script may not be this recording's"; then a summary of both groups.
#
# Usage: bench/wrong_scripts.sh path/to/speaku2 [data dir, default ../shared/data/dev] [aligner, default acoustic]
set -euo pipefail
bin=${1:?usage: wrong_scripts.sh path/to/speaku2 [data dir] [aligner]}
data=${2:-$(dirname "$0")/../../shared/data/dev}
aligner=${3:-acoustic}
[ -x "$bin" ] || { echo "wrong_scripts: no speaku2 at $bin" >&2; exit 2; }
mapfile -t clips < <(ls "$data"/lj_*.wav 2>/dev/null | sort)
[ "${#clips[@]}" -ge 2 ] || { echo "wrong_scripts: fewer than two lj_*.wav in $data" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run() {  # run GROUP AUDIO SCRIPT
  local group=$1 audio=$2 script=$3 name err head
  name=$(basename "$audio" .wav)
  rm -rf "$tmp/out" && mkdir "$tmp/out"
  if "$bin" sync "$audio" --script "$script" -o "$tmp/out" --aligner "$aligner" --review \
      >/dev/null 2>"$tmp/err"; then
    head=$(head -1 "$tmp/out/$name.review.txt")
    # "Review of NAME: W words, M suspected script mismatches, F words to check ..."
    read -r w f < <(sed -E 's/.*: ([0-9]+) words, [0-9]+ suspected script mismatches, ([0-9]+) words to check.*/\1 \2/' <<< "$head")
    noted=0
    grep -q "the script may not be this recording's" "$tmp/err" && noted=1
    awk -v g="$group" -v n="$name" -v s="$(basename "$script" .txt)" -v w="$w" -v f="$f" -v d="$noted" \
      'BEGIN { printf "%s\t%s <- %s\tok\t%d words\tflagged %.2f\tnoted %d\n", g, n, s, w, f / w, d }'
  else
    err=$(sed -E 's/^speaku2: error: //' "$tmp/err" | head -1 | cut -c1-110)
    printf '%s\t%s <- %s\tfailed\t%s\n' "$group" "$name" "$(basename "$script" .txt)" "$err"
  fi
}

{
  for i in "${!clips[@]}"; do
    next=${clips[$(( (i + 1) % ${#clips[@]} ))]}
    run wrong "${clips[$i]}" "${next%.wav}.txt"
  done
  for c in "${clips[@]}"; do run right "$c" "${c%.wav}.txt"; done
} | tee "$tmp/all.tsv"

echo
awk -F'\t' '
  { n[$1]++ }
  $3 == "failed" { failed[$1]++ }
  $3 == "ok" { split($5, a, " "); split($6, b, " ");
               if (a[2] + 0 > maxf[$1]) maxf[$1] = a[2] + 0;
               noted[$1] += b[2] }
  END { for (g in n) printf "%s scripts: %d runs, %d failed, %d ok with the note \"the script may not be this recording'"'"'s\"; ok runs: flagged at most %.2f\n",
                            g, n[g], failed[g], noted[g], maxf[g] }' "$tmp/all.tsv"
