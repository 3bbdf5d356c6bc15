#!/usr/bin/env python3
"""Fast synthetic takes with exact times, for bench/fast_speech.sh.

Speaks each sentence with Debian's synthesizers (festival 2.5: kal_diphone, ked_diphone,
slt_hts; flite 2.2: slt, rms, awb, kal16) at duration stretches that make fast speech, and
writes the eval layout (NAME.wav 16 kHz mono, NAME.txt, NAME.words.tsv, NAME.phones.tsv) from
the synthesizer's own segment times, as /work/shared/data/synth was made. Only takes whose rate
over the speech (first word's start to last word's end) is within --min-wpm..--max-wpm are
kept; index.tsv lists every take with its rate.

festival gives word and segment times from its utterance (SylStructure). flite prints segment
end times (-psdur) but no words: each word's phones come from flite's own t2p, and a take whose
concatenated word phones differ from the segments it spoke is skipped (reported on stderr).

Usage: fast_takes.py OUT_DIR [--stretch 0.5,0.6] [--min-wpm 200] [--max-wpm 300]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

SENTENCES = [
    "Peter Piper picked a peck of pickled peppers.",
    "She sells seashells by the seashore.",
    "Bob bought a big blue balloon for the baby.",
    "The quick brown fox jumps over the lazy dog.",
    "My mom made marvelous lemon muffins, maybe more than a million.",
    "I'm going to have to ask you to move a bit faster, okay?",
    "Thank you very much for your patience; we really appreciate it.",
    "Maybe we should meet at the embassy at about eight in the evening.",
    "We were walking when the weather went wild.",
    "Why would anyone bring a broom to a ballroom?",
    "The museum opens at nine, but the map shop opens at ten.",
    "Fresh fish, fried potatoes, and vinegar, if you please.",
]

FESTIVAL_VOICES = ["kal_diphone", "ked_diphone", "cmu_us_slt_arctic_hts"]
FLITE_VOICES = ["slt", "rms", "awb", "kal16"]
ESPEAK_VOICES = ["en-us", "en-us+f2", "en-gb-x-rp"]
# The synthesizers' phone names to the CMUdict ARPAbet the labels use (as in the synth set).
PHONE_MAP = {"pau": "sil", "ax": "AH", "axr": "ER", "ix": "IH", "el": "L", "em": "M",
             "en": "N", "nx": "N", "dx": "T", "h#": "sil", "brth": "sil"}


def arpabet(p):
    p = re.sub(r"\d", "", p)
    return PHONE_MAP.get(p, p.upper())


def token(word):
    return re.sub(r"[^a-z']", "", word.lower())


def festival_take(voice, stretch, text, wav):
    scm = f"""
