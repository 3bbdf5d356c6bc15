// Batch inputs: manifest TSV parsing, folder pairing, duplicate output names.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/formats/format.hpp"
#include "speaku2/pipeline/batch.hpp"
#include "speaku2/pipeline/sync.hpp"
#include "speaku2/pipeline/script_source.hpp"

namespace speaku2::pipeline {
namespace fs = std::filesystem;
namespace {

/// A manifest line's fields, each trimmed.
std::vector<std::string> trimmedFields(std::string_view line) {
  auto out = core::splitTabs(line);
  for (auto& f : out) f = core::trimmed(f);
  return out;
}

// Speak U2's own text outputs, which may sit next to the inputs when OUTDIR is the input folder.
bool isOwnOutput(const fs::path& p) {
  const std::string n = core::asciiLower(p.filename().string());
  for (const char* suffix : {".chart.txt", ".review.txt", ".labels.txt", ".words.txt", ".transcript.txt"}) {
    const std::string s(suffix);
    if (n.size() > s.size() && n.compare(n.size() - s.size(), s.size(), s) == 0) return true;
  }
  return false;
}

// Why a per-line setting's value is unusable ("" when it is fine); the settings that are names
// (schema, aligner, map...) are checked when their Session is made.
std::string settingValueError(const std::string& key, const std::string& value) {
  if (key == "fps" || key == "dominance" || key == "lead-ms" || key == "articulation") {
    double x = 0.0;
    bool isNumber = false;
    try {
      std::size_t used = 0;
      x = std::stod(value, &used);
      isNumber = used == value.size() && std::isfinite(x);
    } catch (const std::exception&) {
    }
    const std::string example = key == "fps"            ? "frames per second, e.g. fps=24 or fps=30"
                                : key == "lead-ms"      ? "milliseconds in [0, 200], e.g. lead-ms=40"
                                : key == "articulation" ? "0 mumbled to 2 exaggerated, e.g. articulation=1.2"
                                                        : "a weight in [0, 1], e.g. dominance=0.6";
    if (!isNumber) return "setting " + key + "=" + value + " is not a number (" + example + ")";
    // The range of --fps, so that the line fails here, before any work, naming its setting.
    if (key == "fps" && !(x >= core::kMinFps && x <= core::kMaxFps)) {
      return "setting fps=" + value + " must be in [" + core::fixedDecimals(core::kMinFps, 0) + ", " +
             core::fixedDecimals(core::kMaxFps, 0) + "] (" + example + ")";
    }
    if (key == "dominance" && !(x >= 0.0 && x <= 1.0)) {
      return "setting dominance=" + value + " must be in [0, 1] (" + example + ")";
    }
    if (key == "lead-ms" && !(x >= 0.0 && x <= core::kMaxLeadMs)) {
      return "setting lead-ms=" + value + " must be in [0, 200] (" + example + ")";
    }
    if (key == "articulation" && !(x >= 0.0 && x <= core::kMaxArticulation)) {
      return "setting articulation=" + value + " must be in [0, 2] (" + example + ")";
    }
  }
  if (key == "strategy") {
    const auto names = core::keyframeStrategyNames();
    if (std::find(names.begin(), names.end(), value) == names.end()) {
      return "setting strategy=" + value + " is not a keyframe strategy (" + core::joined(names, ", ") + ")";
    }
  }
  if (key == "blendshape" && !core::isValidMayaNodeName(value)) {
    return "setting blendshape=" + value + ": " + core::invalidMayaNodeNameMessage(value, "blendshape=");
  }
  if (key == "emotion" && !core::parseEmotionTag(value)) {
    return "setting emotion=" + value + " is not an emotion of core/data/emotions/ with an optional "
           "intensity in [0, 1] (e.g. emotion=happy, emotion=sad:0.5)";
  }
  if (key == "g2p" && value != "rules" && value != "dict" && value != "auto") {
    return "setting g2p=" + value + " must be rules, dict or auto";
  }
  if (key == "language") {
    const auto codes = core::languageCodes();
    if (core::asciiLower(value) != "auto" && std::find(codes.begin(), codes.end(), core::asciiLower(value)) == codes.end()) {
      return "setting language=" + value + " is not a known language (known: " + core::joined(codes, ", ") +
             ") nor auto (the one the line's script fits best)";
    }
  }
  return "";
}

std::string genericRelative(const fs::path& p, const fs::path& base) {
  return p.lexically_relative(base).generic_string();
}

// NAME.mel, NAME.glb...: a file Speak U2 writes, not a recording in a format batch does not take.
bool isOutputFormatFile(const fs::path& p) {
  const std::string n = core::asciiLower(p.filename().string());
  for (const auto& f : formats::allFormats()) {
    const std::string ext = core::asciiLower(f.extension);
    if (n.size() > ext.size() && n.compare(n.size() - ext.size(), ext.size(), ext) == 0) return true;
  }
  return false;
}

}  // namespace

const std::set<std::string>& audioExtensions() {
  static const std::set<std::string> kAudio = {".wav", ".flac", ".ogg", ".aif", ".aiff"};
  return kAudio;
}

bool isAudioExtension(const fs::path& p) {
  return audioExtensions().count(core::asciiLower(p.extension().string())) > 0;
}

const std::vector<std::string>& manifestSettingNames() {
  static const std::vector<std::string> kNames = {"fps",       "schema",   "map",
                                                   "dominance", "aligner",  "strategy",
                                                   "blendshape", "lexicon", "g2p",
                                                   "calibration", "lead-ms", "articulation",
                                                   "emotion", "language"};
  return kNames;
}

namespace {

// A manifest line's settings, columns cols[firstSetting...] (key=value), into `settings`.
// Returns why they are unusable ("" when they are fine); `settings` then holds those before.
std::string parseSettings(const std::vector<std::string>& cols, std::size_t firstSetting,
                          std::map<std::string, std::string>& settings) {
  for (std::size_t c = firstSetting; c < cols.size(); ++c) {
    if (cols[c].empty()) continue;
    const std::size_t eq = cols[c].find('=');
    if (eq == std::string::npos) return "column " + std::to_string(c + 1) + " '" + cols[c] + "' is not key=value";
    const std::string key = core::asciiLower(core::trimmed(cols[c].substr(0, eq)));
    const std::string value = core::trimmed(cols[c].substr(eq + 1));
    const auto& names = manifestSettingNames();
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      return "unknown setting '" + key + "' (known: " + core::joined(names, ", ") + ")";
    }
    if (value.empty()) return "setting '" + key + "' has no value";
    if (std::string error = settingValueError(key, value); !error.empty()) return error;
    // fps=30 ... fps=25: which one the line means is the user's call (the last one won).
    if (const auto seen = settings.find(key); seen != settings.end()) {
      return "setting '" + key + "' is given twice (" + key + "=" + seen->second + ", " + key + "=" + value +
             "); keep one";
    }
    settings[key] = value;
  }
  return "";
}

// One recording line of a manifest (`cols`: its trimmed fields): the item, with `error` set
// when the line is unusable (its name then "line-N" unless the line gave one).
BatchItem parseLine(const std::vector<std::string>& cols, std::size_t lineNo, const std::string& src,
                    const fs::path& base) {
  BatchItem item;
  item.origin = src + ": line " + std::to_string(lineNo);
  auto bad = [&](const std::string& what) {
    item.error = item.origin + ": " + what;
    if (item.name.empty()) item.name = "line-" + std::to_string(lineNo);
    return item;
  };
  // A line of the audio alone, or with script "-", has no script: its speech is recognised.
  const bool noScript = cols.size() < 2 || cols[1] == "-";
  if (!noScript && cols[1].empty()) {
    return bad("the script column (column 2) is empty; give the script file or the words themselves, or - to "
               "recognise the speech (columns are: audio<TAB>script[<TAB>name][<TAB>key=value...])");
  }
  if (cols[0].empty()) return bad("the audio column is empty");
  const fs::path audio = base / cols[0];
  item.audioPath = audio;
  item.name = fs::path(cols[0]).stem().generic_string();
  std::size_t firstSetting = 2;
  if (cols.size() >= 3 && cols[2].find('=') == std::string::npos) {
    if (!cols[2].empty() && cols[2] != "-") item.name = cols[2];
    firstSetting = 3;
  }
  if (const std::string settingError = parseSettings(cols, firstSetting, item.settings); !settingError.empty()) {
    return bad(settingError);
  }
  // A relative file a setting names is, like the audio and script columns, the manifest
  // folder's when it is there; else it is taken as given: a built-in name (map=sixteen-mouth,
  // schema=16) or a file of the folder batch runs in, which manifests relied on before.
  for (auto& [key, value] : item.settings) {
    if (key != "calibration" && key != "lexicon" && key != "map" && key != "schema") continue;
    std::error_code ec;
    if (base != "." && fs::path(value).is_relative() && fs::is_regular_file(base / value, ec)) {
      value = (base / value).string();
    }
  }
  if (const std::string problem = outputNameProblem(item.name); !problem.empty()) return bad(problem);
  // "./scene1/a" and "scene1//a" write scene1/a's files: one name, so the clash check sees it.
  item.name = fs::path(item.name).lexically_normal().generic_string();
  // Script: a file if it exists; a path that is no file is an error (the same rule as
  // --script, script_source.hpp); anything else is the script text itself.
  std::error_code ec;
  const ScriptSource script = noScript ? ScriptSource{} : resolveScriptValue(
      cols[1], base, "a script typed into the manifest must have no '/' and no file extension");
  if (noScript) {
    item.recognise = true;
  } else if (script.isFile) {
    item.scriptPath = script.path;
  } else if (!script.error.empty()) {
    item.scriptPath = base / cols[1];
    item.error = item.origin + ": " + script.error;
  } else {
    item.inlineScript = cols[1];
  }
  if (item.error.empty() && !fs::exists(audio, ec)) {
    item.error = item.origin + ": audio file " + audio.string() + " does not exist";
  } else if (item.error.empty() && fs::is_directory(audio, ec)) {
    item.error = item.origin + ": audio " + audio.string() + " is a folder, not an audio file; give the recording's file";
  }
  return item;
}

// Two lines writing the same outputs: one would overwrite the other's files (and its resume
// record), so the manifest is wrong as a whole and nothing runs until it is fixed (InputError).
void checkOutputNamesUnique(const BatchInputs& inputs) {
  std::map<std::string, const BatchItem*> firstByName;
  std::vector<std::string> clashes;
  for (const auto& item : inputs.items) {
    const auto [it, fresh] = firstByName.emplace(core::asciiLower(item.name), &item);
    if (!fresh) {
      clashes.push_back(item.origin + ": duplicate output name '" + item.name + "' (also used by " +
                        it->second->origin + ")");
    }
  }
  if (!clashes.empty()) {
    throw InputError("batch: " + core::joined(clashes, "; ") +
                     "; give each line its own name (third column) so their outputs do not "
                     "overwrite each other");
  }
}

}  // namespace

