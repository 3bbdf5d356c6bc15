#!/usr/bin/env bash
# The editor in a real browser: speaku2 edit serves test_audio/LJ001-0001 and Playwright
# (npm playwright-core, installed into tools/ by scripts/setup.sh test) drives Debian's chromium
# headless through editor_browser.mjs: the page is drawn (pixel checks of the waveform and the
# 3D head), a word boundary is dragged, undone and redone, Save writes the corrections file and
# the re-aligned outputs, the recovery file comes and goes, and a request without the token is
# refused. It takes the README's screenshot (docs/images/editor.png with
# SPEAKU2_UPDATE_SCREENSHOT=1).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"
need node "Debian package nodejs"
need chromium "Debian package chromium"
[ -d "$root/tools/node_modules/playwright-core" ] ||
  fail "npm package playwright-core is not installed in tools/; run: bash scripts/setup.sh test"

take="$root/test_audio/LJ001-0001"
"$speaku2" edit "$take.wav" --script "$take.txt" -o "$tmp/out" --port 0 --aligner energy >"$tmp/server.out" 2>"$tmp/server.err" &
server=$!
trap 'kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; rm -rf "$tmp"' EXIT
url=""
for _ in $(seq 1 600); do
  url="$(grep -o 'http://127.0.0.1:[0-9]*/[0-9a-f]*/' "$tmp/server.out" || true)"
  [ -n "$url" ] && break
  kill -0 "$server" 2>/dev/null || { cat "$tmp/server.err" >&2; fail "speaku2 edit exited before serving"; }
  sleep 0.1
done
[ -n "$url" ] || fail "speaku2 edit printed no URL within 60 s"

shot="$tmp/editor.png"
node "$root/tests/clients/editor_browser.mjs" "$url" "$tmp/out" "$shot" || fail "the browser checks failed (above)"
if [ "${SPEAKU2_UPDATE_SCREENSHOT:-0}" = 1 ]; then
  mkdir -p "$root/docs/images"
  cp "$shot" "$root/docs/images/editor.png"
  echo "editor-browser: wrote docs/images/editor.png"
fi
echo "editor-browser: OK"