(voice_{voice})
(Parameter.set 'Duration_Stretch {stretch})
(set! utt (SynthText "{text}"))
(utt.save.wave utt "{wav}" 'riff)
(mapcar (lambda (s) (format t "S\\t%s\\t%s\\t%s\\n" (item.feat s 'segment_start) (item.feat s 'end) (item.name s))) (utt.relation.items utt 'Segment))
(mapcar (lambda (w) (format t "W\\t%s\\t%s\\t%s\\n" (item.feat w "R:SylStructure.daughter1.daughter1.segment_start") (item.feat w "R:SylStructure.daughtern.daughtern.end") (item.name w))) (utt.relation.items utt 'Word))
"""
    with tempfile.NamedTemporaryFile("w", suffix=".scm", delete=False) as f:
        f.write(scm)
    try:
        out = subprocess.run(["festival", "-b", f.name], capture_output=True, text=True, check=True).stdout
    finally:
        os.unlink(f.name)
    segs, words = [], []
    for line in out.splitlines():
        parts = line.split("\t")
        if len(parts) != 4:
            continue
        row = (float(parts[1]), float(parts[2]), parts[3])
        (segs if parts[0] == "S" else words).append(row)
    return segs, [(s, e, token(w)) for s, e, w in words]


def flite_take(voice, stretch, text, wav):
    out = subprocess.run(["flite", "-voice", voice, "--setf", f"duration_stretch={stretch}", "-psdur",
                          "-t", text, "-o", wav], capture_output=True, text=True, check=True).stdout
    segs, start = [], 0.0
    for item in out.split():
        name, end = item.rsplit(":", 1)
        segs.append((start, float(end), name))
        start = float(end)
    spoken = [s for s in segs if s[2] != "pau"]
    words, k = [], 0
    for w in text.split():
        t2p = subprocess.run(["t2p", w], capture_output=True, text=True, check=True).stdout.split()
        phones = [re.sub(r"\d", "", p) for p in t2p if p != "pau"]
        got = [s[2] for s in spoken[k:k + len(phones)]]
        if got != phones:
            return segs, None
        words.append((spoken[k][0], spoken[k + len(phones) - 1][1], token(w)))
        k += len(phones)
    return segs, words if k == len(spoken) else None


def espeak_take(helper, voice, wpm, text, wav):
    words_tsv = wav + ".words"
    subprocess.run([helper, voice, str(wpm), text, wav, words_tsv], check=True)
    with open(words_tsv) as f:
        rows = [line.rstrip("\n").split("\t") for line in f if line.strip()]
    os.unlink(words_tsv)
    words = [(float(a), float(b), w) for a, b, w in rows]
    return [], words if len(words) == len(text.split()) else None


def resample16k(wav):
    rate = subprocess.run(["soxi", "-r", wav], capture_output=True, text=True, check=True).stdout.strip()
    if rate != "16000":
        tmp = wav + ".16k.wav"
        subprocess.run(["sox", wav, "-r", "16000", "-c", "1", "-b", "16", tmp], check=True)
        os.replace(tmp, wav)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--stretch", default="0.5,0.6")
    ap.add_argument("--espeak-rates", default="200,250,300",
                    help="eSpeak NG rates (its words per minute); needs --espeak-helper")
    ap.add_argument("--espeak-helper", help="bench/espeak_times.c, compiled")
    ap.add_argument("--min-wpm", type=float, default=200)
    ap.add_argument("--max-wpm", type=float, default=300)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    index = ["name\tengine\tvoice\tstretch\twords\tspeech_s\twpm\tkept"]
    runs = [(engine, voice, float(s)) for s in args.stretch.split(",") if s
            for engine, voices in (("festival", FESTIVAL_VOICES), ("flite", FLITE_VOICES)) for voice in voices]
    if args.espeak_helper:
        runs += [("espeak", voice, int(r)) for r in args.espeak_rates.split(",") for voice in ESPEAK_VOICES]
    for engine, voice, stretch in runs:
        short = voice.replace("cmu_us_", "").replace("_arctic", "").replace("+", "")
        for n, text in enumerate(SENTENCES, 1):
            rate = f"w{stretch}" if engine == "espeak" else f"x{int(round(stretch * 100))}"
            name = f"fast-{engine}-{short}-{rate}_s{n:02d}"
            wav = os.path.join(args.out, name + ".wav")
            if engine == "espeak":
                segs, words = espeak_take(args.espeak_helper, voice, stretch, text, wav)
            else:
                take = festival_take if engine == "festival" else flite_take
                segs, words = take(voice, stretch, text, wav)
            if not words:
                print(f"fast_takes: {name}: the words it spoke do not match the script's words; skipped",
                      file=sys.stderr)
                os.unlink(wav)
                continue
            speech = words[-1][1] - words[0][0]
            wpm = 60.0 * len(words) / speech
            kept = args.min_wpm <= wpm <= args.max_wpm
            index.append(f"{name}\t{engine}\t{short}\t{stretch}\t{len(words)}\t{speech:.3f}\t{wpm:.0f}\t{int(kept)}")
            if not kept:
                os.unlink(wav)
                continue
            resample16k(wav)
            with open(os.path.join(args.out, name + ".txt"), "w") as f:
                f.write(text + "\n")
            with open(os.path.join(args.out, name + ".words.tsv"), "w") as f:
                f.writelines(f"{s:.5f}\t{e:.5f}\t{w}\n" for s, e, w in words)
            if not segs:  # eSpeak NG: word times only
                continue
            with open(os.path.join(args.out, name + ".phones.tsv"), "w") as f:
                f.writelines(f"{s:.5f}\t{e:.5f}\t{arpabet(p)}\n" for s, e, p in segs if e > s)
    with open(os.path.join(args.out, "index.tsv"), "w") as f:
        f.write("\n".join(index) + "\n")


if __name__ == "__main__":
    main()
