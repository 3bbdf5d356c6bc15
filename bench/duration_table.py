#!/usr/bin/env python3
"""Per-phone duration table (mean and SD, ms) from labelled phones.

Usage: python3 bench/duration_table.py [--stress] DATA_DIR [PREFIX ...] > core/data/lang/en/durations.tsv
Reads DATA_DIR/PREFIX*.phones.tsv (start<TAB>end<TAB>PHONE, ARPAbet without stress);
skips silence (sil, sp, ""), spoken noise (spn) and merged labels (X+Y).
--stress: each file's NAME.phones_orig.tsv (bench/italian_synth.py: festival's phone names, a
stressed vowel ending in 1, one row per row of phones.tsv) says which vowels were stressed; those
get rows of their own (AA1), the plain rows are the unstressed ones.
"""
import glob, math, os, sys

def main():
    args = sys.argv[1:]
    stress = "--stress" in args
    args = [a for a in args if a != "--stress"]
    data = args[0]
    prefixes = args[1:] or [""]
    durs = {}
    files = []
    for p in prefixes:
        files += sorted(glob.glob(os.path.join(data, p + "*.phones.tsv")))
    for path in files:
        lines = open(path, encoding="utf-8").read().splitlines()
        orig = [None] * len(lines)
        if stress:
            orig = open(path.replace(".phones.tsv", ".phones_orig.tsv"), encoding="utf-8").read().splitlines()
            assert len(orig) == len(lines), path
        for line, o in zip(lines, orig):
            parts = line.split("\t")
            if len(parts) != 3:
                continue
            ph = parts[2].strip().upper()
            if ph in ("SIL", "SP", "SPN", "") or "+" in ph:
                continue
            ph = ph.rstrip("012")
            if o is not None and o.split("\t")[2].endswith("1"):
                ph += "1"
            durs.setdefault(ph, []).append((float(parts[1]) - float(parts[0])) * 1000.0)
    print("# Per-phone durations in ms: mean and standard deviation, estimated from the phone labels")
    print("# of the dev set (" + ", ".join(p + "*" for p in prefixes) + " in " + os.path.basename(os.path.normpath(data)) + "/:")
    print("# LJ Speech forced labels (MFA) and the MFA test corpora) by bench/duration_table.py.")
    print("# Columns: phone (ARPAbet; 1: the vowel when stressed)<TAB>mean_ms<TAB>sd_ms<TAB>count")
    for ph in sorted(durs):
        v = durs[ph]
        m = sum(v) / len(v)
        sd = math.sqrt(sum((x - m) ** 2 for x in v) / max(1, len(v) - 1))
        print(f"{ph}\t{m:.1f}\t{sd:.1f}\t{len(v)}")

main()
