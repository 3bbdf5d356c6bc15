#!/usr/bin/env bash
# Whole-process speed of `speaku2 align` (words and phones) on takes of many speakers, against
# an earlier build and against Rhubarb Lip Sync, in one run.
#
#   bash bench/speed.sh build/apps/speaku2 [RUNS, default 5]
#   BASELINE=/tmp/speed-base/build/apps/speaku2 bash bench/speed.sh build/apps/speaku2 7
#   RHUBARB=/opt/rhubarb/rhubarb bash bench/speed.sh build/apps/speaku2
#   CORE=0 ALIGNERS="acoustic energy" TAKES="multi lj-minute" bash bench/speed.sh ...
#   TAKES=long THREADS="1 2" bash bench/speed.sh build/apps/speaku2 3   # --threads on 10 min
#   KEEP_TAKES=/tmp/takes bash bench/speed.sh ...   # also keeps each take's .wav and .txt there
#
# The takes, joined with sox from ../shared/data (DATA=) with 0.3-0.5 s of silence between
# the clips (rotating), each with its joined script:
#   multi     one clip of every speaker there is: mfa_michael, the three praatio_ speakers,
#             mfa_acoustic_corpus, lj_LJ001-0001..0003, synth sentence k by the k-th of the
#             seven voices, and, when Debian's pocketsphinx-testdata is installed, its five
#             librivox and five "cards" recordings (about 110 s, 20 speakers);
#   lj-minute the dev LJ clips from LJ001-0001 on until the take is at least 60 s;
#   long      multi repeated until the take is at least 600 s (for THREADS);
#   short     praatio_damon alone (0.9 s): its whole-process time is start-up (the dictionary,
#             the model load) more than alignment. STARTUP=1 also times `speaku2 --version`
#             (the process without any model).
#
# Every run starts a fresh process per binary, interleaved (speaku2, baseline, Rhubarb, then
# again), so a shared machine's load falls on all alike. CPU is user + sys; RTF = median / take
# length. CORE=N pins every process to core N (taskset), the one-core figure. THREADS="1 2"
# runs speaku2 (not the baseline) once per value with --threads. Each line says which binary,
# take, aligner and threads, the per-run figures, the medians and RTFs, and the ratios of the
# medians (baseline / speaku2 and Rhubarb / speaku2: how many times faster speaku2 is). When
# BASELINE is given, the words and phones of the two builds are compared too ("identical" or
# the number of differing lines).
#
# Rhubarb (RHUBARB=path to its binary; 1.13 or later): `rhubarb -q -f tsv -d SCRIPT -o OUT TAKE`
# with --threadCount 1 under CORE, else its default. Its recognizer is PocketSphinx, given the
# dialog as here.
set -euo pipefail

bin=${1:?usage: speed.sh path/to/speaku2 [runs]}
runs=${2:-5}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
data=${DATA:-$root/../shared/data}
baseline=${BASELINE:-}
rhubarb=${RHUBARB:-}
read -r -a aligners <<< "${ALIGNERS:-acoustic}"
read -r -a takes <<< "${TAKES:-multi lj-minute}"
read -r -a threads <<< "${THREADS:-}"
testdata=${PS_TESTDATA:-/usr/share/pocketsphinx/test/data}

