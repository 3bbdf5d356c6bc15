#!/usr/bin/env bash
# Every .glb Speak U2 writes passes the Khronos glTF validator (npm gltf-validator, installed
# into tools/ by scripts/setup.sh test) with zero errors: the 16-group demo head, the 10-group
# head through a map, and a user's rig (--rig) re-animated.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need node "Debian package nodejs"
[ -d "$root/tools/node_modules/gltf-validator" ] ||
  fail "npm package gltf-validator is not installed in tools/; run: bash scripts/setup.sh test"

sync_clip "$tmp/sixteen" --format glb
sync_clip "$tmp/ten" --format glb --schema ten --map ten-viseme1
# The 16-group head just written serves as "the user's rig": its targets have the 16-group names.
cp "$tmp/sixteen/LJ001-0002.glb" "$tmp/rig.glb"
sync_clip "$tmp/rig" --format glb --rig "$tmp/rig.glb"
files=("$tmp/sixteen/LJ001-0002.glb" "$tmp/ten/LJ001-0002.glb" "$tmp/rig/LJ001-0002.glb")
node "$root/tools/validate_gltf.mjs" "${files[@]}" | tee "$tmp/report.txt" ||
  fail "the validator reported errors (above)"
[ "$(grep -c ': 0 errors,' "$tmp/report.txt")" -eq 3 ] || fail "not every file has 0 errors"
[ "$(grep -c 'morph targets: yes' "$tmp/report.txt")" -eq 3 ] || fail "a file lost its morph targets"
grep -q "sixteen/LJ001-0002.glb: .* 1 animations" "$tmp/report.txt" || fail "demo head: expected 1 animation"
# That rig already has a "speaku2 lip sync" (the last take's): it is replaced, not doubled.
grep -q "rig/LJ001-0002.glb: .* 1 animations" "$tmp/report.txt" || fail "rig: expected our animation replaced, not a second one"
echo "gltf-validator: OK"
