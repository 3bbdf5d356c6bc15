#!/usr/bin/env bash
# What a correction changes besides what the user touched (docs/corrections.md, "What a
# correction keeps"). For each dev take: sync, then one correction as an animator makes it (the
# end of the middle word moved 80 ms later in a copy of NAME.words.tsv, into the next word),
# then sync --corrections, and compare the two outputs:
#   kept_phones_moved  words the review reports as kept whose phones moved (any phone time by
#                      more than 0.5 ms, or another phone count)
#   kept_pron_changed  kept words whose phone labels changed (another pronunciation variant)
#   new_gaps           words that touched before, whose boundary the file did not move, that no
#                      longer touch (more than 0.5 ms apart)
# Prints one line per take and the totals; run it with two binaries to compare them.
#
# Usage: bench/corrections_kept.sh path/to/speaku2 [data dir, default ../shared/data/dev] [takes...]
#   default takes: lj_LJ001-0001 .. lj_LJ001-0010, praatio_bobby, praatio_damon, praatio_mary,
#   mfa_michael. ALIGNER=energy to use the energy aligner (default: sync's default).
set -euo pipefail
bin=${1:?usage: corrections_kept.sh path/to/speaku2 [data dir] [takes...]}
data=${2:-$(dirname "$0")/../../shared/data/dev}
shift $(( $# >= 2 ? 2 : 1 ))
takes=("$@")
if [ ${#takes[@]} -eq 0 ]; then
  takes=(lj_LJ001-0001 lj_LJ001-0002 lj_LJ001-0003 lj_LJ001-0004 lj_LJ001-0005 lj_LJ001-0006
         lj_LJ001-0007 lj_LJ001-0008 lj_LJ001-0009 lj_LJ001-0010 praatio_bobby praatio_damon
         praatio_mary mfa_michael)
fi
aligner=${ALIGNER:-auto}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for take in "${takes[@]}"; do
  out="$work/$take"
  mkdir -p "$out"
  common=("$data/$take.wav" --script "$data/$take.txt" -o "$out" --name take --aligner "$aligner"
          --format words,phones -q)
  "$bin" sync "${common[@]}" > /dev/null
  cp "$out/take.words.tsv" "$out/before.words.tsv"
  cp "$out/take.phones.tsv" "$out/before.phones.tsv"
  n=$(wc -l < "$out/take.words.tsv")
  k=$(( n / 2 + 1 ))  # the middle word's line
  awk -F'\t' -v k="$k" 'BEGIN{OFS="\t"} NR==k{$2=sprintf("%.6f", $2 + 0.08)} {print}' \
    "$out/take.words.tsv" > "$out/fix.tsv"
  "$bin" sync "${common[@]}" --corrections "$out/fix.tsv" > /dev/null 2> "$out/stderr.txt"
  python3 - "$out" "$take" "$k" <<'EOF'
import csv, sys
out, take, k = sys.argv[1], sys.argv[2], int(sys.argv[3]) - 1
tol = 0.0005
def rows(path):
    with open(path) as f:
        return [r for r in csv.reader(f, delimiter='\t') if r]
def words(path):
    return [(float(r[0]), float(r[1]), r[2]) for r in rows(path)]
def phones_by_word(wpath, ppath):
    ws = words(wpath)
    by = [[] for _ in ws]
    for r in rows(ppath):
        s, e, ph = float(r[0]), float(r[1]), r[2]
        if ph in ('sil', 'sp', ''):
            continue
        mid = (s + e) / 2
        for i, w in enumerate(ws):
            if w[0] - 1e-9 <= mid <= w[1] + 1e-9:
                by[i].append((s, e, ph))
                break
    return ws, by
bw, bp = phones_by_word(f'{out}/before.words.tsv', f'{out}/before.phones.tsv')
aw, ap = phones_by_word(f'{out}/take.words.tsv', f'{out}/take.phones.tsv')
fw = words(f'{out}/fix.tsv')
edit = {}
for r in rows(f'{out}/take.review.tsv')[1:]:
    if r[8] != '-':
        edit[int(r[8]) - 1] = r[7]
kept = moved = pron = gaps = 0
for i in range(len(bw)):
    if edit.get(i) != 'kept':
        continue
    kept += 1
    a, b = ap[i], bp[i]
    if [p[2] for p in a] != [p[2] for p in b]:
        pron += 1
    if len(a) != len(b) or any(abs(x[0] - y[0]) > tol or abs(x[1] - y[1]) > tol for x, y in zip(a, b)):
        moved += 1
for i in range(len(bw) - 1):
    touched = abs(bw[i][1] - bw[i + 1][0]) <= 1e-6
    unmoved = abs(fw[i][1] - bw[i][1]) <= tol and abs(fw[i + 1][0] - bw[i + 1][0]) <= tol
    if touched and unmoved and abs(aw[i][1] - aw[i + 1][0]) > tol:
        gaps += 1
print(f'{take}\t{kept}\t{moved}\t{pron}\t{gaps}')
EOF
done | awk -F'\t' 'BEGIN{OFS="\t"; print "take", "kept_words", "kept_phones_moved", "kept_pron_changed", "new_gaps"}
  {print; k += $2; m += $3; p += $4; g += $5}
  END{print "total", k, m, p, g}'
