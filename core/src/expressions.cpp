// Emotions, expression targets, the layer's parameters and expression maps, read from
// core/data/ (docs/emotions.md).
#include "speaku2/core/expressions.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/timing.hpp"
#include "speaku2/core/viseme_schema.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

using detail::parseNumber;
using detail::splitFields;
using detail::splitLines;
using detail::trim;

constexpr std::string_view kTargetsFile = "expressions/targets.tsv";
constexpr std::string_view kParamsFile = "expressions/layer.tsv";
constexpr std::string_view kEmotionDir = "emotions/";
constexpr std::string_view kMapDir = "expressions/maps/";

InputError failAt(std::string_view what, std::string_view source, std::size_t line, const std::string& message) {
  return InputError(std::string(what) + ": " + std::string(source) + ": line " + std::to_string(line) + ": " +
                    message);
}

bool isComment(std::string_view t) { return t.empty() || t.front() == '#'; }

std::optional<ExpressionRole> roleFromName(std::string_view s) {
  if (s == "brow") return ExpressionRole::Brow;
  if (s == "eye") return ExpressionRole::Eye;
  if (s == "blink") return ExpressionRole::Blink;
  if (s == "cheek") return ExpressionRole::Cheek;
  if (s == "mouth") return ExpressionRole::Mouth;
  if (s == "nose") return ExpressionRole::Nose;
  return std::nullopt;
}

std::vector<ExpressionTarget> parseTargets(std::string_view text, std::string_view source) {
  std::vector<ExpressionTarget> out;
  for (const auto& line : splitLines(text)) {
    if (isComment(trim(line.text))) continue;
    const auto f = splitFields(line.text, '\t');
    if (f.size() < 2) throw failAt("expressions", source, line.number, "expected target<TAB>role<TAB>note");
    const std::string name(trim(f[0]));
    const auto role = roleFromName(trim(f[1]));
    if (!isValidTargetName(name)) throw failAt("expressions", source, line.number, "invalid target name '" + name + "'");
    if (!role) {
      throw failAt("expressions", source, line.number,
                   "unknown role '" + std::string(trim(f[1])) + "' (brow, eye, blink, cheek, mouth, nose)");
    }
    for (const auto& t : out) {
      if (t.name == name) throw failAt("expressions", source, line.number, "target '" + name + "' listed twice");
    }
    out.push_back({name, *role});
  }
  return out;
}

std::optional<std::size_t> targetIndex(std::string_view name) {
  const auto& targets = expressionTargets();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (targets[i].name == name) return i;
  }
  return std::nullopt;
}

std::string targetList() {
  std::vector<std::string> names;
  for (const auto& t : expressionTargets()) names.push_back(t.name);
  return joined(names, ", ");
}

}  // namespace

const std::vector<ExpressionTarget>& expressionTargets() {
  static const std::vector<ExpressionTarget> targets = [] {
    const auto text = embeddedData(kTargetsFile);
    if (!text) throw Error("expressions: built-in " + std::string(kTargetsFile) + " is missing");
    return parseTargets(*text, kTargetsFile);
  }();
  return targets;
}

EmotionPose parseEmotionPose(std::string_view text, std::string_view name, std::string_view sourceName) {
  EmotionPose pose;
  pose.name = asciiLower(name);
  pose.weights.assign(expressionTargets().size(), 0.0);
  std::vector<bool> seen(pose.weights.size(), false);
  for (const auto& line : splitLines(text)) {
    const std::string_view t = trim(line.text);
    if (isComment(t)) continue;
    const auto f = splitFields(line.text, '\t');
    if (f.size() != 2) throw failAt("emotions", sourceName, line.number, "expected target<TAB>weight or @aliases<TAB>names");
    const std::string key(trim(f[0]));
    if (key == "@aliases") {
      for (const auto& a : splitFields(f[1], ',')) {
        if (!trim(a).empty()) pose.aliases.push_back(asciiLower(trim(a)));
      }
      continue;
    }
    const auto index = targetIndex(key);
    if (!index) {
      throw failAt("emotions", sourceName, line.number,
                   "unknown expression target '" + key + "' (known: " + targetList() + ")");
    }
    const auto w = parseNumber(trim(f[1]));
    if (!w || *w < 0.0 || *w > 1.0) {
      throw failAt("emotions", sourceName, line.number,
                   "weight of " + key + " must be a number in [0, 1], got '" + std::string(trim(f[1])) + "'");
    }
    if (seen[*index]) throw failAt("emotions", sourceName, line.number, "target " + key + " given twice");
    seen[*index] = true;
    pose.weights[*index] = *w;
  }
  return pose;
}