BatchInputs parseManifest(std::string_view text, const fs::path& manifestPath) {
  BatchInputs out;
  // A manifest piped in (/dev/stdin, /dev/fd/3, a named pipe) has no folder of its own: its
  // paths are the current folder's, not /dev's.
  std::error_code statusError;
  const fs::file_status status = fs::status(manifestPath, statusError);
  const bool streamed = fs::is_fifo(status) || fs::is_character_file(status);
  const fs::path base = manifestPath.has_parent_path() && !streamed ? manifestPath.parent_path() : fs::path(".");
  const std::string src = manifestPath.string();
  std::size_t lineNo = 0;
  std::size_t pos = 0;
  bool any = false;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (lineNo == 1 && line.size() >= 3 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    const std::string t = core::trimmed(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cols = trimmedFields(line);
    if (lineNo == 1 || !any) {
      if (core::asciiLower(cols[0]) == "audio" && cols.size() >= 2) continue;  // header line
    }
    any = true;
    out.items.push_back(parseLine(cols, lineNo, src, base));
  }
  if (out.items.empty()) {
    throw InputError("batch: " + src + ": the manifest lists no recordings (expected lines "
                     "audio<TAB>script[<TAB>name][<TAB>key=value...]; '#' starts a comment)");
  }
  checkOutputNamesUnique(out);
  std::stable_sort(out.items.begin(), out.items.end(),
                   [](const BatchItem& a, const BatchItem& b) { return a.name < b.name; });
  return out;
}

BatchInputs collectFolder(const fs::path& folder, const std::optional<fs::path>& exclude) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError("batch: " + folder.string() + ": no such folder");
  }
  std::map<std::string, fs::path> audio, scripts;  // by relative path without extension
  std::map<std::string, std::set<fs::path>> otherFiles;  // take.mp3: what a script may be for
  std::map<std::string, fs::path> outputNamedScripts;  // a.chart.txt: a script only if a.chart.wav is there
  std::map<std::string, fs::path> audioNamedFolders;   // a folder take.wav/: not the recording of take.txt
  std::vector<std::pair<std::string, fs::path>> audioDupes;
  const fs::path excludeCanon = exclude ? fs::weakly_canonical(*exclude, ec) : fs::path();
  fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec), end;
  if (ec) throw InputError("batch: " + folder.string() + ": cannot list: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw InputError("batch: " + folder.string() + ": cannot list: " + ec.message());
    const fs::path p = it->path();
    const std::string fname = p.filename().string();
    if (it->is_directory(ec)) {
      if (isAudioExtension(p)) audioNamedFolders.emplace(genericRelative(fs::path(p).replace_extension(), folder), p);
      if ((exclude && fs::weakly_canonical(p, ec) == excludeCanon) || (!fname.empty() && fname[0] == '.')) {
        it.disable_recursion_pending();
      }
      continue;
    }
    if (!fname.empty() && fname[0] == '.') continue;
    const std::string key = genericRelative(fs::path(p).replace_extension(), folder);
    if (isAudioExtension(p)) {
      if (!audio.emplace(key, p).second) audioDupes.emplace_back(key, p);
    } else if (core::asciiLower(p.extension().string()) == ".txt" && !isOwnOutput(p)) {
      scripts.emplace(key, p);
    } else if (core::asciiLower(p.extension().string()) == ".txt") {
      outputNamedScripts.emplace(key, p);
    } else if (!isOutputFormatFile(p)) {
      otherFiles[key].insert(p);
    }
  }
  // a.chart.txt is the chart batch writes for a.wav, but next to a.chart.wav it is that
  // recording's script.
  for (const auto& [key, path] : outputNamedScripts) {
    if (audio.count(key)) scripts.emplace(key, path);
  }
  BatchInputs out;
  for (const auto& [key, path] : audio) {
    BatchItem item;
    item.name = key;
    item.audioPath = path;
    item.origin = path.string();
    auto s = scripts.find(key);
    // Two recordings of one name (a.wav and a.flac): which one is the take is the user's call,
    // so neither is aligned (before, the one listed first was, and only the other failed).
    // (A structured binding cannot be captured before clang 16, which the fuzz build uses.)
    const std::string& name = key;
    const auto dupe = std::find_if(audioDupes.begin(), audioDupes.end(), [&](const auto& d) { return d.first == name; });
    if (dupe != audioDupes.end()) {
      item.error = "batch: " + path.string() + ": another audio file has the same name (" + dupe->second.string() +
                   "); outputs would clash, rename or remove one";
    } else if (s == scripts.end()) {
      item.recognise = true;  // no NAME.txt: the speech is recognised (sync without --script)
    } else {
      item.scriptPath = s->second;
    }
    out.items.push_back(std::move(item));
  }
  for (const auto& [key, path] : audioDupes) {
    BatchItem item;
    item.name = key;
    item.audioPath = path;
    item.origin = path.string();
    item.error = "batch: " + path.string() + ": another audio file has the same name (" +
                 audio[key].string() + "); outputs would clash, rename or remove one";
    out.items.push_back(std::move(item));
  }
  for (const auto& [key, path] : scripts) {
    if (audio.count(key)) continue;
    BatchItem item;
    item.name = key;
    item.scriptPath = path;
    item.origin = path.string();
    item.error = "batch: " + path.string() + ": script without a recording: expected " +
                 (fs::path(path).replace_extension(".wav")).string() + " (or .flac/.ogg/.aiff)";
    if (const auto folderNamed = audioNamedFolders.find(key); folderNamed != audioNamedFolders.end()) {
      item.error = "batch: " + path.string() + ": script without a recording: " + folderNamed->second.string() +
                   " is a folder, not an audio file; put the recording there under another name or rename the folder";
    }
    // take.mp3 next to take.txt: the recording is there, in a format a folder batch does not take.
    if (const auto other = otherFiles.find(key); other != otherFiles.end()) {
      std::vector<std::string> names, supported;
      for (const auto& o : other->second) names.push_back(o.string());
      for (const auto& e : audioExtensions()) supported.push_back(e);
      item.error = "batch: " + path.string() + ": script without a recording: " + core::joined(names, ", ") +
                   (names.size() == 1 ? " is" : " are") + " not in an audio format a folder batch takes (" +
                   core::joined(supported, " ") + "); convert it to WAV or FLAC, or list it in a manifest";
    }
    out.items.push_back(std::move(item));
  }
  if (out.items.empty()) {
    throw InputError("batch: " + folder.string() + ": no recordings found (expected NAME.wav with "
                     "NAME.txt next to it, or a manifest file)");
  }
  std::stable_sort(out.items.begin(), out.items.end(),
                   [](const BatchItem& a, const BatchItem& b) { return a.name < b.name; });
  markDuplicateNames(out);
  return out;
}

