// Shared options of sync and batch; see sync_options.hpp.
#include "sync_options.hpp"

#include <algorithm>
#include <optional>

#include "number_options.hpp"
#include "speaku2/core/dictionary.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/pipeline/auto_language.hpp"
#include "speaku2/pipeline/batch.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/core/viseme_schema.hpp"

#include "speaku2/align/factory.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/formats/format.hpp"

namespace speaku2::apps {

using core::joined;

std::string alignerHelp() {
  return "Word timing: " + joined(align::alignerNames(), " | ") +
         "; auto = acoustic (PocketSphinx forced alignment) when the script is English or Italian and the "
         "en-us model is installed, else energy; acoustic-fast = the same as acoustic where the "
         "aligner's own senone table works (Debian's PocketSphinx), else acoustic scoring every other "
         "frame (faster, less accurate; docs/accuracy.md)";
}

std::string calibrationHelp() {
  return "Boundary offsets to take out of the alignment, measured on your own labelled or "
         "corrected lines by speaku2 calibrate (docs/calibration.md); default: none";
}

std::string dominanceHelp(const std::string& perWord) {
  std::string defaults;
  for (const auto& s : core::keyframeStrategies()) {
    defaults += (defaults.empty() ? "" : ", ") + core::fixedDecimals(s.defaultDominance, 1) + " " + s.name;
  }
  return "Peak weight in [0, 1] of a word's visemes (default: " + defaults +
         "; the thesis demo used 0.6); " + perWord + " per-word dominance overrides it";
}

std::string schemaHelp() {
  return "Viseme schema: a built-in one (" + joined(core::builtinSchemaNames(), ", ") +
         "; 16 (sixteen) and 10 (ten) are the thesis' groups, preston-blair (rhubarb) = A-H + X, "
         "mpeg4 (meta) = Meta's 15) or a schema file (`speaku2 schemas` lists them; docs/schemas.md)";
}

std::string mapHelp() {
  return "Group -> blendshape target map file ('group<TAB>target' lines, or one target per line in "
         "group order like the thesis' map10.txt), or a built-in map (" +
         joined(core::builtinMapNames(), ", ") +
         "; docs/schemas.md); default: targets named after the schema's groups";
}

std::string strategyHelp() { return "Keyframe strategy (docs/keyframes.md): " + core::keyframeStrategyHelp(); }

void addMotionOptions(CLI::App* sub, std::optional<double>& leadMs, double& articulation) {
  const auto& natural = core::keyframeStrategyInfo("natural");
  sub->add_option("--lead-ms", leadMs,
                  "natural: mouth shapes ahead of the sound by this many ms, 0 to " +
                      core::fixedDecimals(core::kMaxLeadMs, 0) + " (default: " +
                      core::fixedDecimals(natural.defaultLeadMs, 0) + "; docs/keyframes.md says why)")
      ->check(numberBetween(0.0, core::kMaxLeadMs));
  sub->add_option("--articulation", articulation,
                  "natural: 0 mumbled, 1 normal, up to 2 exaggerated: how far vowels open and "
                  "consonants reach their shapes; lips still close on p, b, m")
      ->capture_default_str()
      ->check(numberBetween(0.0, core::kMaxArticulation));
}

core::EmotionTag parseEmotionOption(const std::string& value, const std::string& command) {
  const auto tag = core::parseEmotionTag(value);
  if (!tag) {
    throw InvalidArgument((command.empty() ? "" : command + ": ") + "--emotion " + value +
                          ": not an emotion of core/data/emotions/ with an optional intensity in [0, 1] "
                          "(happy, sad:0.5; docs/emotions.md)");
  }
  return *tag;
}

void addExpressionOptions(CLI::App* sub, std::string& emotion, std::string& blinks, std::string& questionCue,
                          std::string& expressionMap, std::string& expressionBlendshape) {
  std::vector<std::string> emotions;
  for (const auto& e : core::builtinEmotions()) emotions.push_back(e.name);
  sub->add_option("--emotion", emotion,
                  "Emotion of every word the script markup ({happy} ... {neutral}) and the chart "
                  "leave untagged, with an optional intensity in [0, 1]: NAME or NAME:0.5; one of " +
                      joined(emotions, ", ") + " (core/data/emotions/; docs/emotions.md); default: none");
  sub->add_option("--blinks", blinks,
                  "Eye blinks every 2 to 6 s, 0.1 to 0.15 s long, at pauses where they can be "
                  "(eyeBlinkLeft/Right; seeded, so a rerun blinks the same)")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--question-cue", questionCue,
                  "Raise the brows over the last words before a '?' (the interrogative pose, on top "
                  "of the line's emotion)")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--expression-map", expressionMap,
                  "Expression target -> rig target map file ('expression<TAB>target' lines, '-' for "
                  "none) or a built-in one (" + joined(core::builtinExpressionMapNames(), ", ") +
                      "); default: the rig's targets have ARKit's names (browInnerUp, eyeBlinkLeft, ...)");
  sub->add_option("--expression-blendshape", expressionBlendshape,
                  "Maya blendShape node of the expression targets, when it is not the --blendshape node");
}

