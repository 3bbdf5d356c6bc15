#!/usr/bin/env python3
"""Italian letter-to-sound accuracy against festival's Italian lexicon (festlex-ifd).

Usage: python3 bench/italian_g2p_eval.py [--speaku2 build/apps/speaku2] [--n 2000] [--seed 1]
                                         [--split all|tune|test] [--errors FILE] [--schema sixteen]

Draws N distinct words (letters only, no apostrophe) at random from
/usr/share/festival/dicts/ifd/lex.out with a fixed seed, pronounces them with
`speaku2 phonemes --language it --g2p rules`, and compares against the lexicon's pronunciation
written the same way (each festival phone through core/data/lang/it/phonemes.tsv; open and
closed e and o are one phoneme there). Stress is compared too: the output marks the stressed
vowel with 1 ("t AA1 v OW l OW"), festival's lexicon marks it the same way.
--split halves the lexicon by a hash of each word (CRC-32, even: tune, odd: test), so rules
can be written looking at one half's errors and measured on words never looked at: the figures
in docs/accuracy.md are --split test.
Prints: words right (whole phoneme sequence), words right with the stress on the right vowel
too, the stress right among the words whose phonemes are right, words right at the viseme level (every phoneme's
group in the schema, e.g. core/data/schemas/sixteen.tsv), and phoneme and viseme error rates
(edit distance over reference length). The words of core/data/lang/it/lexicon.tsv are left out of the draw. Weighted by frequency is not possible: the lexicon has
none, so every word form counts once (that makes rare verb forms as heavy as "che").
"""
import argparse
import os
import random
import re
import subprocess
import sys
import unicodedata
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
LEX = "/usr/share/festival/dicts/ifd/lex.out"

sys.path.insert(0, HERE)
from italian_synth import inventory  # noqa: E402  (one reader of lang/it/phonemes.tsv)


def schema(name):
    groups = {}
    path = os.path.join(ROOT, "core/data/schemas", name + ".tsv")
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            g, phones = line.split("\t")[:2]
            for p in phones.split(","):
                groups[p.strip()] = g
    return groups


def lexicon():
    entries = {}
    pat = re.compile(r'^\("([^"]+)" \S+ \((.*)\)\)\s*$')
    with open(LEX, encoding="latin-1") as f:
        for line in f:
            m = pat.match(line)
            if not m:
                continue
            word = m.group(1)
            if word in entries:
                continue  # the first homograph's pronunciation (they rarely differ)
            phones = re.findall(r"[A-Za-z]+1?", re.sub(r"\) [01]\)", ")", m.group(2)))
            entries[word] = phones
    return entries


def edits(a, b):
    d = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        prev, d[0] = d[0], i
        for j, y in enumerate(b, 1):
            prev, d[j] = d[j], min(d[j] + 1, d[j - 1] + 1, prev + (x != y))
    return d[len(b)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--speaku2", default=os.path.join(ROOT, "build/apps/speaku2"))
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--schema", default="sixteen")
    ap.add_argument("--split", choices=("all", "tune", "test"), default="all",
                    help="draw from one half of the lexicon only (see above)")
    ap.add_argument("--errors", help="write the wrong words here")
    ap.add_argument("--rules", help="another rule table (speaku2 phonemes --rules)")
    args = ap.parse_args()
    inv = inventory()
    groups = schema(args.schema)
    lex = lexicon()
    # The words of lang/it/lexicon.tsv (frequent words written by hand) are not drawn: the
    # figures measure the rules and the stress table on words they were not made from.
    listed = set()
    with open(os.path.join(ROOT, "core/data/lang/it/lexicon.tsv"), encoding="utf-8") as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                listed.add(line.split("\t")[0])
    words = sorted(w for w in lex if re.fullmatch(r"[a-zàèéìíòóùú]+", w) and len(w) > 1 and w not in listed)
    if args.split != "all":
        half = 0 if args.split == "tune" else 1
        words = [w for w in words if zlib.crc32(w.encode("utf-8")) % 2 == half]
    random.Random(args.seed).shuffle(words)
    words = words[: args.n]
    cmd = [args.speaku2, "phonemes", "--language", "it", "--g2p", "rules"]
    if args.rules:
        cmd += ["--rules", args.rules]
    out = []
    for k in range(0, len(words), 5000):  # in batches: a command line has a length limit
        out += subprocess.run(cmd + words[k:k + 5000],
                              check=True, capture_output=True, text=True).stdout.splitlines()
    got = {}
    for line in out:
        w, phones, _src = line.split("\t")
        got[unicodedata.normalize("NFC", w)] = phones.split()
    right = vright = sright = 0
    perr = verr = plen = 0
    wrong = []
    for w in words:
        ref, ref_stress = [], None
        for x in lex[w]:
            if x.endswith("1"):
                ref_stress = len(ref)
            ref += inv[x.rstrip("1")]
        marked = got.get(w, [])
        hyp = [p[:-1] if p.endswith("1") else p for p in marked]
        hyp_stress = next((i for i, p in enumerate(marked) if p != hyp[i]), None)
        vref = [groups[p] for p in ref]
        vhyp = [groups.get(p, "?") for p in hyp]
        right += ref == hyp
        sright += ref == hyp and ref_stress == hyp_stress
        vright += vref == vhyp
        perr += edits(ref, hyp)
        verr += edits(vref, vhyp)
        plen += len(ref)
        if ref != hyp:
            wrong.append("%s\t%s\t%s\t%s" % (w, " ".join(lex[w]), " ".join(ref), " ".join(marked)))
        elif ref_stress != hyp_stress:
            wrong.append("%s\t%s\t%s\t%s\tstress" % (w, " ".join(lex[w]), " ".join(ref), " ".join(marked)))
    n = len(words)
    print("words\t%d" % n)
    print("words right\t%.2f%%" % (100.0 * right / n))
    print("words right, stress too\t%.2f%%" % (100.0 * sright / n))
    print("stress right, of the words right\t%.2f%%" % (100.0 * sright / max(1, right)))
    print("words right, visemes (%s)\t%.2f%%" % (args.schema, 100.0 * vright / n))
    print("phoneme error rate\t%.2f%%" % (100.0 * perr / plen))
    print("viseme error rate\t%.2f%%" % (100.0 * verr / plen))
    if args.errors:
        with open(args.errors, "w", encoding="utf-8") as f:
            f.write("word\tfestival\treference\tspeaku2\t(stress: only the stress is wrong)\n" + "\n".join(wrong) + "\n")


if __name__ == "__main__":
    main()
