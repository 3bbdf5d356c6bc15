#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine (README "Set up"):
#   bash scripts/setup.sh demo   install what is missing, build, run the demo on bundled audio
#   bash scripts/setup.sh test   install what is missing, build, run the whole test suite
# Every install step the project needs is here; nothing is downloaded except Debian and npm
# packages. Safe to run again: it installs only what is missing and rebuilds incrementally.
set -euo pipefail

mode="${1:-}"
case "$mode" in
  demo|test) ;;
  *) echo "usage: bash scripts/setup.sh demo|test" >&2; exit 2 ;;
esac

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SPEAKU2_BUILD_DIR:-$root/build}"
cd "$root"

# Debian packages: build tools, libraries, the English acoustic model and dictionary.
packages=(
  build-essential cmake pkg-config git
  libsndfile1-dev libsoxr-dev libkissfft-dev libeigen3-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev
  libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us
  libcpp-httplib-dev nodejs npm
)
# Client programs the tests check exports in (real Blender, Praat; sox to make test audio;
# Xvfb for a real Blender window: the add-on's modal run and the screenshot in docs/blender.md).
# clang and its runtime libraries for the libFuzzer harnesses of the parsers (bench/fuzz.sh).
# Chromium for the browser test of the editor (driven by playwright-core, below).
test_packages=(sox blender python3-numpy praat clang libclang-rt-14-dev chromium xvfb xauth)

want=("${packages[@]}")
[ "$mode" = test ] && want+=("${test_packages[@]}")
# A machine that already has Node.js and npm from elsewhere (NodeSource, nvm) keeps them:
# Debian's npm package conflicts with those.
if command -v npm >/dev/null 2>&1 && command -v node >/dev/null 2>&1; then
  kept=()
  for p in "${want[@]}"; do
    case "$p" in nodejs|npm) ;; *) kept+=("$p") ;; esac
  done
  want=("${kept[@]}")
fi

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "setup: installing Debian packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm packages of the tests (the glTF validator; playwright-core, which drives Debian's chromium
# and never downloads a browser of its own), pinned in tools/package.json and package-lock.json.
# `npm ci` installs exactly the locked versions and leaves both files as they are.
if [ "$mode" = test ] && { [ ! -f "$root/tools/node_modules/.package-lock.json" ] ||
   [ "$root/tools/package-lock.json" -nt "$root/tools/node_modules/.package-lock.json" ]; }; then
  echo "setup: installing the tests' npm packages (tools/package-lock.json)"
  (cd "$root/tools" && npm ci --no-audit --no-fund --silent)
fi

# The editor page's JavaScript libraries (three.js), pinned in editor/package.json and
# package-lock.json, embedded in the binary by the build: needed in both modes.
if [ ! -f "$root/editor/node_modules/.package-lock.json" ] ||
   [ "$root/editor/package-lock.json" -nt "$root/editor/node_modules/.package-lock.json" ]; then
  echo "setup: installing the editor's npm packages (editor/package-lock.json)"
  (cd "$root/editor" && npm ci --no-audit --no-fund --silent)
fi

werror=OFF
[ "${CI:-}" = true ] && werror=ON
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPEAKU2_WERROR="$werror" >/dev/null
cmake --build "$build" -j"$(nproc)"

if [ "$mode" = demo ]; then
  # The main job on the bundled recording: align the script, keyframe it, write every format
  # (timings, Maya/Blender scripts, the animated demo head as glTF, TextGrid, Rhubarb cues ...).
  out="$root/out/demo"
  mkdir -p "$out"
  "$build/apps/speaku2" sync "$root/test_audio/demo.wav" --script "$root/test_audio/demo.txt" \
    --format all -o "$out"
  echo "demo: wrote the lip-sync of test_audio/demo.wav to $out"
else
  ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
  # The unit tests again under AddressSanitizer and UBSan, in a second build folder, without the
  # Blender/Praat/Chromium client tests. Any memory error, undefined behaviour or leak fails its
  # test (docs/reliability.md). By default the core, audio, formats and align tests: every
  # parser of a user's file, the keyframe and export code and both aligners. The apps tests (the
  # CLI end to end through a sanitized speaku2) need the pipeline, the editor and the CLI built
  # a second time, too long for the test command's budget on 2 cores: SPEAKU2_SANITIZE_TESTS=all
  # runs them too, =0 runs none.
  sanitize_targets=()
  case "${SPEAKU2_SANITIZE_TESTS:-default}" in
    0) ;;
    all) sanitize_targets=(core_tests audio_tests formats_tests align_tests apps_tests) ;;
    *) sanitize_targets=(core_tests audio_tests formats_tests align_tests) ;;
  esac
  if [ "${#sanitize_targets[@]}" -gt 0 ]; then
    sanitize="$build-sanitize"
    cmake -S "$root" -B "$sanitize" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPEAKU2_SANITIZE=ON \
      -DSPEAKU2_WERROR="$werror" >/dev/null
    cmake --build "$sanitize" -j"$(nproc)" --target "${sanitize_targets[@]}"
    labels=$(printf '%s|' "${sanitize_targets[@]%_tests}")
    ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions="$root/tests/sanitize.supp" \
      UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir "$sanitize" --output-on-failure -j"$(nproc)" \
      -L "^(${labels%|})\$"
  fi
  # Coverage-guided fuzzing of every parser with ASan and UBSan, bounded: a crash, leak or
  # sanitizer report fails the test command (docs/reliability.md; longer runs: bench/fuzz.sh).
  SPEAKU2_FUZZ_BUILD_DIR="$build-fuzz" bash "$root/bench/fuzz.sh" "${SPEAKU2_FUZZ_SECONDS:-30}"
fi
