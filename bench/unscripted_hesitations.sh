#!/usr/bin/env bash
# Unscripted hesitations (docs/dev/acoustic-aligner-experiments.md, Hesitations): the mfa_
# recordings of the dev set are spontaneous speech with 14 "uh"/"um" that their scripts spell. This
# takes those words out of each script and out of its word labels (the spellings of
# core/data/lang/en/hesitations.tsv), as a clean script would be typed, and scores the acoustic aligner
# on the rest with `speaku2 eval`; then the same recordings with their scripts as they are, for
# comparison. The hesitations' own boundaries are scored in neither run.
#
# Usage: bench/unscripted_hesitations.sh path/to/speaku2 [data dir, default ../shared/data/dev] [aligner, default acoustic]
set -euo pipefail
bin=${1:?usage: unscripted_hesitations.sh path/to/speaku2 [data dir] [aligner]}
data=${2:-$(dirname "$0")/../../shared/data/dev}
aligner=${3:-acoustic}
spellings=$(dirname "$0")/../core/data/lang/en/hesitations.tsv
[ -x "$bin" ] || { echo "unscripted_hesitations: no speaku2 at $bin" >&2; exit 2; }
[ -f "$spellings" ] || { echo "unscripted_hesitations: no $spellings" >&2; exit 2; }
ls "$data"/mfa_*.wav >/dev/null 2>&1 || { echo "unscripted_hesitations: no mfa_*.wav in $data" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/without" "$tmp/with"

python3 - "$data" "$spellings" "$tmp" <<'EOF'
import glob, os, re, sys
data, spellings, tmp = sys.argv[1:4]
hes = {l.strip() for l in open(spellings) if l.strip() and not l.startswith('#')}
def letters(w):
    return re.sub(r"[^a-z]", "", w.lower())
total = 0
for wav in sorted(glob.glob(os.path.join(data, 'mfa_*.wav'))):
    stem = wav[:-4]
    name = os.path.basename(stem)
    words = open(stem + '.txt').read().split()
    labels = [l.rstrip('\n').split('\t') for l in open(stem + '.words.tsv') if l.strip()]
    keep_labels = [r for r in labels if letters(r[2]) not in hes]
    total += len(labels) - len(keep_labels)
    for sub, script, lab in (('without', [w for w in words if letters(w) not in hes], keep_labels),
                             ('with', words, keep_labels)):
        d = os.path.join(tmp, sub)
        os.symlink(os.path.abspath(wav), os.path.join(d, name + '.wav'))
        open(os.path.join(d, name + '.txt'), 'w').write(' '.join(script) + '\n')
        open(os.path.join(d, name + '.words.tsv'), 'w').write(''.join('\t'.join(r) + '\n' for r in lab))
        # No phone labels: without the hesitations they would not match the script.
print(f"{total} hesitations taken out of the scripts and word labels", file=sys.stderr)
EOF

echo "scripts without their hesitations:"
"$bin" eval --data "$tmp/without" --prefix mfa_ --aligner "$aligner"
echo
echo "scripts as they are (hesitations in the script, not scored):"
# eval needs the script's words and the labels' to be the same: align, drop the hesitations
# from the output and score the rest here, with eval's measure (mean of |start| and |end| errors).
for wav in "$tmp"/with/*.wav; do
  name=$(basename "$wav" .wav)
  "$bin" align "$wav" --script "$tmp/with/$name.txt" --aligner "$aligner" \
    --words "$tmp/with/$name.out.tsv" -q
done
python3 - "$tmp/with" "$spellings" <<'EOF'
import glob, os, re, sys
d, spellings = sys.argv[1:3]
hes = {l.strip() for l in open(spellings) if l.strip() and not l.startswith('#')}
letters = lambda w: re.sub(r"[^a-z]", "", w.lower())
err = []
for out in sorted(glob.glob(os.path.join(d, '*.out.tsv'))):
    hyp = [l.rstrip('\n').split('\t') for l in open(out) if l.strip()]
    hyp = [h for h in hyp if letters(h[2]) not in hes]
    ref = [l.rstrip('\n').split('\t') for l in open(out.replace('.out.tsv', '.words.tsv')) if l.strip()]
    if len(hyp) != len(ref):
        print(f"{os.path.basename(out)}: {len(hyp)} words against {len(ref)} labels", file=sys.stderr)
        continue
    for h, r in zip(hyp, ref):
        err += [abs(float(h[0]) - float(r[0])), abs(float(h[1]) - float(r[1]))]
n = len(err)
print(f"{n // 2} words: mean {1000 * sum(err) / n:.1f} ms, <=50 ms {100 * sum(e <= 0.05 for e in err) / n:.1f}%")
EOF