[ -x "$bin" ] || { echo "speed: no speaku2 at $bin" >&2; exit 2; }
[ -z "$baseline" ] || [ -x "$baseline" ] || { echo "speed: no baseline binary at $baseline" >&2; exit 2; }
[ -z "$rhubarb" ] || [ -x "$rhubarb" ] || { echo "speed: no Rhubarb binary at $rhubarb (RHUBARB=)" >&2; exit 2; }
[ -d "$data/dev" ] && [ -d "$data/synth" ] || { echo "speed: no dev/ and synth/ in $data (set DATA=)" >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pin=()
[ -n "${CORE:-}" ] && pin=(taskset -c "$CORE")

# join NAME WAV:TEXT...: NAME.wav (16 kHz mono) and NAME.txt, silences rotating 0.3/0.4/0.5 s.
join_take() {
  local name=$1 k=0 parts=()
  shift
  : > "$tmp/$name.txt"
  for item in "$@"; do
    local wav=${item%%:*} text=${item#*:}
    sox -q "$wav" -r 16000 -c 1 -b 16 "$tmp/part$k.wav"
    parts+=("$tmp/part$k.wav")
    sox -q -n -r 16000 -c 1 -b 16 "$tmp/gap$k.wav" trim 0 "0.$((3 + k % 3))"
    parts+=("$tmp/gap$k.wav")
    printf '%s\n' "$text" >> "$tmp/$name.txt"
    k=$((k + 1))
  done
  sox -q "${parts[@]}" "$tmp/$name.wav"
  rm -f "$tmp"/part*.wav "$tmp"/gap*.wav
}
clip() { printf '%s:%s' "$1.wav" "$(tr -d '\r' < "$1.txt" | head -n 1)"; }

multi_items() {
  local d=$data/dev s=$data/synth k=1 v
  clip "$d/mfa_michael"
  for p in bobby damon mary; do echo; clip "$d/praatio_$p"; done
  echo; clip "$d/mfa_acoustic_corpus"
  for n in 0001 0002 0003; do echo; clip "$d/lj_LJ001-$n"; done
  for v in festival-kal_diphone festival-ked_diphone festival-slt_hts flite-awb flite-kal16 flite-rms flite-slt; do
    echo; clip "$s/${v}_s$(printf %02d "$k")"
    k=$((k + 1))
  done
  if [ -f "$testdata/librivox/transcription" ]; then
    # "<s> words </s> (id)" lines: librivox/ID.wav; cards/ID.wav likewise.
    for set in librivox cards; do
      local tr=$testdata/$set/transcription
      [ "$set" = cards ] && tr=$testdata/cards/cards.transcription
      while read -r line; do
        local id=${line##*(}
        id=${id%)*}
        local words=${line#<s> }
        words=${words%% </s>*}
        echo
        printf '%s:%s' "$testdata/$set/$id.wav" "$words"
      done < "$tr"
    done
  fi
}

make_take() {
  local items=()
  case "$1" in
    multi)
      mapfile -t items < <(multi_items)
      join_take multi "${items[@]}" ;;
    lj-minute)
      local total=0
      for wav in "$data"/dev/lj_LJ001-*.wav; do
        items+=("$(clip "${wav%.wav}")")
        total=$(sox --i -D "$wav" | awk -v t="$total" '{print t + $1 + 0.4}')
        awk -v t="$total" 'BEGIN{exit !(t >= 60)}' && break
      done
      join_take lj-minute "${items[@]}" ;;
    long)
      mapfile -t items < <(multi_items)
      local all=() len
      len=$(printf '%s\n' "${items[@]}" | while IFS= read -r it; do sox --i -D "${it%%:*}"; done |
            awk '{t += $1 + 0.4} END{print t}')
      for ((r = 0; r < $(awk -v l="$len" 'BEGIN{print int(600 / l) + 1}'); r++)); do all+=("${items[@]}"); done
      join_take long "${all[@]}" ;;
    short) join_take short "$(clip "$data/dev/praatio_damon")" ;;
    *) echo "speed: unknown take '$1' (multi, lj-minute, long, short)" >&2; exit 2 ;;
  esac
}

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END{print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

# timed LABEL CMD...: one run; appends "cpu wall" (seconds, to the millisecond: the child's
# rusage from wait4, not GNU time's hundredths) to $tmp/LABEL.times.
timed() {
  local label=$1
  shift
  python3 -c '
import os, sys, time
out, err, argv = sys.argv[1], sys.argv[2], sys.argv[3:]
start = time.monotonic()
pid = os.fork()
if pid == 0:
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
    os.dup2(os.open(err, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644), 2)
    try:
        os.execvp(argv[0], argv)
    finally:
        os._exit(127)
_, status, ru = os.wait4(pid, 0)
wall = time.monotonic() - start
with open(out, "w") as f:
    f.write("%.4f %.4f\n" % (ru.ru_utime + ru.ru_stime, wall))
sys.exit(0 if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0 else 1)
' "$tmp/time.txt" "$tmp/err.txt" "${pin[@]}" "$@" ||
    { echo "speed: $label failed:" >&2; cat "$tmp/err.txt" >&2; exit 1; }
  cat "$tmp/time.txt" >> "$tmp/$label.times"
}

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); cores: $(nproc); pinned: ${CORE:-no}; runs: $runs"
if [ -n "${STARTUP:-}" ]; then
  for ((i = 0; i < runs; i++)); do
    timed version "$bin" --version
    [ -n "$baseline" ] && timed bversion "$baseline" --version
  done
  for v in version bversion; do
    [ -f "$tmp/$v.times" ] || continue
    awk -v n="$([ $v = version ] && echo speaku2 || echo baseline)" -v c="$(median $(cut -d' ' -f1 "$tmp/$v.times"))" \
      -v w="$(median $(cut -d' ' -f2 "$tmp/$v.times"))" 'BEGIN{printf "%s --version: median cpu %.3f s, wall %.3f s\n", n, c, w}'
  done