const std::vector<EmotionPose>& builtinEmotions() {
  static const std::vector<EmotionPose> emotions = [] {
    std::vector<EmotionPose> out;
    std::set<std::string> names;
    for (const auto& path : embeddedDataList(kEmotionDir)) {
      const std::filesystem::path p(path);
      if (p.extension() != ".tsv") continue;
      EmotionPose pose = parseEmotionPose(*embeddedData(path), p.stem().string(), path);
      for (const auto& n : pose.aliases) {
        if (!names.insert(n).second) throw Error("emotions: " + path + ": alias '" + n + "' names another emotion too");
      }
      if (!names.insert(pose.name).second) throw Error("emotions: " + path + ": '" + pose.name + "' is another's alias");
      out.push_back(std::move(pose));
    }
    return out;
  }();
  return emotions;
}

const EmotionPose* findEmotion(std::string_view tag) {
  const std::string lower = asciiLower(trim(tag));
  for (const auto& e : builtinEmotions()) {
    if (e.name == lower || std::find(e.aliases.begin(), e.aliases.end(), lower) != e.aliases.end()) return &e;
  }
  return nullptr;
}

ExpressionParams parseExpressionParams(std::string_view text, std::string_view sourceName) {
  ExpressionParams p;
  for (const auto& line : splitLines(text)) {
    const std::string_view t = trim(line.text);
    if (isComment(t)) continue;
    const auto f = splitFields(line.text, '\t');
    if (f.size() != 2 || t.front() != '@') throw failAt("expressions", sourceName, line.number, "expected @setting<TAB>value");
    const std::string name(trim(f[0]).substr(1));
    const std::string_view value = trim(f[1]);
    if (name == "question_emotion") {
      if (!findEmotion(value)) throw failAt("expressions", sourceName, line.number, "unknown emotion '" + std::string(value) + "'");
      p.questionEmotion = asciiLower(value);
      continue;
    }
    const auto v = parseNumber(value);
    if (!v || *v < 0.0) {
      throw failAt("expressions", sourceName, line.number,
                   "setting @" + name + " needs a number >= 0, got '" + std::string(value) + "'");
    }
    if (name == "onset_ms") p.onsetSec = *v / 1000.0;
    else if (name == "decay_ms") p.decaySec = *v / 1000.0;
    else if (name == "crossfade_ms") p.crossfadeSec = *v / 1000.0;
    else if (name == "blink_min_sec") p.blinkMinSec = *v;
    else if (name == "blink_max_sec") p.blinkMaxSec = *v;
    else if (name == "blink_min_ms") p.blinkMinDurSec = *v / 1000.0;
    else if (name == "blink_max_ms") p.blinkMaxDurSec = *v / 1000.0;
    else if (name == "blink_close_share") p.blinkCloseShare = *v;
    else if (name == "blink_snap_sec") p.blinkSnapSec = *v;
    else if (name == "blink_pause_ms") p.blinkPauseSec = *v / 1000.0;
    else if (name == "question_intensity") p.questionIntensity = *v;
    else if (name == "question_words") p.questionWords = static_cast<int>(std::lround(*v));
    else if (name == "prosody_semitones") p.prosodySemitones = *v;
    else if (name == "prosody_db") p.prosodyDb = *v;
    else if (name == "prosody_threshold") p.prosodyThreshold = *v;
    else if (name == "prosody_min_word_ms") p.prosodyMinWordSec = *v / 1000.0;
    else if (name == "prosody_min_gap_sec") p.prosodyMinGapSec = *v;
    else if (name == "prosody_brow") p.prosodyBrow = *v;
    else if (name == "prosody_onset_ms") p.prosodyOnsetSec = *v / 1000.0;
    else if (name == "prosody_decay_ms") p.prosodyDecaySec = *v / 1000.0;
    else throw failAt("expressions", sourceName, line.number, "unknown setting @" + name);
  }
  if (p.blinkMinSec <= 0.0 || p.blinkMinSec > p.blinkMaxSec || p.blinkMinDurSec <= 0.0 ||
      p.blinkMinDurSec > p.blinkMaxDurSec || p.blinkCloseShare <= 0.0 || p.blinkCloseShare >= 1.0 ||
      p.questionIntensity > 1.0 || p.prosodySemitones <= 0.0 || p.prosodyDb <= 0.0 || p.prosodyBrow > 1.0) {
    throw InputError("expressions: " + std::string(sourceName) +
                     ": blink limits must satisfy 0 < min <= max, 0 < blink_close_share < 1, "
                     "question_intensity <= 1, prosody_semitones and prosody_db > 0, prosody_brow <= 1");
  }
  return p;
}

