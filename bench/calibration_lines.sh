#!/usr/bin/env bash
# How many labelled lines a calibration needs (docs/calibration.md, "How many lines"): every
# lj_ and synth recording aligned once, then, for k = 1, 2, 5, 10 random lines of a set, the
# offsets measured on those k lines (per kind, refined per phone class and shrunk toward the
# kind, as core/calibration.cpp does) and the other lines scored with them, DRAWS times. Prints
# the mean error of the other lines and the share of draws in which they came out better than
# uncalibrated. Words are paired with their labels by position (files whose label word count
# differs from the script's are left out: 4 of lj_), and the quarter-of-the-way clamp of
# applyCalibration() is not applied, so these figures run 0.1-0.4 ms from the harness's.
#
# Usage: bench/calibration_lines.sh path/to/speaku2 [data dir, default ../shared/data] [draws, default 500]
set -euo pipefail
bin=${1:?usage: calibration_lines.sh path/to/speaku2 [data dir] [draws]}
data=${2:-$(dirname "$0")/../../shared/data}
draws=${3:-500}
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[ -x "$bin" ] || { echo "calibration_lines: no speaku2 at $bin" >&2; exit 2; }
[ -d "$data/dev" ] && [ -d "$data/synth" ] || { echo "calibration_lines: no dev/ and synth/ in $data" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

ls "$data"/dev/lj_*.wav "$data"/synth/*.wav | xargs -P 2 -I{} sh -c '
  n=$(basename "$1" .wav); "$2" align "$1" --script "${1%.wav}.txt" --aligner acoustic \
    --words "$3/$n.words.tsv" --phones "$3/$n.phones.tsv" -q' _ {} "$bin" "$tmp"

python3 - "$data" "$tmp" "$draws" "$root/core/data/calibration/phone_classes.tsv" <<'PY'
import glob, os, random, statistics as st, sys
data, out, draws, classes_file = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
MIN_KIND, MIN_CLASS, SHRINK, TOUCH = 10, 3, 10.0, 0.0005   # core/calibration.hpp
cls = {}
for line in open(classes_file):
    if line.startswith("#") or "\t" not in line: continue
    name, phones = line.rstrip("\n").split("\t", 1)
    for p in phones.split(): cls[p] = name
def rows(path):
    r = []
    for line in open(path, encoding="utf-8"):
        f = line.rstrip("\n").split("\t")
        if len(f) >= 3: r.append((float(f[0]), float(f[1]), f[2]))
    return r
sets = {"lj_": [], "synth": []}
for p in sorted(glob.glob(out + "/*.words.tsv")):
    n = os.path.basename(p)[:-len(".words.tsv")]
    s = "lj_" if n.startswith("lj_") else "synth"
    ref = rows(f"{data}/{'dev' if s == 'lj_' else 'synth'}/{n}.words.tsv")
    hyp = rows(p)
    if len(ref) != len(hyp): continue
    ph = rows(out + f"/{n}.phones.tsv")
    first = {round(a, 5): cls.get(q, "") for a, b, q in ph}
    last = {round(b, 5): cls.get(q, "") for a, b, q in ph}
    items = []   # (kind, class, error)
    for i, (r, h) in enumerate(zip(ref, hyp)):
        pause_before = i == 0 or h[0] - hyp[i - 1][1] >= TOUCH
        pause_after = i == len(hyp) - 1 or hyp[i + 1][0] - h[1] >= TOUCH
        a, b = first.get(round(h[0], 5), ""), last.get(round(h[1], 5), "")
        if pause_before: items.append(("S", a, h[0] - r[0]))
        else:
            l = last.get(round(h[0], 5), "")
            items.append(("I", f"{l}-{a}" if l and a else "", h[0] - r[0]))
        if pause_after: items.append(("E", b, h[1] - r[1]))
        else:
            nx = first.get(round(h[1], 5), "")
            items.append(("I", f"{b}-{nx}" if b and nx else "", h[1] - r[1]))
    sets[s].append(items)
def calibrate(files):
    kinds, classes = {}, {}
    for f in files:
        for k, c, e in f:
            kinds.setdefault(k, []).append(e)
            if c: classes.setdefault((k, c), []).append(e)
    off = {k: st.median(v) for k, v in kinds.items() if len(v) >= MIN_KIND}
    ref = {}
    for (k, c), v in classes.items():
        if k in off and len(v) >= MIN_CLASS:
            ref[(k, c)] = off[k] + (st.median(v) - off[k]) * len(v) / (len(v) + SHRINK)
    return lambda k, c: ref.get((k, c), off.get(k, 0.0))
print(f"| lines labelled | " + " | ".join(f"{s} ({len(f)} files), uncalibrated "
      f"{1000 * st.mean(abs(e) for x in f for _, _, e in x):.1f} ms" for s, f in sets.items()) + " |")
print("|---|" + "---|" * len(sets))
for k in (1, 2, 5, 10):
    cells = []
    for s, files in sets.items():
        rng = random.Random(20261217 + k)
        means, better = [], 0
        for _ in range(draws):
            pick = set(rng.sample(range(len(files)), k))
            offset = calibrate([files[i] for i in pick])
            rest = [x for i, f in enumerate(files) if i not in pick for x in f]
            after = st.mean(abs(e - offset(kd, c)) for kd, c, e in rest)
            before = st.mean(abs(e) for _, _, e in rest)
            means.append(after)
            better += after < before
        cells.append(f"{1000 * st.mean(means):.1f} ms, better in {100 * better / draws:.0f}% of draws")
    print(f"| {k} | " + " | ".join(cells) + " |")
PY
