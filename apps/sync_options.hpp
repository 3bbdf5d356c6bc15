#pragma once
// The options `sync` and `batch` share (frame rate, schema, map, dominance, aligner, formats,
// rig, lexicon, review): declared once so the two commands cannot drift apart in names,
// defaults or help text.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "speaku2/core/expressions.hpp"
#include "speaku2/pipeline/sync.hpp"

namespace speaku2::apps {

struct SyncOptionArgs {
  std::string map;      ///< --map FILE|NAME
  std::string lexicon;  ///< --lexicon FILE
  std::string formats;  ///< --format LIST (empty: SyncOptions' default)
  std::string rig;      ///< --rig FILE.glb
  std::string calibration;  ///< --calibration FILE
  std::string emotion;      ///< --emotion NAME[:INTENSITY]
  std::string blinks = "on";       ///< --blinks on|off
  std::string questionCue = "on";  ///< --question-cue on|off
  std::string brows = "off";       ///< --brows prosody|off
  std::string expressionMap;       ///< --expression-map FILE|NAME
  pipeline::SyncOptions options;
};

/// Adds the shared options to `sub`, writing into `args` (which must outlive parsing).
/// `recordingWord` is "the recording" or "each recording" for the help text.
void addSyncOptions(CLI::App* sub, SyncOptionArgs& args, const std::string& recordingWord,
                    bool autoLanguage = false);

/// The value of --emotion (NAME or NAME:INTENSITY). Throws InvalidArgument, worded for
/// `command` ("" for none: "--emotion ..."; "keys": "keys: --emotion ..."), for another value.
core::EmotionTag parseEmotionOption(const std::string& value, const std::string& command);

/// Adds the expression layer's options (--emotion, --blinks, --question-cue, --expression-map,
/// --expression-blendshape) to `sub`; the defaults are the variables' values.
void addExpressionOptions(CLI::App* sub, std::string& emotion, std::string& blinks, std::string& questionCue,
                          std::string& expressionMap, std::string& expressionBlendshape);

/// SyncOptions with the file/list options applied. Throws InvalidArgument for an unknown format.
pipeline::SyncOptions resolveSyncOptions(const SyncOptionArgs& args);

/// Help text of --dominance: each strategy's default; `perWord` names the chart whose per-word
/// dominance overrides it ("a chart's").
std::string dominanceHelp(const std::string& perWord);

/// Help texts of --schema and --map, naming the built-in schemas and maps from their lists.
std::string schemaHelp();
std::string mapHelp();

/// Help text of --strategy: every strategy of core::keyframeStrategies() with its description.
std::string strategyHelp();

/// --lead-ms and --articulation (the natural strategy's motion controls) into the given fields.
void addMotionOptions(CLI::App* sub, std::optional<double>& leadMs, double& articulation);

/// --threads (pipeline::SyncOptions::threads) into `threads`.
void addThreadsOption(CLI::App* sub, int& threads);

/// Help text of every command's --calibration option.
std::string calibrationHelp();

/// Help text of every command's --language option: the embedded languages (core/data/lang/).
std::string languageHelp(bool withAuto = false);

/// --language auto (sync, align, phonemes): `g2p.language` becomes the language the script's
/// words fit best (core::chooseLanguage, by the English dictionary at `g2p.dictionaryPath`),
/// and the note naming it and why is returned. Any other value is left alone and "" returned.
std::string resolveAutoLanguage(core::PhonemizerOptions& g2p, std::string_view scriptText);

/// --language auto for a folder of takes (eval, calibrate): `g2p.language` becomes the language
/// the scripts (NAME.txt beside each recording NAME.wav, of the sets `prefixes` without
/// `exclude`) fit best, judged together as resolveAutoLanguage() judges one script; a note
/// naming it is returned. `recognise` (no scripts: the recogniser is English): English.
std::string resolveAutoLanguageOfFolder(core::PhonemizerOptions& g2p, const std::filesystem::path& dataDir,
                                        const std::vector<std::string>& prefixes,
                                        const std::vector<std::string>& exclude, bool recognise);

/// Help text of every command's --aligner option: the registered aligners and when to use which.
std::string alignerHelp();

}  // namespace speaku2::apps
