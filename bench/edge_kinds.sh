#!/usr/bin/env bash
# Word-boundary errors by kind, per set and aligner: where speech starts and stops (the first
# word's start, the last word's end, starts and ends at a pause inside the line) against
# connected speech. Kinds are judged on the labels (a gap of 30 ms or more between two
# labelled words is a pause); signed errors are aligned - label (negative: early).
#
#   bash bench/edge_kinds.sh BIN DATA            # dev (lj_ mfa_ praatio_) and synth of DATA
#   ALIGNERS="acoustic" bash bench/edge_kinds.sh build/apps/speaku2 ../shared/data
#   EXTRA="/tmp/edge_check" bash bench/edge_kinds.sh BIN DATA   # also these folders, one set each
#                                                # (e.g. bench/edge_check_set.sh's output)
#   SETS="praatio_ synth" bash bench/edge_kinds.sh BIN DATA     # a subset while iterating
#
# lj_ is scored without the files of bench/reference_errors.tsv (their labels are wrong).
# Mind what the labels are: lj_ and mfa_ are Montreal Forced Aligner output (its convention
# at pause edges, not a measurement); synth's times are the synthesizers' own and praatio_'s
# are hand labels: judge pause edges by those (docs/accuracy.md, Where speech starts and stops).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/apps/speaku2}"
data="${2:-$root/../shared/data}"
read -r -a aligners <<< "${ALIGNERS:-acoustic energy}"
read -r -a sets <<< "${SETS:-lj_ mfa_ praatio_ synth}"
read -r -a extra <<< "${EXTRA:-}"

[ -x "$bin" ] || { echo "edge_kinds: no speaku2 at $bin (build first)" >&2; exit 2; }
[ -d "$data/dev" ] && [ -d "$data/synth" ] || { echo "edge_kinds: no dev/ and synth/ in $data" >&2; exit 2; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

excludes=()
while IFS=$'\t' read -r name _; do
  case "$name" in ''|'#'*) continue ;; esac
  [ -f "$data/dev/$name.wav" ] && excludes+=(--exclude "$name")
done < "$root/bench/reference_errors.tsv"

n=0
for a in "${aligners[@]}"; do
  for set in "${sets[@]}" "${extra[@]}"; do
    n=$((n + 1))
    case "$set" in
      synth) args=(--data "$data/synth") ;;
      lj_) args=(--data "$data/dev" --prefix lj_ "${excludes[@]}") ;;
      */*) args=(--data "$set") ;;
      *) args=(--data "$data/dev" --prefix "$set") ;;
    esac
    "$bin" eval -q "${args[@]}" --aligner "$a" --boundary-kinds > "$tmp/$n.md" 2> "$tmp/$n.err" ||
      [ $? -eq 4 ] || { echo "edge_kinds: '$a' on $set failed:" >&2; cat "$tmp/$n.err" >&2; exit 1; }
  done
done

rev="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
git -C "$root" diff --quiet HEAD -- core audio align apps 2>/dev/null || rev="$rev+local-changes"
echo "Word-boundary errors by kind (bench/edge_kinds.sh, commit $rev, $(date -u +%Y-%m-%d); lj_ without bench/reference_errors.tsv)"
echo
# Each run prints the kinds table after the line "By boundary kind", then the table by phone
# class: rows of every run under one header each.
for table in 1 2; do
  for i in $(seq 1 "$n"); do
    sed -n '/^By boundary kind/,$p' "$tmp/$i.md" | sed '1,2d' |
      awk -v want="$table" -v first="$i" '/^$/ { t++; next } t + 1 == want && (first == 1 || !/^\|( set|---)/)'
  done
  if [ "$table" -eq 1 ]; then echo; fi
done
