#!/usr/bin/env bash
# `speaku2 sync --format`: the default set, `all`, a list, names after the audio (or --name),
# and the errors for an unknown format (exit 2) and a missing --rig (exit 1), both before any
# file is written.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh" "$1"

sync_clip "$tmp/default"
(cd "$tmp/default" && ls LJ001-0002.* | sort) >"$tmp/default.txt"
printf '%s\n' LJ001-0002.chart.txt LJ001-0002.keys.json LJ001-0002.mel LJ001-0002.phones.tsv \
  LJ001-0002.words.tsv | diff -u - "$tmp/default.txt" || fail "default formats differ"

sync_clip "$tmp/all" --format all
expected="$(printf '%s\n' anim arkit.csv arkit.json blender.py chart.json chart.txt dat glb keys.json labels.txt \
  mel phones.tsv rhubarb.json rhubarb.tsv TextGrid words.tsv | sed 's/^/LJ001-0002./' | LC_ALL=C sort)"
(cd "$tmp/all" && ls LJ001-0002.* | LC_ALL=C sort) | diff -u <(echo "$expected") - || fail "--format all files differ"
# stdout lists the files written, one per line.
[ "$(wc -l <"$tmp/all/written.txt")" -eq 16 ] || fail "sync printed $(wc -l <"$tmp/all/written.txt") paths, expected 16"
head -c 4 "$tmp/all/LJ001-0002.glb" | grep -q glTF || fail "glb has no glTF magic"
head -1 "$tmp/all/LJ001-0002.dat" | grep -qx MohoSwitch1 || fail "dat header"

sync_clip "$tmp/list" --format "rhubarb-tsv, dat" --name take2
(cd "$tmp/list" && ls | grep -v written.txt | LC_ALL=C sort | tr '\n' ' ') | grep -qx "take2.dat take2.rhubarb.tsv " ||
  fail "--format list with --name wrote: $(ls "$tmp/list")"

mkdir -p "$tmp/bad"
set +e
"$speaku2" sync "$clip.wav" --script "$clip.txt" -q -o "$tmp/bad" --format json,fbx 2>"$tmp/bad.err"
code=$?
"$speaku2" sync "$clip.wav" --script "$clip.txt" -q -o "$tmp/bad" --format glb --rig "$tmp/none.glb" 2>"$tmp/rig.err"
rigcode=$?
set -e
[ "$code" -eq 2 ] || fail "unknown format: exit $code, expected 2"
grep -q "unknown format 'fbx'" "$tmp/bad.err" || fail "message: $(cat "$tmp/bad.err")"
grep -q "rhubarb-json" "$tmp/bad.err" || fail "message does not list the valid formats"
[ "$rigcode" -eq 1 ] || fail "missing rig: exit $rigcode, expected 1"
grep -q "none.glb" "$tmp/rig.err" || fail "message does not name the rig: $(cat "$tmp/rig.err")"
[ -z "$(ls -A "$tmp/bad")" ] || fail "files written despite the error: $(ls "$tmp/bad")"
echo "sync --format: OK"
