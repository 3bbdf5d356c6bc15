#!/usr/bin/env python3
"""Fits the timing flag's weights (core/data/flags/timing.tsv) to `speaku2 eval --flag-evidence`
tables, and says how well they do out of sample.

A logistic regression (Newton's method, L2 penalty) of "the word is more than 50 ms off" on the
evidence columns; each set weighs the same in the fit (so the synthetic set's 1267 words do not
drown mfa_'s 186), and within a set the off and the good words weigh the same. The threshold is
the one with the largest mean F-beta, (1 + b^2) P R / (b^2 P + R) with b = F_BETA = 0.5, over
the fitted sets that have at least MIN_OFF off words: precision weighs more than recall. (The
targets, precision >= 50% and recall >= 70% on every set, are out of reach of this evidence;
F1 chose a threshold that flagged more than a quarter of the synthetic words at 7% precision,
flags that cry wolf.)

Out of sample: 2-fold by file (files alternate between the folds in name order within each set),
each fold scored with the weights and threshold fitted on the other; then the final weights are
fitted on everything.

The L2 penalty defaults to 10: on the tables of commit cfabf15 plus the posterior spread, out
of sample, it ranked as well as 1 (AUC lj_ 0.83, mfa_ 0.75, synth 0.73) and its thresholds gave
better recall at the same precision (lj_ 56% / 55% against 58% / 46%).

  python3 bench/fit_flags.py EVIDENCE.tsv... [--write core/data/flags/timing.tsv] [--l2 10]
"""
import math
import sys

TARGET_P, TARGET_R = 0.5, 0.7
# A set with fewer off words than this (praatio_: 1) is scored but does not choose the threshold.
MIN_OFF = 10
# The threshold's measure weighs precision this much more than recall (F-beta with beta 0.5).
F_BETA = 0.5


def read(paths):
    rows, names = [], None
    for p in paths:
        with open(p) as f:
            header = f.readline().rstrip("\n").split("\t")
            names = header[5:]
            for line in f:
                c = line.rstrip("\n").split("\t")
                if len(c) < 5 + len(names):
                    continue
                rows.append((c[0], c[1], int(c[3]), [float(v) for v in c[5:]]))
    return names, rows


def solve(a, b):
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        piv = m[i][i]
        for j in range(i, n + 1):
            m[i][j] /= piv
        for r in range(n):
            if r != i and m[r][i] != 0.0:
                f = m[r][i]
                for j in range(i, n + 1):
                    m[r][j] -= f * m[i][j]
    return [m[i][n] for i in range(n)]


def sample_weights(rows):
    sets = {}
    for s, _, y, _ in rows:
        sets.setdefault(s, [0, 0])[y] += 1
    w = []
    for s, _, y, _ in rows:
        neg, pos = sets[s]
        # every set weighs 1, its off and good words half each (a class absent from a set: 0)
        w.append(0.5 / (pos if y else neg) if (pos if y else neg) else 0.0)
    total = sum(w)
    return [x * len(rows) / total for x in w]


def fit(rows, l2):
    k = len(rows[0][3]) + 1
    beta = [0.0] * k
    sw = sample_weights(rows)
    for _ in range(25):
        g = [0.0] * k
        h = [[0.0] * k for _ in range(k)]
        for (_, _, y, x), w in zip(rows, sw):
            xx = [1.0] + x
            z = sum(b * v for b, v in zip(beta, xx))
            p = 1.0 / (1.0 + math.exp(-max(-30.0, min(30.0, z))))
            for i in range(k):
                g[i] += w * (y - p) * xx[i]
                wi = w * p * (1 - p) * xx[i]
                for j in range(i, k):
                    h[i][j] += wi * xx[j]
        for i in range(k):
            for j in range(i):
                h[i][j] = h[j][i]
            if i > 0:
                g[i] -= l2 * beta[i]
                h[i][i] += l2
            h[i][i] += 1e-9
        step = solve(h, g)
        beta = [b + s for b, s in zip(beta, step)]
        if max(abs(s) for s in step) < 1e-7:
            break
    return beta


def score(beta, x):
    z = beta[0] + sum(b * v for b, v in zip(beta[1:], x))
    return 1.0 / (1.0 + math.exp(-max(-30.0, min(30.0, z))))


def counts(rows, beta, thr):
    out = {}
    for s, _, y, x in rows:
        c = out.setdefault(s, [0, 0, 0, 0])  # words, off, flagged, flagged and off
        f = score(beta, x) >= thr
        c[0] += 1
        c[1] += y
        c[2] += f
        c[3] += f and y
    return out


