/* Speaks one sentence with eSpeak NG and writes the wave and its exact word times, for
 * bench/fast_speech.sh (eSpeak NG has no command-line option that prints times).
 *
 *   cc -O2 -o espeak_times bench/espeak_times.c -lespeak-ng
 *   espeak_times VOICE WPM "TEXT" OUT.wav OUT.words.tsv
 *
 * Times come from the library's own events (espeakEVENT_WORD, espeakEVENT_PHONEME: the
 * position in ms of the output where each word and phoneme starts). A word ends where the next
 * word starts or where a pause phoneme ("_") after it starts. The wave is eSpeak's 22050 Hz
 * mono 16-bit; the script resamples it. Exit 1 with a message on any failure. */
#include <espeak-ng/speak_lib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { kMaxSamples = 22050 * 60, kMaxEvents = 4096 };

static short samples[kMaxSamples];
static int nSamples = 0;
struct Mark { int ms; int word; int pause; int textPos; int textLen; };
static struct Mark marks[kMaxEvents];
static int nMarks = 0;

static int onSynth(short* wav, int n, espeak_EVENT* ev) {
  if (wav && n > 0 && nSamples + n <= kMaxSamples) {
    memcpy(samples + nSamples, wav, sizeof(short) * (size_t)n);
    nSamples += n;
  }
  for (; ev && ev->type != espeakEVENT_LIST_TERMINATED; ++ev) {
    if (nMarks >= kMaxEvents) break;
    if (ev->type == espeakEVENT_WORD) {
      marks[nMarks++] = (struct Mark){ev->audio_position, 1, 0, ev->text_position, ev->length};
    } else if (ev->type == espeakEVENT_PHONEME) {
      const char* name = ev->id.string;
      marks[nMarks++] = (struct Mark){ev->audio_position, 0, name[0] == '_' || name[0] == 0, 0, 0};
    } else if (ev->type == espeakEVENT_END || ev->type == espeakEVENT_MSG_TERMINATED) {
      marks[nMarks++] = (struct Mark){ev->audio_position, 0, 1, 0, 0};
    }
  }
  return 0;
}

static void put32(FILE* f, unsigned v) { fwrite(&v, 4, 1, f); }
static void put16(FILE* f, unsigned short v) { fwrite(&v, 2, 1, f); }

int main(int argc, char** argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: espeak_times VOICE WPM TEXT OUT.wav OUT.words.tsv\n");
    return 1;
  }
  const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 50, NULL, espeakINITIALIZE_PHONEME_EVENTS);
  if (rate <= 0 || espeak_SetVoiceByName(argv[1]) != EE_OK) {
    fprintf(stderr, "espeak_times: cannot start eSpeak NG with voice %s\n", argv[1]);
    return 1;
  }
  espeak_SetParameter(espeakRATE, atoi(argv[2]), 0);
  espeak_SetSynthCallback(onSynth);
  const char* text = argv[3];
  if (espeak_Synth(text, strlen(text) + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8, NULL, NULL) != EE_OK ||
      espeak_Synchronize() != EE_OK) {
    fprintf(stderr, "espeak_times: synthesis failed\n");
    return 1;
  }
  FILE* w = fopen(argv[4], "wb");
  FILE* t = fopen(argv[5], "w");
  if (!w || !t) {
    fprintf(stderr, "espeak_times: cannot write %s or %s\n", argv[4], argv[5]);
    return 1;
  }
  fwrite("RIFF", 1, 4, w); put32(w, 36 + 2 * (unsigned)nSamples); fwrite("WAVEfmt ", 1, 8, w);
  put32(w, 16); put16(w, 1); put16(w, 1); put32(w, (unsigned)rate); put32(w, 2 * (unsigned)rate);
  put16(w, 2); put16(w, 16); fwrite("data", 1, 4, w); put32(w, 2 * (unsigned)nSamples);
  fwrite(samples, 2, (size_t)nSamples, w);
  fclose(w);
  for (int i = 0; i < nMarks; ++i) {
    if (!marks[i].word) continue;
    int end = -1;
    for (int k = i + 1; k < nMarks && end < 0; ++k) {
      if (marks[k].word || marks[k].pause) end = marks[k].ms;
    }
    if (end < 0) end = (int)(1000.0 * nSamples / rate);
    /* text_position counts characters from 1 */
    const int from = marks[i].textPos - 1, len = marks[i].textLen;
    char word[256] = {0};
    int n = 0;
    for (int c = from; c < from + len && text[c] && n < 255; ++c) {
      const char ch = text[c];
      if ((ch >= 'a' && ch <= 'z') || ch == '\'') word[n++] = ch;
      else if (ch >= 'A' && ch <= 'Z') word[n++] = (char)(ch - 'A' + 'a');
    }
    if (n == 0) continue;
    fprintf(t, "%.3f\t%.3f\t%s\n", marks[i].ms / 1000.0, end / 1000.0, word);
  }
  fclose(t);
  return 0;
}
