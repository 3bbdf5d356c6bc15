#!/usr/bin/env python3
"""Refreshes the examples in docs/formats.md from a real run.

Usage: python3 tools/update_format_examples.py PATH/TO/speaku2

Runs `speaku2 sync test_audio/demo.wav --script test_audio/demo.txt --format all` into
out/format-examples/ and rewrites, in docs/formats.md, the code block after every line
`<!-- example: SPEC -->`, where SPEC is `FILE FIRST LAST` (lines FIRST..LAST-1, 0-based, of
out/format-examples/FILE; a negative LAST counts from the end) or one of the named extracts
below. Review the diff before committing.
"""
import json
import os
import re
import struct
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "out", "format-examples")
DOC = os.path.join(ROOT, "docs", "formats.md")


def lines(name, first, last):
    text = open(os.path.join(OUT, name), encoding="utf-8").read().split("\n")
    if text and text[-1] == "":
        text.pop()
    return text[first:last]


def glb_json():
    b = open(os.path.join(OUT, "demo.glb"), "rb").read()
    n = struct.unpack_from("<I", b, 12)[0]
    j = json.loads(b[20:20 + n])
    mesh = j["meshes"][0]
    prim = mesh["primitives"][0]
    parts = ", ".join(p["extras"]["part"] for p in mesh["primitives"][1:])
    return [
        "{",
        '  "asset": %s,' % json.dumps(j["asset"]),
        '  "scene": 0, "scenes": %s,' % json.dumps(j["scenes"]),
        '  "nodes": %s,' % json.dumps(j["nodes"]),
        '  "meshes": [{"name": "%s", "weights": [%d zeros],' % (mesh["name"], len(mesh["weights"])),
        '              "extras": {"targetNames": %s},' % json.dumps(mesh["extras"]["targetNames"]),
        '              "primitives": [{"attributes": %s, "indices": %d, "material": 0, "mode": 4,'
        % (json.dumps(prim["attributes"]), prim["indices"]),
        '                              "targets": [%d x {"POSITION": …, "NORMAL": …}], "extras": %s},'
        % (len(prim["targets"]), json.dumps(prim["extras"])),
        "                             … %s]}]," % parts,
        '  "animations": %s,' % json.dumps(j["animations"]),
        '  "accessors": [%d, %d of them sparse], "bufferViews": [%d], "buffers": %s,'
        % (len(j["accessors"]), sum("sparse" in a for a in j["accessors"]), len(j["bufferViews"]),
           json.dumps(j["buffers"])),
        '  "materials": %s' % json.dumps(j["materials"]),
        "}",
        "(%d bytes in all)" % len(b),
    ]


def arkit_columns():
    rows = lines("demo.arkit.csv", 0, 4)
    return [",".join(r.split(",")[16:24]) for r in rows]


def arkit_frame():
    d = json.load(open(os.path.join(OUT, "demo.arkit.json")))
    f = d["frames"][1]
    return ['{"fps": %s, "names": [52 names],' % d["fps"], ' "frames": [ …,',
            '  {"frame": %d, "time": %s, "weights": %s, … 28 more]}, … %d frames]}'
            % (f["frame"], f["time"], json.dumps(f["weights"][:24])[:-1], len(d["frames"]))]


def keys_json():
    d = json.load(open(os.path.join(OUT, "demo.keys.json")))
    head = {k: d[k] for k in ["format", "version", "fps", "blendshape", "schema", "strategy", "frames"]}
    return [json.dumps(head)[:-1] + ",",
            ' "targets": {"MPB": %s, …], "N": …, …},' % json.dumps(d["targets"]["MPB"][:6])[:-1],
            ' "groups": {%s, …}}' % ", ".join('"%s": "%s"' % kv for kv in list(d["groups"].items())[:3])]


def mel():
    text = lines("demo.mel", 0, 10 ** 6)
    first_key = next(i for i, l in enumerate(text) if "setKeyframe" in l)
    unit = next(l for l in text if "currentUnit" in l)
    return text[:5] + ["  …", unit, text[first_key - 1]] + text[first_key:first_key + 3] + ["  …"]


def blender():
    text = lines("demo.blender.py", 0, 10 ** 6)
    data = next(i for i, l in enumerate(text) if l.startswith("DATA = "))
    return text[:data] + [text[data][:150] + " …"]


def rhubarb_tsv():
    text = lines("demo.rhubarb.tsv", 0, 10 ** 6)
    return text[:8] + ["…"] + text[-2:]


NAMED = {"glb-json": glb_json, "arkit-columns": arkit_columns, "arkit-frame": arkit_frame,
         "keys-json": keys_json, "mel": mel, "blender": blender, "rhubarb-tsv": rhubarb_tsv}


def extract(spec):
    parts = spec.split()
    if parts[0] in NAMED:
        return NAMED[parts[0]]()
    name, first, last = parts[0], int(parts[1]), int(parts[2])
    body = lines(name, first, last)
    return body + (["…"] if last < len(lines(name, 0, 10 ** 6)) and last >= 0 else [])


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    os.makedirs(OUT, exist_ok=True)
    subprocess.run([sys.argv[1], "sync", "test_audio/demo.wav", "--script", "test_audio/demo.txt",
                    "--format", "all", "-q", "-o", OUT], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    doc = open(DOC, encoding="utf-8").read().split("\n")
    out, i = [], 0
    while i < len(doc):
        out.append(doc[i])
        m = re.match(r"<!-- example: (.*) -->$", doc[i])
        i += 1
        if not m:
            continue
        if i >= len(doc) or not doc[i].startswith("```"):
            sys.exit("docs/formats.md line %d: an example marker must be followed by a code block" % i)
        out.append(doc[i])  # opening fence (keeps its language)
        i += 1
        while i < len(doc) and doc[i] != "```":
            i += 1
        out.extend(extract(m.group(1)))
        out.append("```")
        i += 1
    open(DOC, "w", encoding="utf-8").write("\n".join(out))
    print("updated", DOC)


if __name__ == "__main__":
    main()
