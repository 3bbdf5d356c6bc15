#!/usr/bin/env bash
# How often the acoustic aligner keeps the reading that was said (docs/g2p.md, Spoken variants):
# festival's voices say each line of the table below in one of its readings; `speaku2 sync`
# aligns the take with the line's script as typed; the take counts as right when the chart's
# words are the words said. Prints one line per take and a summary by the reading said (the
# script's first reading, or another).
#
#   bash bench/readings_choice.sh [path/to/speaku2]
#
# Needs festival and its voices kal_diphone, ked_diphone and cmu_us_slt_arctic_hts (apt-get
# install festival festvox-kallpc16k festvox-kdlpc16k festvox-us-slt-hts) and sox.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/apps/speaku2}"
[ -x "$bin" ] || { echo "readings_choice: no speaku2 at $bin (build first)" >&2; exit 2; }
command -v text2wave >/dev/null && command -v sox >/dev/null ||
  { echo "readings_choice: needs festival and sox (apt-get install festival festvox-kallpc16k festvox-kdlpc16k festvox-us-slt-hts sox)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# SCRIPT<TAB>WHICH<TAB>SAID: WHICH is "first" when SAID is the script's first reading.
lines=$(cat <<'TABLE'
In 2024, Dr. Smith left.	first	In twenty twenty four, doctor Smith left.
In 2024, Dr. Smith left.	other	In two thousand twenty four, doctor Smith left.
Smith lives on Elm Dr.	other	Smith lives on Elm drive.
Call 911 right now.	first	Call nine hundred eleven right now.
Call 911 right now.	other	Call nine one one right now.
Meet me in room 101.	other	Meet me in room one oh one.
Dial 5551234 tonight.	first	Dial five five five one two three four tonight.
It weighs 3.5 kg.	first	It weighs three point five kilograms.
It weighs 3.5 kg.	other	It weighs three point five kilos.
We drove 60 mph all day.	first	We drove sixty miles per hour all day.
The 5-kg bag is heavy.	first	The five kilogram bag is heavy.
The 5-kg bag is heavy.	other	The five kilo bag is heavy.
Louis XIV was king.	first	Louis the fourteenth was king.
Rocky II was better.	first	Rocky the second was better.
Rocky II was better.	other	Rocky two was better.
Chapter IV begins here.	first	Chapter four begins here.
Give him an IV now.	other	Give him an I V now.
Salt & pepper, please.	first	Salt and pepper, please.
Salt & pepper, please.	other	Salt ampersand pepper, please.
It costs $2.50 today.	first	It costs two dollars and fifty cents today.
It costs $2.50 today.	other	It costs two fifty today.
See you at 3:45.	first	See you at three forty five.
See you at 3:45.	other	See you at quarter to four.
We met on July 4.	first	We met on July fourth.
We met on July 4.	other	We met on July the fourth.
Add 1/2 cup of milk.	first	Add one half cup of milk.
Add 1/2 cup of milk.	other	Add a half cup of milk.
Use 3/4 of it.	first	Use three quarters of it.
Use 3/4 of it.	other	Use three fourths of it.
We are open 24/7.	first	We are open twenty four seven.
The score was 3-2 at half time.	first	The score was three to two at half time.
The score was 3-2 at half time.	other	The score was three two at half time.
The war lasted 1939-1945.	first	The war lasted nineteen thirty nine to nineteen forty five.
Call 555-1234 after six.	first	Call five five five one two three four after six.
TABLE
)

words() {  # lower-case words, no punctuation, one line
  tr 'A-Z' 'a-z' | tr -c "a-z'\n" ' ' | tr -s ' ' | sed -E 's/^ //; s/ $//'
}

declare -A right total
n=0
for voice in kal_diphone ked_diphone cmu_us_slt_arctic_hts; do
  while IFS=$'\t' read -r script which said; do
    n=$((n + 1))
    printf '%s\n' "$script" > "$tmp/t$n.txt"
    printf '%s\n' "$said" > "$tmp/said.txt"
    text2wave -eval "(voice_$voice)" "$tmp/said.txt" -o "$tmp/raw.wav" 2>/dev/null
    sox "$tmp/raw.wav" -r 16000 -b 16 -c 1 "$tmp/t$n.wav"
    got="(failed)"
    if "$bin" sync "$tmp/t$n.wav" --script "$tmp/t$n.txt" -o "$tmp/out" --format words -q 2>/dev/null >/dev/null; then
      got=$(cut -f3 "$tmp/out/t$n.words.tsv" | tr '\n' ' ' | words)
    fi
    want=$(words <<< "$said")
    ok=no
    [ "$got" = "$want" ] && ok=yes
    key="$which"
    total[$key]=$(( ${total[$key]:-0} + 1 ))
    [ $ok = yes ] && right[$key]=$(( ${right[$key]:-0} + 1 ))
    printf '%s\t%s\t%s\t%s\t%s\n' "$ok" "$voice" "$which" "$want" "$got"
  done <<< "$lines"
done
echo
rev="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
echo "Readings kept as said (bench/readings_choice.sh, commit $rev, $(date -u +%Y-%m-%d)):"
for key in first other; do
  echo "  said in the script's $key reading: ${right[$key]:-0} of ${total[$key]:-0} takes right"
done
