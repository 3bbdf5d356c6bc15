// Free phone loop for bench/phone_loop_check.sh: PocketSphinx's context-independent phone
// recogniser (-allphone with the model's phone language model, -allphone_ci yes, -lw 2) on
// 16 kHz 16-bit mono WAV files (44-byte header); prints FILE<TAB>CPU seconds<TAB>phones, or with
// TIMES=1 set each phone as PHONE:FIRST:LAST (10 ms frames, both inclusive).
// Build: cc -O2 phone_loop_probe.c $(pkg-config --cflags --libs pocketsphinx sphinxbase)
#include <pocketsphinx.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
int main(int argc, char** argv) {
  const char* ci = getenv("PL_CI") ? getenv("PL_CI") : "yes";
  cmd_ln_t* c = cmd_ln_init(NULL, ps_args(), TRUE, "-hmm", "/usr/share/pocketsphinx/model/en-us/en-us",
    "-allphone", "/usr/share/pocketsphinx/model/en-us/en-us-phone.lm.bin", "-allphone_ci", ci,
    "-remove_silence", "no", "-logfn", "/dev/null", "-lw", getenv("LW") ? getenv("LW") : "2.0",
    "-beam", "1e-20", "-pbeam", "1e-20", NULL);
  ps_decoder_t* ps = ps_init(c);
  const int times = getenv("TIMES") != NULL;
  for (int a = 1; a < argc; ++a) {
    FILE* f = fopen(argv[a], "rb");
    if (!f) { fprintf(stderr, "phone_loop_probe: cannot open %s\n", argv[a]); return 1; }
    fseek(f, 44, SEEK_SET);
    static short buf[16000 * 120]; size_t n = fread(buf, 2, sizeof buf / 2, f); fclose(f);
    clock_t t0 = clock();
    ps_start_utt(ps); ps_process_raw(ps, buf, n, FALSE, TRUE); ps_end_utt(ps);
    double cpu = (double)(clock() - t0) / CLOCKS_PER_SEC;
    printf("%s\t%.3f\t", argv[a], cpu);
    for (ps_seg_t* s = ps_seg_iter(ps); s; s = ps_seg_next(s)) {
      int sf, ef;
      ps_seg_frames(s, &sf, &ef);
      if (times) printf("%s:%d:%d ", ps_seg_word(s), sf, ef); else printf("%s ", ps_seg_word(s));
    }
    printf("\n");
  }
  ps_free(ps); cmd_ln_free_r(c);
}
