#!/usr/bin/env python3
"""Writes the phoneme table of docs/phonemes.md from the sources the program itself uses.

Usage: python3 tools/phoneme_table.py           rewrite the table in docs/phonemes.md
       python3 tools/phoneme_table.py --check   exit 1 if the page's table is out of date

Columns and where each comes from:
  NRL, ARPAbet, vowel      core/src/phoneme.cpp, the kTable rows {Phoneme::X, "nrl", "ARPA", vowel}
  example word             core/include/speaku2/core/phoneme.hpp, the enum's `///< word` comments
  rules, CMUdict           whether core/data/lang/en/letter_rules.tsv's OUTPUT column names the phoneme, and
                           whether reading CMUdict's ARPAbet can give it (phonemeFromArpabet:
                           AH0 -> AX, W -> w, UW -> UW, AE -> AE; YU, WW, AN, WH never)
  one column per schema    core/data/schemas/*.tsv, the group whose phoneme list holds the symbol
  IPA                      core/data/lang/en/phonemes.tsv (the English inventory), the IPA
                           column (General American)

The table goes between the lines `<!-- phoneme-table -->` and `<!-- /phoneme-table -->`.
"""
import glob
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, "docs", "phonemes.md")
BEGIN, END = "<!-- phoneme-table -->", "<!-- /phoneme-table -->"

# Schema columns in this order (built-in names, core/data/schemas/NAME.tsv); any other file
# found there is added after them.
SCHEMA_ORDER = ["ten", "sixteen", "preston-blair", "mpeg4"]
# What phonemeFromArpabet (core/src/phoneme.cpp) never returns: CMUdict cannot produce these.
NOT_FROM_ARPABET = {"YU", "WW", "AN", "WH"}


def read(path):
    with open(os.path.join(ROOT, path), encoding="utf-8") as f:
        return f.read()


def phoneme_rows():
    """(enum name, NRL symbol, ARPAbet, vowel) in enum order, from phoneme.cpp's kTable."""
    rows = re.findall(r'\{Phoneme::(\w+), "([^"]+)", "([^"]+)", (true|false)\}',
                      read("core/src/phoneme.cpp"))
    if len(rows) != 44:
        sys.exit("phoneme_table: expected 44 rows in core/src/phoneme.cpp's kTable, found %d"
                 % len(rows))
    return [(e, nrl, arpa, v == "true") for e, nrl, arpa, v in rows]


def ipa():
    """NRL symbol -> IPA, from the English inventory core/data/lang/en/phonemes.tsv."""
    out = {}
    for line in read("core/data/lang/en/phonemes.tsv").split("\n"):
        if line and not line.startswith("#"):
            cols = line.split("\t")
            out[cols[0]] = cols[1]
    return out


def examples():
    """enum name -> its example word, from the `///< word ...` comments of phoneme.hpp."""
    out = {}
    for name, comment in re.findall(r"^\s*(\w+),\s*///<\s*(.*)$", read(
            "core/include/speaku2/core/phoneme.hpp"), re.M):
        out[name] = comment.split(" (")[0].split(";")[0].strip()
    return out


def rule_symbols():
    """Every NRL symbol the letter-to-sound rules can output ('h' and 'HH' both count as HH)."""
    syms = set()
    for line in read("core/data/lang/en/letter_rules.tsv").split("\n"):
        if not line or line.startswith("#"):
            continue
        cols = line.split("\t")
        if len(cols) != 5 or cols[4] in ("(silent)", "<pause>"):
            continue
        syms.update("HH" if s == "h" else s for s in cols[4].split())
    return syms


def schemas():
    """[(name, {phoneme symbol: group})], built-in order first."""
    files = {os.path.splitext(os.path.basename(p))[0]: p
             for p in glob.glob(os.path.join(ROOT, "core", "data", "schemas", "*.tsv"))}
    names = [n for n in SCHEMA_ORDER if n in files] + sorted(set(files) - set(SCHEMA_ORDER))
    out = []
    for name in names:
        groups = {}
        with open(files[name], encoding="utf-8") as f:
            for line in f.read().split("\n"):
                if not line or line.startswith("#"):
                    continue
                cols = line.split("\t")
                if cols[1] == "(rest)":
                    continue
                for sym in cols[1].split(","):
                    groups["HH" if sym in ("h", "HH") else sym] = cols[0]
        out.append((name, groups))
    return out


def table():
    ex = examples()
    ipas = ipa()
    rules = rule_symbols()
    cols = schemas()
    head = ["NRL", "ARPAbet", "IPA", "example", "kind", "rules", "CMUdict"] + [
        "`%s`" % n for n, _ in cols]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for enum, nrl, arpa, vowel in phoneme_rows():
        key = "HH" if enum == "HH" else nrl
        shown = "h / HH" if enum == "HH" else nrl
        cmu = "–" if enum in NOT_FROM_ARPABET else {"AX": "AH0", "AH": "AH1, AH2"}.get(enum, arpa)
        if nrl not in ipas:
            sys.exit("phoneme_table: core/data/lang/en/phonemes.tsv has no row for %s" % nrl)
        cells = [shown, arpa, ipas[nrl], ex.get(enum, ""), "vowel" if vowel else "consonant",
                 "yes" if key in rules else "–", cmu]
        for name, groups in cols:
            if key not in groups:
                sys.exit("phoneme_table: schema %s has no group for %s" % (name, nrl))
            cells.append(groups[key])
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def main():
    doc = read("docs/phonemes.md").split("\n")
    try:
        b, e = doc.index(BEGIN), doc.index(END)
    except ValueError:
        sys.exit("phoneme_table: docs/phonemes.md lacks the %s ... %s lines" % (BEGIN, END))
    new = doc[:b + 1] + table() + doc[e:]
    if "--check" in sys.argv[1:]:
        if new != doc:
            sys.exit("phoneme_table: docs/phonemes.md is out of date; run python3 "
                     "tools/phoneme_table.py")
        return
    with open(DOC, "w", encoding="utf-8") as f:
        f.write("\n".join(new))


if __name__ == "__main__":
    main()
