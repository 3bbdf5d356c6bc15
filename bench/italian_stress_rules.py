#!/usr/bin/env python3
"""Make core/data/lang/it/stress.tsv: which vowel of an Italian word is stressed, by its ending.

Usage: python3 bench/italian_stress_rules.py --min-gain 2 --max-len 10 --stems > core/data/lang/it/stress.tsv
       python3 bench/italian_stress_rules.py --cv [options]   (choose the options: see --cv)

Reads festival's Italian lexicon (/usr/share/festival/dicts/ifd/lex.out, package festlex-ifd),
keeps the TUNE half of its words (CRC-32 of the word even, as bench/italian_g2p_eval.py --split
tune) and, for each, which vowel festival stresses, counted from the end of the word (1 the
last vowel, 2 the one before, ...; glides j and w are not vowels). It then grows the endings
table top down: the default (the ending "*", every word), then for each ending one letter longer
the position most of its words have, kept when it puts at least --min-gain more words right
than the shorter ending it refines. speaku2 reads the table by the longest ending of the word
that is in it (core/src/stress.cpp). With --stems it adds stem rows (^STEM?, learn_stems):
the forms of one stem that differ in their last letter are stressed alike. --min-gain 2
--max-len 10 --stems were chosen by --cv, two-fold cross-validation within the tune half
(97.31% without the stem rows, 97.67% with; 97.19% the earlier --min-gain 3 --max-len 8).
Words ending in an accented vowel (città, perché) are
stressed on it: those rows are written by hand at the top, not learnt.
On stderr: the share of words whose position the table gets right, on the tune half and on the
TEST half (never looked at).
"""
import argparse
import collections
import hashlib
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
    """As core/src/stress.cpp: at each length from the longest, the ending, then the ending with
    its last letter as ?."""
    if word[-1] in ACCENTED:
        return 1
    key = fold(word)
    for n in range(min(len(key), 32), 0, -1):
        for anchor in (("^", "") if n == len(key) else ("",)):
            if anchor + key[-n:] in table:
                return table[anchor + key[-n:]]
            if n >= 2 and anchor + key[-n:-1] + "?" in table:
                return table[anchor + key[-n:-1] + "?"]
    return table["*"]


def learn_endings(words, min_gain, max_len, weight=lambda w: 1.0):
    """The endings table, grown top down from * (see the module's docstring)."""
    counts = collections.defaultdict(collections.Counter)
    for w, p in words.items():
        key = fold(w)
        wt = weight(w)
        counts["*"][p] += wt
        for n in range(1, min(len(key), max_len) + 1):
            counts[key[-n:]][p] += wt
    table = {"*": counts["*"].most_common(1)[0][0]}
    frontier = [("*", table["*"])]
    while frontier:
        nxt = []
        for ending, inherited in frontier:
            base = "" if ending == "*" else ending
            if len(base) >= max_len:
                continue
            for c in "abcdefghijklmnopqrstuvwxyz":
                child = c + base
                cnt = counts.get(child)
                if not cnt:
                    continue
                best, n_best = cnt.most_common(1)[0]
                gain = n_best - cnt[inherited]
                if best != inherited and gain >= min_gain:
                    table[child] = best
                    nxt.append((child, best))
                elif sum(cnt.values()) >= min_gain:
                    nxt.append((child, inherited))
        frontier = nxt
    return table


def learn_stems(words, table, purity):
    """Stem rows STEM? (the word without its last letter, then ?): the forms of one stem that
    differ in their last letter only (accolito, accoliti; ansimo, ansima, ansimi) are stressed on
    the same vowel. A row for each stem of `words` whose forms agree (at least `purity` of them)
    where the endings table would stress a form ending in another vowel differently."""
    groups = collections.defaultdict(collections.Counter)
    for w, p in words.items():
        key = fold(w)
        if len(key) >= 3 and key[-1] in "aeiou":
            groups["^" + key[:-1] + "?"][p] += 1
    rows = {}
    for stem, cnt in groups.items():
        best, n_best = cnt.most_common(1)[0]
        if n_best < purity * sum(cnt.values()):
            continue
        if any(predict(table, stem[1:-1] + v) != best for v in "aeio"):
            rows[stem] = best
    return rows


