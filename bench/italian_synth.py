#!/usr/bin/env python3
"""Synthetic Italian speech with exact word and phone times, from festival's Italian voice.

Usage: python3 bench/italian_synth.py OUTDIR [--sentences FILE] [--rates 0.8,1.0,1.25]

Needs the Debian packages festival, festvox-italp16k and festlex-ifd. For every sentence of
FILE (default bench/italian_sentences.txt, one per line; a line "SCRIPT|SPOKEN" gives the script
a user types and the words festival is given, for digits and abbreviations) and every rate it
writes, as /work/shared/data/synth does for English:
  it_lp_rR_NN.wav        16 kHz mono 16-bit, festival's diphone voice lp_diphone
  it_lp_rR_NN.txt        the script
  it_lp_rR_NN.words.tsv  start<TAB>end<TAB>word, seconds (festival's own segment times)
  it_lp_rR_NN.phones.tsv start<TAB>end<TAB>phone, ARPAbet through core/data/lang/it/phonemes.tsv
                         ("sil" for pauses; an Italian phone written as two English ones,
                         ts or gn, is one "T+S" segment)
  it_lp_rR_NN.phones_orig.tsv  festival's phone names
The rate is festival's Duration_Stretch (above 1 slower). The times are the synthesizer's, so
exact to its own segment boundaries.
"""
import argparse
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

ARPA = {"AA": "AA", "EH": "EH", "IY": "IY", "OW": "OW", "UW": "UW", "y": "Y", "w": "W", "p": "P",
        "b": "B", "t": "T", "d": "D", "k": "K", "g": "G", "f": "F", "v": "V", "s": "S", "z": "Z",
        "SH": "SH", "CH": "CH", "j": "JH", "m": "M", "n": "N", "NG": "NG", "l": "L", "r": "R"}


def inventory():
    inv = {}
    with open(os.path.join(ROOT, "core/data/lang/it/phonemes.tsv"), encoding="utf-8") as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            sym, _ipa, phones = line.rstrip("\n").split("\t")[:3]
            inv[sym] = phones.split()
    return inv


SCHEME = r'''
(voice_lp_diphone)
(Parameter.set 'Duration_Stretch %(rate)s)
(set! utt (SynthText "%(text)s"))
(utt.save.wave utt "%(wav)s" 'riff)
(mapcar (lambda (w) (format t "W\t%%s\t%%s\t%%s\n"
  (item.feat w "R:SylStructure.daughter1.daughter1.R:Segment.segment_start")
  (item.feat w "R:SylStructure.daughtern.daughtern.R:Segment.end") (item.name w)))
  (utt.relation.items utt 'Word))
(mapcar (lambda (s) (format t "P\t%%s\t%%s\t%%s\n" (item.feat s "segment_start") (item.feat s "end")
  (item.name s))) (utt.relation.items utt 'Segment))
'''


def synth(spoken, rate, wav):
    # festival's Italian front end reads Latin-1.
    script = SCHEME % {"rate": rate, "text": spoken.replace('"', ''), "wav": wav}
    with tempfile.NamedTemporaryFile("w", suffix=".scm", encoding="latin-1", delete=False) as f:
        f.write(script)
        path = f.name
    try:
        out = subprocess.run(["festival", "-b", path], check=True, capture_output=True).stdout
    finally:
        os.unlink(path)
    words, phones = [], []
    for line in out.decode("latin-1").splitlines():
        kind, start, end, name = (line.split("\t") + ["", "", "", ""])[:4]
        if kind == "W":
            words.append((float(start), float(end), name))
        elif kind == "P":
            phones.append((float(start), float(end), name))
    return words, phones


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir")
    ap.add_argument("--sentences", default=os.path.join(HERE, "italian_sentences.txt"))
    ap.add_argument("--rates", default="0.8,1.0,1.25")
    ap.add_argument("--prefix", default="it_lp")
    args = ap.parse_args()
    os.makedirs(args.outdir, exist_ok=True)
    inv = inventory()
    with open(args.sentences, encoding="utf-8") as f:
        lines = [l.strip() for l in f if l.strip() and not l.startswith("#")]
    rates = [r for r in args.rates.split(",") if r]
    for n, line in enumerate(lines, 1):
        script, _, spoken = line.partition("|")
        spoken = spoken or script
        for rate in rates:
            name = "%s_r%s_%02d" % (args.prefix, rate.replace(".", ""), n)
            base = os.path.join(args.outdir, name)
            words, phones = synth(spoken, rate, base + ".wav")
            with open(base + ".txt", "w", encoding="utf-8") as f:
                f.write(script + "\n")
            with open(base + ".words.tsv", "w", encoding="utf-8") as f:
                for s, e, w in words:
                    f.write("%.4f\t%.4f\t%s\n" % (s, e, w))
            with open(base + ".phones_orig.tsv", "w", encoding="utf-8") as f:
                for s, e, p in phones:
                    f.write("%.4f\t%.4f\t%s\n" % (s, e, p))
            with open(base + ".phones.tsv", "w", encoding="utf-8") as f:
                for s, e, p in phones:
                    if p in ("#", "_", "pau"):
                        lab = "sil"
                    else:
                        lab = "+".join(ARPA[x] for x in inv[p.rstrip("1")])
                    f.write("%.4f\t%.4f\t%s\n" % (s, e, lab))
            print(base, file=sys.stderr)


if __name__ == "__main__":
    main()