void addSyncOptions(CLI::App* sub, SyncOptionArgs& args, const std::string& recordingWord, bool autoLanguage) {
  auto& o = args.options;
  sub->add_option("--fps", o.fps,
                  "Animation frames per second (1 to 1000), e.g. 24, 25, 29.97, 30, 48, 50, 60; frame "
                  "numbers in the chart and keys are at this rate")
      ->capture_default_str()
      ->check(numberBetween(speaku2::core::kMinFps, speaku2::core::kMaxFps));
  sub->add_option("--schema", o.schema, schemaHelp())->capture_default_str();
  sub->add_option("--map", args.map, mapHelp());
  sub->add_option("--dominance", o.dominance, dominanceHelp("a corrections chart's"))
      ->check(numberBetween(0.0, 1.0));
  sub->add_option("--blendshape", o.blendshapeNode,
                  "Name of the Maya blendShape node the MEL script and .anim file key")
      ->capture_default_str();
  sub->add_option("--aligner", o.aligner, alignerHelp())->capture_default_str();
  addThreadsOption(sub, o.threads);
  sub->add_option("--language", o.g2p.language, languageHelp(autoLanguage))->capture_default_str();
  sub->add_option("--calibration", args.calibration, calibrationHelp());
  sub->add_option("--strategy", o.strategy, strategyHelp())
      ->capture_default_str()
      ->check(CLI::IsMember(core::keyframeStrategyNames()));
  addMotionOptions(sub, o.leadMs, o.articulation);
  sub->add_option("--lexicon", args.lexicon,
                  "User lexicon overriding the dictionary and the letter rules: one 'word PH "
                  "PH...' per line, ARPAbet or NRL symbols; default: none");
  sub->add_option("--format", args.formats,
                  "Comma-separated output formats, or all (docs/formats.md): " +
                      joined(formats::formatNames(), ",") + "; default: " +
                      joined(pipeline::SyncOptions{}.formats, ",") +
                      "; at a rate Maya has no time unit for, the default and all leave out mel and anim");
  sub->add_option("--rig", args.rig,
                  "Your glTF binary (.glb) with morph targets: the glb format animates it instead "
                  "of the demo head (target names through --map; docs/rigs.md); adds glb to the "
                  "default formats");
  addExpressionOptions(sub, args.emotion, args.blinks, args.questionCue, args.expressionMap, o.expressionBlendshape);
  sub->add_option("--brows", args.brows,
                  "prosody: raise the brows (browInnerUp, browOuterUpLeft/Right) on the words that "
                  "stand out in the recording by pitch and loudness, at most one every 1.5 s "
                  "(core/data/expressions/layer.tsv; docs/emotions.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"prosody", "off"}));
  sub->add_flag("--review", o.review,
                "Also write NAME.review.tsv and NAME.review.txt for " + recordingWord +
                    ": suspected script mismatches and low-confidence words first, with times "
                    "(always written with --corrections)");
}

pipeline::SyncOptions resolveSyncOptions(const SyncOptionArgs& args) {
  auto options = args.options;
  if (!args.map.empty()) options.mapPath = args.map;
  if (!args.lexicon.empty()) options.g2p.lexiconPath = args.lexicon;
  if (!args.formats.empty()) {  // "all" included; unknown names throw InvalidArgument
    options.formats.clear();
    for (const auto* f : formats::selectFormats(args.formats)) options.formats.push_back(f->name);
    options.formatsListed = true;  // one by one, unless "all" is among them
    for (std::size_t at = 0; at <= args.formats.size();) {
      const std::size_t comma = std::min(args.formats.find(',', at), args.formats.size());
      if (core::trimmed(std::string_view(args.formats).substr(at, comma - at)) == "all") {
        options.formatsListed = false;
      }
      at = comma + 1;
    }
  }
  if (!args.rig.empty()) options.rigGlb = args.rig;
  if (!args.calibration.empty()) options.calibrationPath = args.calibration;
  if (!args.emotion.empty()) {
    const auto tag = parseEmotionOption(args.emotion, "");
    options.emotion = tag.emotion;
    options.emotionIntensity = tag.intensity;
  }
  options.blinks = args.blinks == "on";
  options.questionCue = args.questionCue == "on";
  options.browsProsody = args.brows == "prosody";
  if (!args.expressionMap.empty()) options.expressionMapPath = args.expressionMap;
  return options;
}

void addThreadsOption(CLI::App* sub, int& threads) {
  sub->add_option("--threads", threads,
                  "Cores one recording's acoustic alignment may use: a take longer than 90 s is "
                  "aligned in independent pieces of about 60 s, that many at once (shorter takes: "
                  "a chunk's retry beside its first decode); the result is the same for any "
                  "number")
      ->capture_default_str()
      ->check(positiveWholeNumber());
}

std::string resolveAutoLanguage(core::PhonemizerOptions& g2p, std::string_view scriptText) {
  return pipeline::resolveAutoLanguage(g2p, scriptText);
}

std::string resolveAutoLanguageOfFolder(core::PhonemizerOptions& g2p, const std::filesystem::path& dataDir,
                                        const std::vector<std::string>& prefixes,
                                        const std::vector<std::string>& exclude, bool recognise) {
  if (core::asciiLower(g2p.language) != "auto") return "";
  if (recognise) {
    g2p.language = "en";
    return "--language auto chose English: without scripts the speech is recognised in English";
  }
  namespace fs = std::filesystem;
  std::vector<fs::path> scripts;
  std::error_code ec;
  for (fs::directory_iterator it(dataDir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (!pipeline::isAudioExtension(p)) continue;
    const std::string stem = p.stem().string();
    if (std::find(exclude.begin(), exclude.end(), stem) != exclude.end()) continue;
    if (!prefixes.empty() && std::none_of(prefixes.begin(), prefixes.end(),
                                          [&](const std::string& x) { return stem.rfind(x, 0) == 0; })) {
      continue;
    }
    if (fs::path txt = fs::path(p).replace_extension(".txt"); fs::is_regular_file(txt, ec)) scripts.push_back(txt);
  }
  std::sort(scripts.begin(), scripts.end());
  std::string text;
  for (const auto& s : scripts) text += core::readScriptFile(s) + "\n";
  std::string note = resolveAutoLanguage(g2p, text);
  if (const auto at = note.find("of the script's "); at != std::string::npos) {
    note.replace(at, 16, "of the " + std::to_string(scripts.size()) + (scripts.size() == 1 ? " script's " : " scripts' "));
  }
  return note;
}

std::string languageHelp(bool withAuto) {
  std::string known;
  for (const auto& code : core::languageCodes()) {
    std::string name;
    try {  // the help must not fail; a damaged language fails when it is chosen
      name = " (" + core::language(code).name + ")";
    } catch (const speaku2::Error&) {
    }
    known += (known.empty() ? "" : ", ") + code + name;
  }
  return "Language of the script: its letter rules, numbers, abbreviations and duration table "
         "(docs/languages.md). Built in: " + known +
         (withAuto ? "; auto: the one the script's words fit best, named in a note" : "");
}

}  // namespace speaku2::apps
