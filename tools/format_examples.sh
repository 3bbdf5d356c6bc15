#!/usr/bin/env bash
# Regenerates the examples in docs/formats.md: runs `speaku2 sync --format all` on the README's
# demo recording (test_audio/demo.wav) and prints the start of every file as Markdown.
# Usage: bash tools/format_examples.sh PATH/TO/speaku2 [OUTDIR]   (paste the output by hand)
set -euo pipefail
speaku2="${1:?usage: $0 PATH/TO/speaku2 [OUTDIR]}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${2:-$root/out/format-examples}"
mkdir -p "$out"
(cd "$root" && "$speaku2" sync test_audio/demo.wav --script test_audio/demo.txt --format all -q -o "$out") >/dev/null
for f in "$out"/demo.*; do
  name="$(basename "$f")"
  echo "### $name ($(wc -c <"$f") bytes)"
  echo '```'
  case "$name" in
    *.glb) node -e 'const b=require("fs").readFileSync(process.argv[1]);const n=b.readUInt32LE(12);
      const j=JSON.parse(b.subarray(20,20+n));for(const k of ["accessors","bufferViews"])j[k]=`[${j[k].length} items]`;
      for(const m of j.meshes)for(const p of m.primitives)p.targets=`[${p.targets.length} targets]`;
      console.log(JSON.stringify(j,null,1).slice(0,2500))' "$f" ;;
    *.blender.py) sed -n '1,25p' "$f" | cut -c1-160 ;;
    *.arkit.csv) head -4 "$f" | cut -c1-200 ;;
    *.arkit.json) head -5 "$f" | cut -c1-200 ;;
    *) head -24 "$f" ;;
  esac
  echo '```'
done