def merit(c):
    _, off, fl, both = c
    p = both / fl if fl else (1.0 if off == 0 else 0.0)
    r = both / off if off else 1.0
    b2 = F_BETA * F_BETA
    return (1.0 + b2) * p * r / (b2 * p + r) if p + r > 0 else 0.0


def best_threshold(rows, beta):
    best = (-1.0, 0.5)
    for i in range(5, 96):
        t = i / 100.0
        judged = [merit(c) for c in counts(rows, beta, t).values() if c[1] >= MIN_OFF]
        m = sum(judged) / len(judged) if judged else 0.0
        if m > best[0]:
            best = (m, t)
    return best[1]


def auc(scored):
    """The chance that an off word scores above a good one (ties count half): how well the
    score ranks words whatever the threshold. scored: (score, off) pairs."""
    pos = sorted(v for v, y in scored if y)
    neg = sorted(v for v, y in scored if not y)
    if not pos or not neg:
        return None
    above = 0.0
    for v in pos:
        lo = hi = 0
        lo_i, hi_i = 0, len(neg)
        while lo_i < hi_i:  # neg below v
            m = (lo_i + hi_i) // 2
            if neg[m] < v:
                lo_i = m + 1
            else:
                hi_i = m
        lo = lo_i
        lo_i, hi_i = lo, len(neg)
        while lo_i < hi_i:  # neg at most v
            m = (lo_i + hi_i) // 2
            if neg[m] <= v:
                lo_i = m + 1
            else:
                hi_i = m
        hi = lo_i
        above += lo + 0.5 * (hi - lo)
    return above / (len(pos) * len(neg))


def table(c, ranking=None):
    head = "| set | words | off | flagged | flagged and off | precision | recall |"
    rule = "|---|---|---|---|---|---|---|"
    if ranking is not None:
        head, rule = head + " ranking (AUC) |", rule + "---|"
    lines = [head, rule]
    for s, (w, off, fl, both) in sorted(c.items()):
        p = f"{100.0 * both / fl:.1f}%" if fl else "–"
        r = f"{100.0 * both / off:.1f}%" if off else "–"
        line = f"| {s} | {w} | {off} | {fl} | {both} | {p} | {r} |"
        if ranking is not None:
            a = auc(ranking.get(s, []))
            line += f" {a:.2f} |" if a is not None else " – |"
        lines.append(line)
    return "\n".join(lines)


def main(argv):
    write, l2, paths = None, 10.0, []
    i = 0
    while i < len(argv):
        if argv[i] == "--write":
            write = argv[i + 1]
            i += 2
        elif argv[i] == "--l2":
            l2 = float(argv[i + 1])
            i += 2
        else:
            paths.append(argv[i])
            i += 1
    names, rows = read(paths)
    files = {}
    for s, f, _, _ in rows:
        files.setdefault(s, [])
        if f not in files[s]:
            files[s].append(f)
    fold_of = {f: n % 2 for s in files for n, f in enumerate(sorted(files[s]))}
    total, ranking = {}, {}
    for k in (0, 1):
        train = [r for r in rows if fold_of[r[1]] != k]
        test = [r for r in rows if fold_of[r[1]] == k]
        beta = fit(train, l2)
        thr = best_threshold(train, beta)
        for s, c in counts(test, beta, thr).items():
            t = total.setdefault(s, [0, 0, 0, 0])
            for j in range(4):
                t[j] += c[j]
        for s, _, y, x in test:
            ranking.setdefault(s, []).append((score(beta, x), y))
    print("Out of sample (2-fold by file):\n")
    print(table(total, ranking))
    beta = fit(rows, l2)
    thr = best_threshold(rows, beta)
    print(f"\nIn sample (all files), threshold {thr:.2f}:\n")
    print(table(counts(rows, beta, thr)))
    print("\nweights: bias %.4f; " % beta[0] + ", ".join(f"{n} {b:.4f}" for n, b in zip(names, beta[1:])))
    if write:
        with open(write, "w") as f:
            f.write("# The \"check this word\" flag (apps/pipeline/src/timing_flags.cpp, docs/accuracy.md, Flags).\n"
                    "# score = 1 / (1 + exp(-(bias + sum of weight * evidence))); a word is flagged when\n"
                    "# score >= threshold. Fitted by bench/fit_flags.py on `speaku2 eval --flag-evidence` of\n"
                    "# the dev sets (lj_ without lj_LJ001-0026, mfa_, praatio_) and synth; see\n"
                    "# bench/flag_accuracy.sh. The evidence is described in timing_flags.cpp.\n")
            f.write(f"bias\t{beta[0]:.4f}\nthreshold\t{thr:.2f}\n")
            for n, b in zip(names, beta[1:]):
                f.write(f"weight\t{n}\t{b:.4f}\n")


if __name__ == "__main__":
    main(sys.argv[1:])
