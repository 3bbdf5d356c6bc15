#!/usr/bin/env bash
# The TextGrid export opens in Debian's Praat: Praat's own reader lists the intervals, and the
# words tier equals the word timings written by the same sync (NAME.words.tsv), the phones tier
# tiles the recording.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need praat "Debian package praat"

sync_clip "$tmp/out" --format textgrid,words
grid="$tmp/out/LJ001-0002.TextGrid"
[ -f "$grid" ] || fail "no $grid written"
praat --run "$root/tests/clients/praat_intervals.praat" "$grid" >"$tmp/praat.txt" 2>"$tmp/praat.err" ||
  fail "Praat could not read $grid: $(cat "$tmp/praat.err")"
cat "$tmp/praat.txt"

# Non-empty word intervals as Praat read them == NAME.words.tsv (to the microsecond).
awk -F'\t' '$1 == "words" && $4 != "" { printf "%.6f\t%.6f\t%s\n", $2, $3, $4 }' "$tmp/praat.txt" >"$tmp/praat_words.tsv"
awk -F'\t' '{ printf "%.6f\t%.6f\t%s\n", $1, $2, $3 }' "$tmp/out/LJ001-0002.words.tsv" >"$tmp/words.tsv"
diff -u "$tmp/words.tsv" "$tmp/praat_words.tsv" || fail "Praat's words tier differs from NAME.words.tsv"
[ "$(wc -l <"$tmp/words.tsv")" -eq 4 ] || fail "expected the 4 words of LJ001-0002"

# Both tiers start at 0, tile without gaps and end together.
awk -F'\t' '
  { if (!($1 in last)) { if ($2 + 0 != 0) bad = bad " " $1 " starts at " $2 }
    else if ($2 + 0 != last[$1] + 0) bad = bad " " $1 " gap at " $2
    last[$1] = $3; n[$1]++ }
  END { if (!("phones" in n)) bad = bad " no phones tier"
        else if (last["phones"] + 0 != last["words"] + 0) bad = bad " tiers end apart"
        if (n["phones"] <= n["words"]) bad = bad " too few phones"
        if (bad != "") { print "bad tiers:" bad; exit 1 } }' "$tmp/praat.txt" || fail "tiers do not tile"
echo "praat: OK"