def learn(words, args, weight=lambda w: 1.0):
    table = learn_endings(words, args.min_gain, args.max_len, weight)
    if args.stems:
        table.update(learn_stems(words, dict(table), args.stem_purity))
    return table


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--min-gain", type=int, default=3)
    ap.add_argument("--max-len", type=int, default=8)
    ap.add_argument("--verb-weight", type=float, default=1.0,
                    help="weight of a word that is only a verb form (the lexicon lists some 50 forms"
                    " of each verb, most of them rare in speech)")
    ap.add_argument("--common", help="also report the stress of the words of this file (one per line)")
    ap.add_argument("--stems", action="store_true", help="also write stem rows (STEM?, see learn_stems)")
    ap.add_argument("--stem-purity", type=float, default=1.0,
                    help="the share of a stem's forms that must agree for its row")
    ap.add_argument("--cv", action="store_true",
                    help="only report the share right by two-fold cross-validation within the tune half")
    args = ap.parse_args()
    lex, verbs = lexicon()
    weight = lambda w: args.verb_weight if w in verbs else 1.0
    tune = {w: p for w, p in lex.items() if half(w) == 0 and w[-1] not in ACCENTED}
    if args.cv:
        # Two folds within the tune half, to choose the parameters without the test half: learn
        # on one fold, count the other's words right. The folds are by MD5, not CRC-32: CRC-32 is
        # linear, so its lowest bit within the tune half depends on little more than the length.
        right = total = 0
        for k in (0, 1):
            fold_of = lambda w: hashlib.md5(w.encode("utf-8")).digest()[0] % 2
            train = {w: p for w, p in tune.items() if fold_of(w) != k}
            held = {w: p for w, p in lex.items() if half(w) == 0 and fold_of(w) == k}
            t = learn(train, args, weight)
            right += sum(predict(t, w) == p for w, p in held.items())
            total += len(held)
        print("cross-validation within the tune half: stress position right %.2f%%" % (100.0 * right / total),
              file=sys.stderr)
        return
    table = learn(tune, args, weight)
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
    print("# ending of the word in this table wins; * is every word. ^ first makes a row the whole word")
    print("# (^milano: milano, not camilano); ? last stands for any last letter (^accolit?: accolito,")
    print("# accoliti, accolita); at one length the row with the letter wins over the row with ?. The")
    print("# word is read as typed, lower case, its elision apostrophe dropped (l'amico: lamico);")
    print("# endings without accents are matched against the word with its accents folded. A word with")
    print("# fewer vowels than the number is stressed on its first. A word in lexicon.tsv with a stress")
    print("# mark keeps it.")
    print("# Written by hand: a word that ends in an accented vowel is stressed on it (citta', perche').")
    for a in ACCENTED:
        print("%s\t1" % a)
    print("# Generated: python3 bench/italian_stress_rules.py --min-gain %d --max-len %d%s, from the tune"
          % (args.min_gain, args.max_len, " --stems" if args.stems else ""))
    print("# half of festival's Italian lexicon (festlex-ifd, GPL-2 or later: a distributor of this file")
    print("# should treat it as such). Italian words are mostly stressed on the last vowel but one; the")
    print("# endings below are those where most of the lexicon's words are not, or are again; the ^STEM?")
    print("# rows are stems of its words whose forms are stressed where their endings alone would not")
    print("# say (accolito, accoliti: three from the end, where most words in -ito, -iti are not).")
    for ending in sorted(table, key=lambda e: (e != "*", e.startswith("^"), e[::-1])):
        print("%s\t%d" % (ending, table[ending]))


if __name__ == "__main__":
    main()
