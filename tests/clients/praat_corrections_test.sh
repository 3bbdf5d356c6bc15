#!/usr/bin/env bash
# Manual correction through Praat itself: sync exports a TextGrid, Praat moves the boundary
# after "being" 40 ms earlier and saves the file with its own writer, and
# `sync --corrections` gives back exactly that boundary with the neighbours following
# (docs/corrections.md).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need praat "Debian package praat"

sync_clip "$tmp/out" --format textgrid,words,phones
grid="$tmp/out/LJ001-0002.TextGrid"
# The words tier is tier 1; Praat finds the interval labelled "being" and its end.
praat --run "$root/tests/clients/praat_find_interval.praat" "$grid" 1 being >"$tmp/found.txt" \
  2>"$tmp/praat.err" || fail "Praat could not read $grid: $(cat "$tmp/praat.err")"
read -r index end <"$tmp/found.txt"
[ -n "${index:-}" ] || fail "no 'being' interval in $grid"
new=$(awk -v e="$end" 'BEGIN { printf "%.6f", e - 0.04 }')
praat --run "$root/tests/clients/praat_move_boundary.praat" "$grid" "$tmp/fixed.TextGrid" 1 "$index" "$new" \
  2>"$tmp/praat.err" || fail "Praat could not move the boundary: $(cat "$tmp/praat.err")"

sync_clip "$tmp/out" --format textgrid,words,phones --corrections "$tmp/fixed.TextGrid"
cat "$tmp/out/LJ001-0002.review.txt"
echo "boundary moved to $new s; words now:"; cat "$tmp/out/LJ001-0002.words.tsv"

# "being" ends exactly where Praat put the boundary; the chart stays in order without overlaps.
awk -F'\t' -v want="$new" '
  $3 == "being" { found = 1; if (sprintf("%.6f", $2) != want) { print "being ends at " $2 ", expected " want; bad = 1 } }
  NR > 1 && $1 + 1e-9 < prevEnd { print "overlap at " $3; bad = 1 }
  { prevEnd = $2; words = words " " $3 }
  END { if (!found) { print "no being"; bad = 1 }
        if (words != " in being comparatively modern") { print "words:" words; bad = 1 }
        exit bad }' "$tmp/out/LJ001-0002.words.tsv" || fail "corrected chart is wrong: $(cat "$tmp/out/LJ001-0002.words.tsv")"
grep -q "corrected" "$tmp/out/LJ001-0002.review.txt" || fail "the review does not report the correction"
echo "praat corrections: OK"
