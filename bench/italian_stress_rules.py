#!/usr/bin/env python3
"""Make core/data/lang/it/stress.tsv: which vowel of an Italian word is stressed, by its ending.

Usage: python3 bench/italian_stress_rules.py [--min-gain 3] [--max-len 8] > core/data/lang/it/stress.tsv

Reads festival's Italian lexicon (/usr/share/festival/dicts/ifd/lex.out, package festlex-ifd),
keeps the TUNE half of its words (CRC-32 of the word even, as bench/italian_g2p_eval.py --split
tune) and, for each, which vowel festival stresses, counted from the end of the word (1 the
last vowel, 2 the one before, ...; glides j and w are not vowels). It then grows the endings
table top down: the default (the ending "*", every word), then for each ending one letter longer
the position most of its words have, kept when it puts at least --min-gain more words right
than the shorter ending it refines. speaku2 reads the table by the longest ending of the word
that is in it (core/src/stress.cpp). Words ending in an accented vowel (città, perché) are
stressed on it: those rows are written by hand at the top, not learnt.
On stderr: the share of words whose position the table gets right, on the tune half and on the
TEST half (never looked at).
"""
import argparse
import collections
import re
import sys
import unicodedata
import zlib

LEX = "/usr/share/festival/dicts/ifd/lex.out"
VOWELS = set("a e E i o O u".split())
ACCENTED = "àèéìíòóùú"


def lexicon():
    """word -> stressed vowel counted from the end (1 = last), the first homograph's; and the
    words that are only verb forms (every part-of-speech tag of theirs V-...)."""
    out = {}
    tags = collections.defaultdict(set)
    pat = re.compile(r'^\("([^"]+)" (\S+) \((.*)\)\)\s*$')
    with open(LEX, encoding="latin-1") as f:
        for line in f:
            m = pat.match(line)
            if not m:
                continue
            tags[m.group(1)].add(m.group(2)[:2])
            if m.group(1) in out:
                continue
            word = m.group(1)
            if not re.fullmatch(r"[a-z%s]+" % ACCENTED, word) or len(word) < 2:
                continue
            phones = re.findall(r"[A-Za-z]+1?", re.sub(r"\) [01]\)", ")", m.group(3)))
            vowels = [p for p in phones if p.rstrip("1") in VOWELS]
            stressed = [i for i, p in enumerate(vowels) if p.endswith("1")]
            if len(stressed) != 1:
                continue
            out[word] = len(vowels) - stressed[0]
    verbs = {w for w in out if tags[w] == {"V-"}}
    return out, verbs


def half(word):
    return zlib.crc32(word.encode("utf-8")) % 2


def fold(w):
    return "".join(c for c in unicodedata.normalize("NFD", w) if not unicodedata.combining(c))


def predict(table, word):
    if word[-1] in ACCENTED:
        return 1
    key = fold(word)
    for n in range(min(len(key), 32), 0, -1):
        if key[-n:] in table:
            return table[key[-n:]]
    return table["*"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--min-gain", type=int, default=3)
    ap.add_argument("--max-len", type=int, default=8)
    ap.add_argument("--verb-weight", type=float, default=1.0,
                    help="weight of a word that is only a verb form (the lexicon lists some 50 forms"
                    " of each verb, most of them rare in speech)")
    ap.add_argument("--common", help="also report the stress of the words of this file (one per line)")
    args = ap.parse_args()
    lex, verbs = lexicon()
    tune = {w: p for w, p in lex.items() if half(w) == 0 and w[-1] not in ACCENTED}
    # counts[ending][position]
    counts = collections.defaultdict(collections.Counter)
    for w, p in tune.items():
        key = fold(w)
        wt = args.verb_weight if w in verbs else 1.0
        counts["*"][p] += wt
        for n in range(1, min(len(key), args.max_len) + 1):
            counts[key[-n:]][p] += wt
    table = {"*": counts["*"].most_common(1)[0][0]}
    frontier = [("*", table["*"])]
    while frontier:
        nxt = []
        for ending, inherited in frontier:
            base = "" if ending == "*" else ending
            if len(base) >= args.max_len:
                continue
            for c in "abcdefghijklmnopqrstuvwxyz":
                child = c + base
                cnt = counts.get(child)
                if not cnt:
                    continue
                best, n_best = cnt.most_common(1)[0]
                gain = n_best - cnt[inherited]
                if best != inherited and gain >= args.min_gain:
                    table[child] = best
                    nxt.append((child, best))
                elif sum(cnt.values()) >= args.min_gain:
                    nxt.append((child, inherited))
        frontier = nxt
    for name, h in (("tune", 0), ("test", 1)):
        words = [w for w in lex if half(w) == h]
        right = sum(predict(table, w) == lex[w] for w in words)
        default = sum((1 if w[-1] in ACCENTED else table["*"]) == lex[w] for w in words)
        print("%s half: %d words, stress position right %.2f%% (default rule only: %.2f%%)"
              % (name, len(words), 100.0 * right / len(words), 100.0 * default / len(words)),
              file=sys.stderr)
    if args.common:
        words = [w.strip() for w in open(args.common, encoding="utf-8") if w.strip() in lex]
        right = sum(predict(table, w) == lex[w] for w in words)
        print("%s: %d words, stress position right %.2f%%" % (args.common, len(words), 100.0 * right / len(words)),
              file=sys.stderr)
    print("# Italian stress: which vowel of a word is stressed, by the word's ending (docs/languages.md).")
    print("# FORMAT: ENDING<TAB>VOWEL, the stressed vowel counted from the end of the word (1 the last")
    print("# vowel, 2 the one before, ...; the glides j and w, as in pieno, are not vowels). The longest")
    print("# ending of the word in this table wins; * is every word. The word is read as typed, lower")
    print("# case, its elision apostrophe dropped (l'amico: lamico); endings without accents are")
    print("# matched against the word with its accents folded. A word with fewer vowels than the")
    print("# number is stressed on its first. A word in lexicon.tsv with a stress mark keeps it.")
    print("# Written by hand: a word that ends in an accented vowel is stressed on it (citta', perche').")
    for a in ACCENTED:
        print("%s\t1" % a)
    print("# Generated: python3 bench/italian_stress_rules.py --min-gain %d --max-len %d, from the tune half"
          % (args.min_gain, args.max_len))
    print("# of festival's Italian lexicon (festlex-ifd, GPL-2 or later: a distributor of this file should")
    print("# treat it as such). Italian words are mostly stressed on the last vowel but one; the")
    print("# endings below are those where most of the lexicon's words are not, or are again.")
    for ending in sorted(table, key=lambda e: (e != "*", e[::-1])):
        print("%s\t%d" % (ending, table[ending]))


if __name__ == "__main__":
    main()