fi
for take in "${takes[@]}"; do
  make_take "$take"
  audio=$(sox --i -D "$tmp/$take.wav")
  [ -n "${KEEP_TAKES:-}" ] && mkdir -p "$KEEP_TAKES" && cp "$tmp/$take.wav" "$tmp/$take.txt" "$KEEP_TAKES/"
  echo "take $take: $(printf '%.1f' "$audio") s, $(wc -l < "$tmp/$take.txt") clips, $(wc -w < "$tmp/$take.txt") words"
  for a in "${aligners[@]}"; do
    labels=()
    rm -f "$tmp"/*.times
    variants=("${threads[@]:-}")
    for ((i = 0; i < runs; i++)); do
      for t in "${variants[@]}"; do
        opt=()
        [ -n "$t" ] && opt=(--threads "$t")
        timed "new$t" "$bin" align "$tmp/$take.wav" --script "$tmp/$take.txt" --aligner "$a" \
          --words "$tmp/new.words.tsv" --phones "$tmp/new.phones.tsv" -q "${opt[@]}"
      done
      if [ -n "$baseline" ]; then
        timed base "$baseline" align "$tmp/$take.wav" --script "$tmp/$take.txt" --aligner "$a" \
          --words "$tmp/base.words.tsv" --phones "$tmp/base.phones.tsv" -q
      fi
      if [ -n "$rhubarb" ] && [ "$a" = "${aligners[0]}" ]; then
        ropt=()
        [ -n "${CORE:-}" ] && ropt=(--threadCount 1)
        timed rhubarb "$rhubarb" -q -f tsv -d "$tmp/$take.txt" -o "$tmp/rhubarb.tsv" "${ropt[@]}" "$tmp/$take.wav"
      fi
    done
    report() {  # label name -> prints, sets med_cpu
      local cpu=() wall=()
      while read -r c w; do cpu+=("$c"); wall+=("$w"); done < "$tmp/$1.times"
      med_cpu=$(median "${cpu[@]}")
      local mw
      mw=$(median "${wall[@]}")
      awk -v n="$2" -v c="$med_cpu" -v w="$mw" -v l="$audio" -v cs="${cpu[*]}" -v ws="${wall[*]}" \
        'BEGIN{printf "  %-34s cpu %s | wall %s | median cpu %.3f s RTF %.4f, wall %.3f s RTF %.4f\n", n, cs, ws, c, c / l, w, w / l}'
    }
    echo " aligner $a:"
    declare -A med=()
    for t in "${variants[@]}"; do
      report "new$t" "speaku2${t:+ --threads $t}"
      med[new$t]=$med_cpu
    done
    first=${variants[0]}
    if [ -n "$baseline" ]; then
      report base "baseline"
      awk -v b="$med_cpu" -v n="${med[new$first]}" 'BEGIN{printf "  ratio baseline / speaku2 (cpu medians): %.2f\n", b / n}'
      d=$(cat <(diff "$tmp/new.words.tsv" "$tmp/base.words.tsv") <(diff "$tmp/new.phones.tsv" "$tmp/base.phones.tsv") | grep -c '^[<>]' || true)
      [ "$d" = 0 ] && echo "  words and phones: identical to the baseline's" || echo "  words and phones: $d lines differ from the baseline's"
    fi
    if [ -n "$rhubarb" ] && [ "$a" = "${aligners[0]}" ]; then
      report rhubarb "rhubarb"
      awk -v r="$med_cpu" -v n="${med[new$first]}" 'BEGIN{printf "  ratio rhubarb / speaku2 (cpu medians): %.1f\n", r / n}'
      # wall too: Rhubarb without CORE uses every core
    fi
    if [ "${#variants[@]}" -gt 1 ]; then
      # --threads: the wall time is what parallel chunks save.
      for t in "${variants[@]:1}"; do
        w1=$(median $(cut -d' ' -f2 "$tmp/new$first.times"))
        wt=$(median $(cut -d' ' -f2 "$tmp/new$t.times"))
        awk -v a="$w1" -v b="$wt" -v t="$t" -v f="$first" 'BEGIN{printf "  wall ratio --threads %s / --threads %s: %.2fx faster\n", f, t, a / b}'
      done
    fi
    unset med
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
