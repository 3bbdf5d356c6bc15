#!/usr/bin/env bash
# Speed of the browser editor (docs/editor.md, "Speed"), in Debian's chromium headless through
# playwright-core (what scripts/setup.sh test installs):
#  1. a 10-minute take (test_audio/LJ001-0001..0003 joined 29 times with sox, 615 s) opened with
#     speaku2 edit: time from navigation to the waveform on screen (the page's
#     speaku2-waveform-drawn mark), median of 3 loads; and draw time per frame of the timeline;
#  2. dragging a word boundary: 120 pointer moves, one per display frame, zoomed to 10 s and
#     on the whole take: the timeline's draw time per frame (budget 16.7 ms at 60 Hz);
#  3. Save on a 10 s line (LJ001-0001, 9.7 s, default aligner): seconds from the request to the
#     re-aligned outputs written, median of 5 saves each moving one boundary.
# Usage: bench/editor_speed.sh path/to/speaku2
set -euo pipefail
bin=$(realpath "${1:?usage: editor_speed.sh path/to/speaku2}")
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$tmp"; }
trap cleanup EXIT

clips=()
: >"$tmp/long.txt"
for _ in $(seq 1 29); do
  for c in LJ001-0001 LJ001-0002 LJ001-0003; do
    clips+=("$root/test_audio/$c.wav")
    cat "$root/test_audio/$c.txt" >>"$tmp/long.txt"
    echo >>"$tmp/long.txt"
  done
done
sox "${clips[@]}" "$tmp/long.wav"

serve() {  # serve NAME ARGS...: starts speaku2 edit in this shell (so cleanup can stop it)
  local name=$1
  shift
  "$bin" edit "$@" --port 0 >"$tmp/$name.out" 2>"$tmp/$name.err" &
  pids+=($!)
}
url_of() {  # url_of NAME: waits for the URL that server printed
  for _ in $(seq 1 3000); do
    if grep -q 'http://' "$tmp/$1.out"; then grep -o 'http://127.0.0.1:[0-9]*/[0-9a-f]*/' "$tmp/$1.out"; return; fi
    sleep 0.1
  done
  echo "editor_speed: speaku2 edit did not start: $(cat "$tmp/$1.err")" >&2
  exit 1
}

start=$(date +%s.%N)
serve long "$tmp/long.wav" --script "$tmp/long.txt" -o "$tmp/long-out" --aligner energy
long_url=$(url_of long)
echo "10-minute take aligned (energy) and served in $(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $start }") s"
serve line "$root/test_audio/LJ001-0001.wav" --script "$root/test_audio/LJ001-0001.txt" -o "$tmp/line-out"
line_url=$(url_of line)
node "$root/bench/editor_speed.mjs" "$long_url" "$line_url"
