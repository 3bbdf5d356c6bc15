#!/usr/bin/env bash
# The demo head's expressions in Debian's Blender: its .glb, imported with Blender's glTF
# importer and posed by shape-key weights, moves the brows measurably for happy-, sad- and
# interrogative-like poses and closes each eye on its blink (tests/clients/blender_expressions_check.py).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need blender "Debian package blender"

sync_clip "$tmp/head" --format glb
blender -b --factory-startup --python-exit-code 1 --python "$root/tests/clients/blender_expressions_check.py" \
  -- "$tmp/head/LJ001-0002.glb" >"$tmp/blender.log" 2>&1 || {
  grep -E "blender_expressions|Error|Traceback" "$tmp/blender.log" | head -40 >&2
  fail "Blender expression check failed (log above)"
}
grep "blender_expressions" "$tmp/blender.log"
grep -q "blender_expressions: OK" "$tmp/blender.log" || fail "no OK from Blender"
echo "blender expressions: OK"
