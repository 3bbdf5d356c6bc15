#!/usr/bin/env bash
# The Blender add-on in Debian's Blender 3.4: `speaku2 blender-addon` writes the zip, Blender
# installs and enables it, and tests/clients/blender_addon_check.py drives the panel's buttons on
# the demo head (imported from `sync --format glb`), an ARKit rig, a rig with the thesis' names
# and one with nothing matching, and checks the keys, the sound, the frame range, a second run,
# the .blender.py's curves, corrections and the error messages.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need blender "Debian package blender"

"$speaku2" blender-addon -o "$tmp" >"$tmp/zip.txt" || fail "speaku2 blender-addon exited with $?"
zip="$(cat "$tmp/zip.txt")"
[ "$zip" = "$tmp/speaku2_addon.zip" ] || fail "blender-addon printed '$zip', not $tmp/speaku2_addon.zip"
python3 -c "import sys, zipfile; n = zipfile.ZipFile(sys.argv[1]).namelist(); sys.exit(0 if 'speaku2_addon/__init__.py' in n and 'speaku2_addon/data/schemas/sixteen.tsv' in n else 1)" "$zip" ||
  fail "$zip lacks speaku2_addon/__init__.py or its data"
# A folder that does not exist is refused (exit 1) with its name.
if "$speaku2" blender-addon -o "$tmp/missing" 2>"$tmp/err.txt"; then fail "blender-addon wrote into a missing folder"; fi
grep -q "missing is not a folder" "$tmp/err.txt" || fail "blender-addon's message: $(cat "$tmp/err.txt")"

sync_clip "$tmp/head" --format glb
# The add-on is installed into a scratch user folder, not the user's own Blender settings.
mkdir -p "$tmp/scripts" "$tmp/config"
BLENDER_USER_SCRIPTS="$tmp/scripts" BLENDER_USER_CONFIG="$tmp/config" \
  blender -b --factory-startup --python-exit-code 1 --python "$root/tests/clients/blender_addon_check.py" \
  -- "$speaku2" "$zip" "$tmp/head/LJ001-0002.glb" "$clip" "$tmp" >"$tmp/blender.log" 2>&1 || {
  grep -E "blender_addon_check|Error|Traceback|line [0-9]" "$tmp/blender.log" | head -40 >&2
  fail "the add-on check failed in Blender (log above)"
}
grep "blender_addon_check" "$tmp/blender.log"
grep -q "blender_addon_check: OK" "$tmp/blender.log" || fail "no OK from Blender"
echo "blender_addon: OK"
