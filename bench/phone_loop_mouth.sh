#!/usr/bin/env bash
# Without a script, which gives the better mouth: recognising words (what `sync` without
# --script does) or PocketSphinx's free phone loop (`en-us-phone.lm.bin`)? (docs/accuracy.md,
# Without a script.) Recognises the phones of every dev and synthetic file with the phone loop
# (bench/phone_loop_probe.c, TIMES=1) and scores them as `speaku2 eval` scores an alignment's
# phones: the share of 10 ms frames whose viseme group (the 16-group schema, sixteen.tsv) is the
# one of the labelled phone, spn frames left out, lj_ without LJ001-0026. Prints one row per
# set and phone-loop setting; set LWS and CIS to choose the settings tried.
#
#   bash bench/phone_loop_mouth.sh [data dir, default ../shared/data]
#   LWS="1 2 4" CIS="yes no" bash bench/phone_loop_mouth.sh     # -lw and -allphone_ci values
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
data=${1:-$here/../../shared/data}
[ -d "$data/dev" ] && [ -d "$data/synth" ] || { echo "phone_loop_mouth: no dev/ and synth/ in $data" >&2; exit 2; }
read -r -a lws <<< "${LWS:-2}"
read -r -a cis <<< "${CIS:-yes}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cc -O2 "$here/phone_loop_probe.c" -o "$tmp/probe" $(pkg-config --cflags --libs pocketsphinx sphinxbase)
echo "| set | phone loop | frames | viseme agreement | CPU s per audio s |"
echo "|---|---|---|---|---|"
for ci in "${cis[@]}"; do
  for lw in "${lws[@]}"; do
    TIMES=1 PL_CI=$ci LW=$lw "$tmp/probe" "$data"/dev/*.wav "$data"/synth/*.wav > "$tmp/rec" 2>/dev/null
    python3 - "$tmp/rec" "$here/../core/data/schemas/sixteen.tsv" "-allphone_ci $ci, -lw $lw" <<'PY'
import collections, math, subprocess, sys
rec_file, schema_file, setting = sys.argv[1:4]
group = {}
for line in open(schema_file):
    if line.startswith("#") or not line.strip():
        continue
    g, phones = line.rstrip("\n").split("\t")[:2]
    for p in phones.split(","):
        group[p] = g
# ARPAbet (labels, recogniser) to the schema's phoneme names: consonants are lower case there
# except the two-letter ones; JH is j.
def viseme(ph):
    ph = ph.upper().rstrip("012")
    if ph in ("SPN", "+SPN+"):
        return -2
    if ph in ("SIL", "SP", "") or ph.startswith("+"):
        return -1
    name = {"JH": "j"}.get(ph, ph)
    for cand in (name, name.lower()):
        if cand in group:
            return group[cand]
    return -2
def frames(segs, n):
    out = [-1] * n
    for a, b, ph in segs:
        g = viseme(ph)
        for f in range(max(0, round(a * 100)), min(n, round(b * 100))):
            out[f] = g
    return out
tot = collections.defaultdict(lambda: [0, 0, 0.0, 0.0])
for line in open(rec_file):
    wav, cpu, phones = line.rstrip("\n").split("\t")
    name = wav.split("/")[-1][:-4]
    if name == "lj_LJ001-0026":
        continue  # its reference is wrong (bench/reference_errors.tsv)
    segs = []
    for tok in phones.split():
        p, sf, ef = tok.rsplit(":", 2)
        segs.append((int(sf) / 100, (int(ef) + 1) / 100, p))
    lab = []
    for l in open(wav[:-4] + ".phones.tsv"):
        if l.startswith("#") or not l.strip():
            continue
        a, b, p = l.rstrip("\n").split("\t")[:3]
        lab.append((float(a), float(b), p))
    secs = max(b for _, b, _ in lab + segs)
    n = math.ceil(secs * 100)
    t, p = frames(lab, n), frames(segs, n)
    s = "synth" if "/synth/" in wav else name.split("_")[0] + "_"
    for i in range(n):
        if t[i] == -2:
            continue
        tot[s][1] += 1
        tot[s][0] += t[i] == p[i]
    tot[s][2] += float(cpu)
    tot[s][3] += secs
for s in ("lj_", "mfa_", "praatio_", "synth"):
    a, n, cpu, secs = tot[s]
    if n:
        print(f"| {s} | {setting} | {n} | {100 * a / n:.1f}% | {cpu / secs:.3f} |")
PY
  done
done
