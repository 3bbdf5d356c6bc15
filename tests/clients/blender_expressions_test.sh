#!/usr/bin/env bash
# The demo head's expressions in Debian's Blender (tests/clients/blender_expressions_check.py):
# its .glb, imported with Blender's glTF importer, moves the brows measurably for happy, sad and
# interrogative and closes each eye on its blink, first posed by shape-key weights, then played
# from the animation a sync of a script marked up with {happy}, {sad}, {interrogative} keyed.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need blender "Debian package blender"

check_head() {  # GLB LOG [--frames FILE]
  local glb="$1" log="$2"
  shift 2
  blender -b --factory-startup --python-exit-code 1 --python "$root/tests/clients/blender_expressions_check.py" \
    -- "$glb" "$@" >"$log" 2>&1 || {
    grep -E "blender_expressions|Error|Traceback" "$log" | head -40 >&2
    fail "Blender expression check failed (log above)"
  }
  grep "blender_expressions" "$log"
  grep -q "blender_expressions: OK" "$log" || fail "no OK from Blender"
}

# 1. The head alone, posed by a table of weights.
sync_clip "$tmp/head" --format glb
check_head "$tmp/head/LJ001-0002.glb" "$tmp/blender.log"

# 2. End to end: a script marked up with emotions, synced with blinks on; the poses are the
#    head's own animation inside each emotion's words, and a blink where the layer keyed one.
mkdir -p "$tmp/marked"
printf '%s\n' "Printing, in the only sense {happy} with which we are at present concerned, {sad} differs" \
  "from most if not from all {interrogative} the arts and crafts represented in the Exhibition" \
  >"$tmp/marked/take.txt"
"$speaku2" sync "$root/test_audio/LJ001-0001.wav" --script "$tmp/marked/take.txt" --aligner energy \
  --question-cue off -q --format glb,json,words -o "$tmp/marked" >/dev/null || fail "marked-up sync exited with $?"
python3 - "$tmp/marked/LJ001-0001.keys.json" "$tmp/marked/LJ001-0001.words.tsv" >"$tmp/marked/frames.json" <<'PY' ||
import json, sys
keys = json.load(open(sys.argv[1]))
fps = keys["fps"]
words = [l.rstrip("\n").split("\t") for l in open(sys.argv[2]) if l.strip() and not l.startswith("#")]
words = [(float(w[0]), float(w[1]), w[2].lower()) for w in words]
# Each emotion holds from its first word's start to its last word's end: sample the middle.
spans = {"neutral": ("printing", "sense"), "happy": ("with", "concerned"),
         "sad": ("differs", "all"), "interrogative": ("arts", "exhibition")}
def start(t): return next(w[0] for w in words if w[2] == t)
def end(t): return next(w[1] for w in words if w[2] == t)
poses = {name: (start(a) + end(b)) / 2 * fps for name, (a, b) in spans.items()}
blink = max(keys["expressions"]["eyeBlinkLeft"], key=lambda k: k[1])
json.dump({"poses": poses, "blink": blink[0]}, sys.stdout)
PY
  fail "could not read the marked-up sync's keys and words"
check_head "$tmp/marked/LJ001-0001.glb" "$tmp/blender-marked.log" --frames "$tmp/marked/frames.json"
echo "blender expressions: OK"