BatchInputs collectInputs(const fs::path& input, const std::optional<fs::path>& exclude) {
  std::error_code ec;
  if (fs::is_directory(input, ec)) return collectFolder(input, exclude);
  if (!fs::exists(input, ec)) {
    throw InputError("batch: " + input.string() + ": no such file or folder (give a folder of "
                     "NAME.wav + NAME.txt, or a manifest TSV)");
  }
  // A recording is not a manifest (it was read as one and refused for "control character 0x04").
  std::string head(4, '\0');
  if (fs::is_regular_file(input, ec)) std::ifstream(input, std::ios::binary).read(head.data(), 4);  // not a pipe's bytes
  if (isAudioExtension(input) || head == "RIFF" || head == "fLaC" || head == "OggS" || head == "FORM") {
    throw InputError("batch: " + input.string() + " is a recording, not a folder or a manifest: give the "
                     "folder of NAME.wav + NAME.txt files, a manifest TSV (audio<TAB>script lines), or "
                     "for one recording use speaku2 sync " + input.string() + " --script SCRIPT -o OUTDIR");
  }
  return parseManifest(core::readTextFile(input), input);
}

void markDuplicateNames(BatchInputs& inputs) {
  // Every item of a clashing name is refused, as for a.wav and a.flac: which one is the take is
  // the user's call (before, the first was aligned and only the later one failed).
  std::map<std::string, std::vector<BatchItem*>> byName;
  for (auto& item : inputs.items) byName[core::asciiLower(item.name)].push_back(&item);
  for (auto& [key, items] : byName) {
    if (items.size() < 2) continue;
    for (BatchItem* item : items) {
      if (!item->error.empty()) continue;
      std::vector<std::string> others;
      for (const BatchItem* o : items) {
        if (o != item) others.push_back(o->origin);
      }
      item->error = "batch: " + item->origin + ": duplicate output name '" + item->name + "' (also used by " +
                    core::joined(others, ", ") + "; names differing only in case clash on macOS and "
                    "Windows shares); rename one of them";
    }
  }
}

}  // namespace speaku2::pipeline
