#!/usr/bin/env bash
# The add-on in a real Blender window (Debian's Blender 3.4 under Xvfb): "Lip-sync Selected" as
# the button runs it, the modal operator with its timer, speaku2 in the background with its
# progress read from its bar and shown in the status bar; the head is keyed when it ends
# (tests/clients/blender_addon_window.py). The same script takes docs/blender.md's screenshot:
#   bash tests/clients/blender_addon_window_test.sh build/apps/speaku2 docs/images/blender-panel.png
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need blender "Debian package blender"
need xvfb-run "Debian package xvfb"
shot="${2:-$tmp/panel.png}"

"$speaku2" blender-addon -o "$tmp" >/dev/null || fail "speaku2 blender-addon exited with $?"
# The README demo's recording on the demo head: long enough (9.7 s) for progress to show.
"$speaku2" sync "$root/test_audio/demo.wav" --script "$root/test_audio/demo.txt" --format glb -q \
  -o "$tmp/head" >/dev/null || fail "speaku2 sync --format glb exited with $?"
mkdir -p "$tmp/scripts" "$tmp/config"
BLENDER_USER_SCRIPTS="$tmp/scripts" BLENDER_USER_CONFIG="$tmp/config" \
  xvfb-run -a -s "-screen 0 1600x1000x24" timeout 600 blender --factory-startup --enable-event-simulate \
  --python "$root/tests/clients/blender_addon_window.py" -- "$speaku2" "$tmp/speaku2_addon.zip" \
  "$tmp/head/demo.glb" "$root/test_audio/demo" "$tmp/takes" "$shot" >"$tmp/blender.log" 2>&1 || {
  grep -E "blender_addon_window|Error|Traceback|line [0-9]" "$tmp/blender.log" | head -40 >&2
  fail "the add-on's window check failed in Blender (log above)"
}
grep "blender_addon_window" "$tmp/blender.log" | cut -c1-300
grep -q "blender_addon_window: OK" "$tmp/blender.log" || fail "no OK from Blender"
[ -s "$shot" ] || fail "no screenshot at $shot"
echo "blender_addon_window: OK"