const ExpressionParams& expressionParams() {
  static const ExpressionParams params = [] {
    const auto text = embeddedData(kParamsFile);
    if (!text) throw Error("expressions: built-in " + std::string(kParamsFile) + " is missing");
    return parseExpressionParams(*text, kParamsFile);
  }();
  return params;
}

ExpressionMap defaultExpressionMap() {
  ExpressionMap m;
  for (const auto& t : expressionTargets()) m.targets.push_back(t.name);
  return m;
}

ExpressionMap parseExpressionMap(std::string_view text, std::string_view sourceName) {
  ExpressionMap m = defaultExpressionMap();
  std::vector<bool> seen(m.targets.size(), false);
  for (const auto& line : splitLines(text)) {
    if (isComment(trim(line.text))) continue;
    const auto f = splitFields(line.text, '\t');
    if (f.size() != 2) throw failAt("expression map", sourceName, line.number, "expected expression<TAB>target");
    const std::string key(trim(f[0]));
    const std::string target(trim(f[1]));
    const auto index = targetIndex(key);
    if (!index) {
      throw failAt("expression map", sourceName, line.number,
                   "unknown expression target '" + key + "' (known: " + targetList() + ")");
    }
    if (seen[*index]) throw failAt("expression map", sourceName, line.number, key + " mapped twice");
    if (target != "-" && !isValidTargetName(target)) {
      throw failAt("expression map", sourceName, line.number,
                   "invalid target name '" + target + "' (letters, digits and '_'; '-' for none)");
    }
    seen[*index] = true;
    m.targets[*index] = target == "-" ? std::string() : target;
  }
  std::set<std::string> used;
  for (const auto& t : m.targets) {
    if (!t.empty() && !used.insert(t).second) {
      throw InputError("expression map: " + std::string(sourceName) + ": target '" + t +
                       "' stands for two expression targets");
    }
  }
  return m;
}

std::vector<std::string> builtinExpressionMapNames() {
  std::vector<std::string> names;
  for (const auto& m : embeddedDataList(kMapDir)) names.push_back(std::filesystem::path(m).stem().string());
  return names;
}

ExpressionMap loadExpressionMap(const std::filesystem::path& pathOrName) {
  std::error_code ec;
  if (std::filesystem::exists(pathOrName, ec)) {
    return parseExpressionMap(readTextFile(pathOrName), pathOrName.string());
  }
  const std::string embedded = std::string(kMapDir) + pathOrName.string() + ".tsv";
  if (const auto content = embeddedData(embedded)) return parseExpressionMap(*content, embedded);
  throw InputError("expression map " + pathOrName.string() +
                   ": no such file and no built-in map of that name (built-in: " +
                   joined(builtinExpressionMapNames(), ", ") + "); give a map file (docs/emotions.md)");
}

std::optional<EmotionTag> parseEmotionTag(std::string_view text) {
  const std::string_view t = trim(text);
  const std::size_t colon = t.find(':');
  EmotionTag tag;
  const auto emotion = canonicalEmotion(trim(t.substr(0, colon)));
  if (!emotion) return std::nullopt;
  tag.emotion = *emotion;
  if (colon != std::string_view::npos) {
    const auto v = parseNumber(trim(t.substr(colon + 1)));
    if (!v || *v < 0.0 || *v > 1.0) return std::nullopt;
    tag.intensity = *v;
  }
  return tag;
}

std::string formatEmotionTag(const std::string& emotion, std::optional<double> intensity, bool capitalise) {
  std::string out = emotion.empty() ? (capitalise ? "None" : "none") : emotion;
  if (capitalise && out[0] >= 'a' && out[0] <= 'z') out[0] = static_cast<char>(out[0] - 'a' + 'A');
  if (intensity) out += ":" + detail::formatDecimal(*intensity, 0);
  return out;
}

}  // namespace speaku2::core
