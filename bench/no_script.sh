#!/usr/bin/env bash
# Lip-sync without a script (docs/accuracy.md, Without a script): every dev set (lj_, mfa_,
# praatio_) and the synthetic set scored by `speaku2 eval` twice, with the sets' scripts and
# with the recognised speech instead (`eval --no-script`, as `sync AUDIO -o OUT` without
# --script). Prints both tables and, per set, the viseme agreement without a script as a share
# of the one with it (the target is at least 90%).
#
#   bash bench/no_script.sh [path/to/speaku2] [data dir, default ../shared/data]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/apps/speaku2}"
data="${2:-$root/../shared/data}"
[ -x "$bin" ] || { echo "no_script: no speaku2 at $bin (build first)" >&2; exit 2; }
[ -d "$data/dev" ] && [ -d "$data/synth" ] || { echo "no_script: no dev/ and synth/ in $data" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
runs=("lj_|--data $data/dev --prefix lj_" "mfa_|--data $data/dev --prefix mfa_"
      "praatio_|--data $data/dev --prefix praatio_" "synth|--data $data/synth")
for r in "${runs[@]}"; do
  set_name=${r%%|*}
  for mode in script no-script; do
    extra=()
    [ "$mode" = no-script ] && extra=(--no-script)
    rc=0
    # shellcheck disable=SC2086
    "$bin" eval -q ${r#*|} "${extra[@]}" > "$tmp/$set_name.$mode.md" || rc=$?
    [ "$rc" -eq 0 ] || [ "$rc" -eq 4 ] || { echo "no_script: eval $set_name $mode failed ($rc)" >&2; exit 1; }
  done
done
for mode in script no-script; do
  echo "With $( [ "$mode" = script ] && echo "the scripts" || echo "the recognised speech (--no-script)"):"
  echo
  first=1
  for r in "${runs[@]}"; do
    f="$tmp/${r%%|*}.$mode.md"
    if [ "$first" -eq 1 ]; then head -2 "$f"; first=0; fi
    tail -n +3 "$f"
  done
  echo
done
echo "| set | viseme agreement with scripts | without | without / with |"
echo "|---|---|---|---|"
for r in "${runs[@]}"; do
  s=${r%%|*}
  with=$(tail -1 "$tmp/$s.script.md" | awk -F'|' '{gsub(/[ %]/, "", $14); print $14}')
  without=$(tail -1 "$tmp/$s.no-script.md" | awk -F'|' '{gsub(/[ %]/, "", $14); print $14}')
  awk -v s="$s" -v a="$with" -v b="$without" 'BEGIN { printf "| %s | %.1f%% | %.1f%% | %.1f%% |\n", s, a, b, 100 * b / a }'
done
echo
echo "(commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown))"
