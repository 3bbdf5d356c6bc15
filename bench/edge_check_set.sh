#!/usr/bin/env bash
# A check set of synthetic takes with exact word times, for where speech starts and stops
# (docs/accuracy.md). It is kept out of tuning: nothing in the aligners was set on it.
#
#   bash bench/edge_check_set.sh OUT      # writes OUT/snr45 OUT/snr30 OUT/snr20 OUT/snr10
#   bash bench/edge_kinds.sh build/apps/speaku2 ../shared/data  # with EXTRA="OUT/snr45 OUT/snr20 ..."
#
# Voices: Debian's festival 2.5 voices kal_diphone, ked_diphone and cmu_us_slt_arctic_hts (packages
# festival festvox-kallpc16k festvox-kdlpc16k festvox-us-slt-hts), each also made "another
# speaker" by resampling (sox speed 0.9 and 1.12: every formant and the pitch scaled, times
# scaled exactly by 1/speed), on sentences the dev synth set does not have. Word times are the
# synthesizer's own segment times (festival's Segment end times), scaled and shifted with the
# audio. Each take gets 0.2-0.6 s more room tone (brown noise 45 dB below the speech) before
# and after, then pink noise at 30, 20 and 10 dB SNR (speech RMS over noise RMS, both over the
# whole synthesized take): one folder per level, the same takes in each. Repeatable: sox -R,
# fixed paddings. About 200 takes, 10 MB a level; not in the repository.
set -euo pipefail

out="${1:?usage: edge_check_set.sh OUT}"
for tool in festival sox; do
  command -v "$tool" > /dev/null || { echo "edge_check_set: needs $tool (apt-get install festival sox festvox-kallpc16k festvox-kdlpc16k festvox-us-slt-hts)" >&2; exit 2; }
done

sentences=(
  "Take the last train home, then stop."
  "She sells fresh fish at the market."
  "Give me five minutes, please."
  "Nobody knew the answer, so we waited."
  "Look at the cat on the roof."
  "Seven big ships sailed past the dock."
  "Keep it simple, and check your work."
  "Is this the right way to the bridge?"
  "Every morning, I drink black coffee."
  "Thanks for the gift, it was lovely."
  "Open the window, the room is hot."
  "We should leave before the rain starts."
)
voices=(kal_diphone ked_diphone cmu_us_slt_arctic_hts)
speeds=(0.9 1.12)
levels=(45 30 20 10)

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for l in "${levels[@]}"; do mkdir -p "$out/snr$l"; done

n=0
for v in "${voices[@]}"; do
  for s in "${!sentences[@]}"; do
    text="${sentences[$s]}"
    base="$tmp/raw"
    esc="${text//\"/\\\"}"
    cat > "$tmp/u.scm" <<SCM
(voice_$v)
(set! u (Utterance Text "$esc"))
(utt.synth u)
(utt.save.wave u "$base.wav" 'riff)
(mapcar (lambda (w) (format t "%f\t%f\t%s\n"
  (item.feat w "R:SylStructure.daughter1.daughter1.segment_start")
  (item.feat w "R:SylStructure.daughtern.daughtern.segment_end") (item.name w)))
  (utt.relation.items u 'Word))
SCM
    festival -b "$tmp/u.scm" > "$base.words" 2> "$tmp/festival.err" ||
      { echo "edge_check_set: festival failed for voice $v:" >&2; cat "$tmp/festival.err" >&2; exit 1; }
    sox "$base.wav" -r 16000 -c 1 -b 16 "$tmp/raw16.wav"
    for sp in "${speeds[@]}"; do
      n=$((n + 1))
      name="${v}_x${sp}_s$(printf %02d $((s + 1)))"
      # Paddings fixed by the take's number (repeatable), 0.2-0.6 s.
      pre=$(awk -v k="$n" 'BEGIN { printf "%.3f", 0.2 + ((k * 37) % 41) / 100 }')
      post=$(awk -v k="$n" 'BEGIN { printf "%.3f", 0.2 + ((k * 53) % 41) / 100 }')
      sox "$tmp/raw16.wav" "$tmp/sp.wav" speed "$sp" rate -v 16000
      sox "$tmp/sp.wav" "$tmp/padded.wav" pad "$pre" "$post"
      dur=$(soxi -D "$tmp/padded.wav")
      rms=$(sox "$tmp/sp.wav" -n stat 2>&1 | awk '/RMS     amplitude/ { print $3 }')
      for l in "${levels[@]}"; do
        # Room tone at 45 dB below the speech in every take, pink noise at the level on top.
        sox -R -n -r 16000 -c 1 -b 16 "$tmp/room.wav" synth "$dur" brownnoise vol 0.1
        roomrms=$(sox "$tmp/room.wav" -n stat 2>&1 | awk '/RMS     amplitude/ { print $3 }')
        roomvol=$(awk -v s="$rms" -v r="$roomrms" 'BEGIN { printf "%.8f", s / r / 10^(45 / 20) }')
        if [ "$l" -lt 45 ]; then
          sox -R -n -r 16000 -c 1 -b 16 "$tmp/pink.wav" synth "$dur" pinknoise vol 0.1
          pinkrms=$(sox "$tmp/pink.wav" -n stat 2>&1 | awk '/RMS     amplitude/ { print $3 }')
          pinkvol=$(awk -v s="$rms" -v r="$pinkrms" -v l="$l" 'BEGIN { printf "%.8f", s / r / 10^(l / 20) }')
          sox -m -v 1 "$tmp/padded.wav" -v "$roomvol" "$tmp/room.wav" -v "$pinkvol" "$tmp/pink.wav" \
            -b 16 "$out/snr$l/$name.wav"
        else
          sox -m -v 1 "$tmp/padded.wav" -v "$roomvol" "$tmp/room.wav" -b 16 "$out/snr$l/$name.wav"
        fi
        echo "$text" > "$out/snr$l/$name.txt"
        awk -F '\t' -v sp="$sp" -v pre="$pre" 'BEGIN { OFS = "\t" }
          { printf "%.5f\t%.5f\t%s\n", $1 / sp + pre, $2 / sp + pre, tolower($3) }' \
          "$base.words" > "$out/snr$l/$name.words.tsv"
      done
    done
  done
done
echo "edge_check_set: $n takes in each of ${levels[*]/#/$out/snr} (dB SNR)"
