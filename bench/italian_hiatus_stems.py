#!/usr/bin/env python3
"""Rules for the i of -iamo and -iate in the verbs of the third conjugation (-ire).

Usage: python3 bench/italian_hiatus_stems.py [--min-forms 1] > block.tsv

In festival's Italian lexicon the i of -iamo and -iate is a vowel of its own after the stem of an
-ire verb (gremire: gre-mi-a-mo, g r e m i a1 m o; 490 of 498 words), and the glide j after
the stem of an -are or -ere verb (annodare: an-no-dia-mo, a n n o d j a1 m o). Spelling does not
show which conjugation a stem has; its other forms do. This script keeps the TUNE half of the
lexicon (CRC-32 of the word even, as bench/italian_g2p_eval.py --split tune), finds the stems
with at least --min-forms forms of an -ire verb there (gremire, gremisce, gremivano, ...) and none
of an -are verb (a stem with both, such as sentire and sentare, is read j by festival, 96 of 99),
and prints one rule line per stem and ending, for the top of the I group of
core/data/lang/it/letter_rules.tsv:

    I	_GREM	I	AMO_	i

Stems ending in c or g are left out (their i only marks the soft consonant: cuciamo is
k u tS a m o). The words of the test half are read by these rules without having been seen;
bench/italian_g2p_eval.py --split test measures them. On stderr: the number of stems and how many
of the tune half's own -iamo/-iate words the rules read as festival does.
"""
import argparse
import os
import re
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from italian_g2p_eval import lexicon  # noqa: E402  (one reader of festival's lexicon)

IRE = ("ire", "irono", "isce", "iscono", "isca", "iscano", "isco", "ivano", "ivamo", "iva",
       "irebbe", "irebbero", "iremo", "irete", "iranno", "irono", "issero", "irei")
ARE = ("are", "ano", "ava", "avano", "avamo", "arono", "aremo", "arete", "arebbe", "assero",
       "iare")
ENDINGS = ("iamo", "iate", "ii")
VOWELS = "aeiou"


def stems(words, min_forms):
    out = set()
    for w in words:
        for e in IRE:
            if w.endswith(e) and len(w) > len(e) + 1:
                s = w[: -len(e)]
                if s[-1] not in VOWELS and s[-1] not in "cg" and re.search("[aeiou]", s):
                    out.add(s)
    keep = []
    for s in sorted(out):
        ire = sum(s + e in words for e in set(IRE))
        are = sum(s + e in words for e in ARE)
        if ire >= min_forms and are == 0:
            keep.append(s)
    return keep


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--min-forms", type=int, default=1)
    args = ap.parse_args()
    lex = lexicon()
    words = {w for w in lex if re.fullmatch(r"[a-z]+", w)
             and zlib.crc32(w.encode("utf-8")) % 2 == 0}
    keep = stems(words, args.min_forms)
    right = seen = 0
    for w in words:
        for e in ENDINGS:
            if w.endswith(e) and w[: -len(e)] in keep:
                seen += 1
                phones = [p.rstrip("1") for p in lex[w]]
                right += phones[-len(e)] == "i"
    print("%d stems; the tune half's -iamo/-iate words of those stems: %d of %d read with i"
          % (len(keep), right, seen), file=sys.stderr)
    for s in keep:
        for e in ENDINGS:
            print("I\t_%s\tI\t%s_\ti" % (s.upper(), e[1:].upper()))


if __name__ == "__main__":
    main()
