#include "speaku2/core/timing_io.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

using detail::formatDecimal;
using detail::formatSeconds;
using detail::parseNumber;
using detail::trim;

constexpr std::string_view kJsonFormatName = "speaku2.timing";
constexpr int kJsonVersion = 1;

std::string at(std::string_view source, std::size_t line) {
  return "timing: " + std::string(source) + ": line " + std::to_string(line) + ": ";
}

std::string emotionList() {
  // Listed once each, by name (aliases are accepted too), neutral first as the rest face.
  std::vector<std::string> listed{"neutral"};
  for (const auto& e : builtinEmotions()) {
    if (e.name != "neutral") listed.push_back(e.name);
  }
  return joined(listed, ", ");
}

void checkUtf8(std::string_view text, std::string_view source) {
  if (const auto bad = detail::firstInvalidUtf8(text)) {
    const std::size_t lineStart = text.rfind('\n', *bad == 0 ? 0 : *bad - 1);
    const std::size_t column = lineStart == std::string_view::npos || *bad == 0 ? *bad + 1 : *bad - lineStart;
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(text[*bad]));
    throw InputError(at(source, detail::lineOfOffset(text, *bad)) + "text is not UTF-8 (byte " +
                     std::to_string(column) + " of the line is " + hex + "); save the chart as UTF-8");
  }
}

void checkFps(double fps) {
  if (!(fps >= kMinFps && fps <= kMaxFps)) {
    throw InvalidArgument("timing: fps must be a number of frames per second in [" +
                          formatDecimal(kMinFps, 0) + ", " + formatDecimal(kMaxFps, 0) + "], got " +
                          (std::isfinite(fps) && std::abs(fps) < 1e9 ? formatDecimal(fps, 0) : "out of range"));
  }
}

/// A chart time (seconds) within one day: frame numbers of any fps up to kMaxFps then fit an int.
void checkWithinADay(double sec, std::string_view what, std::string_view value, const std::string& where) {
  if (sec > kMaxChartSec) {
    // 1e308 is "more than a million hours", not a number of 305 digits.
    const double hours = sec / 3600.0;
    throw InputError(where + std::string(what) + " " + std::string(trim(value)) + " is " +
                     (hours < 1e6 ? formatDecimal(hours, 0) : std::string("more than a million")) +
                     " hours into the recording, beyond the " +
                     formatDecimal(kMaxChartSec / 3600.0, 0) +
                     " hours a chart can hold; check the number (a frame typed as seconds?)");
  }
}

bool skippable(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

/// A time field: a non-negative number. `what` is "start frame", "end time"...
double parseTime(std::string_view field, std::string_view what, const std::string& where) {
  const auto value = parseNumber(field);
  if (!value) {
    throw InputError(where + std::string(what) + " '" + std::string(trim(field)) +
                     "' is not a number");
  }
  if (*value < 0.0) {
    throw InputError(where + std::string(what) + " " + std::string(trim(field)) +
                     " is negative; times start at 0");
  }
  return *value;
}

EmotionTag parseEmotion(std::string_view field, const std::string& where) {
  const auto tag = parseEmotionTag(field);
  if (!tag) {
    if (!canonicalEmotion(trim(field.substr(0, field.find(':'))))) {
      throw InputError(where + "unknown emotion '" + std::string(trim(field)) +
                       "'; valid ones are None, " + emotionList());
    }
    throw InputError(where + "emotion '" + std::string(trim(field)) +
                     "': the intensity after ':' must be a number in [0, 1] (Happy:0.5)");
  }
  return *tag;
}

double parseDominance(std::string_view field, const std::string& where) {
  const auto value = parseNumber(field);
  if (!value || *value < 0.0 || *value > 1.0) {
    throw InputError(where + "dominance '" + std::string(trim(field)) +
                     "' is not a number in [0, 1]");
  }
  return *value;
}

void checkOrder(const TimedWord& w, std::string_view unit, double start, double end,
                const std::string& where) {
  if (end < start) {
    throw InputError(where + "end " + std::string(unit) + " " + formatDecimal(end, 0) +
                     " is before start " + std::string(unit) + " " + formatDecimal(start, 0) +
                     " for '" + w.text + "'");
  }
}

void checkWordText(const TimedWord& w, char separator, std::string_view format) {
  if (w.text.find(separator) != std::string::npos || w.text.find('\n') != std::string::npos) {
    throw InvalidArgument("timing: word '" + w.text + "' cannot be written as " +
                          std::string(format) + ": it contains the column separator or a line break");
  }
}

}  // namespace

ChartFormat detectChartFormat(const std::filesystem::path& path, std::string_view content) {
  const std::string ext = path.extension().string();
  if (ext == ".json") return ChartFormat::Json;
  if (ext == ".tsv") return ChartFormat::Tsv;
  for (const auto& line : detail::splitLines(content)) {
    if (skippable(line.text)) continue;
    const std::string_view t = trim(line.text);
    if (t.front() == '{') return ChartFormat::Json;
    const auto fields = detail::splitFields(line.text, '\t');
    if (fields.size() >= 3 && parseNumber(fields[0])) return ChartFormat::Tsv;
    return ChartFormat::Thesis;
  }
  return ChartFormat::Thesis;
}

namespace {

TimingChart thesisChart(std::string_view text, double fps, std::string_view sourceName,
                        std::vector<std::string>* places) {
  checkFps(fps);
  checkUtf8(text, sourceName);
  TimingChart chart;
  for (const auto& line : detail::splitLines(text)) {
    if (skippable(line.text)) continue;
    const std::string where = at(sourceName, line.number);
    const auto fields = detail::splitFields(line.text, '\\');
    if (fields.size() < 3 || fields.size() > 5) {
      throw InputError(where + "expected word\\start\\end\\emotion (3 to 5 backslash-separated "
                       "fields), found " + std::to_string(fields.size()) + " in '" +
                       std::string(line.text) + "'");
    }
    TimedWord w;
    w.text = std::string(trim(fields[0]));
    if (w.text.empty()) throw InputError(where + "empty word before start frame " + std::string(trim(fields[1])));
    const double startFrame = parseTime(fields[1], "start frame", where);
    const double endFrame = parseTime(fields[2], "end frame", where);
    checkOrder(w, "frame", startFrame, endFrame, where);
    w.startSec = frameToSeconds(startFrame, fps);
    w.endSec = frameToSeconds(endFrame, fps);
    checkWithinADay(w.startSec, "start frame", fields[1], where);
    checkWithinADay(w.endSec, "end frame", fields[2], where);
    if (fields.size() >= 4) {
      const EmotionTag tag = parseEmotion(fields[3], where);
      w.emotion = tag.emotion;
      w.emotionIntensity = tag.intensity;
    }
    if (fields.size() == 5) w.dominance = parseDominance(fields[4], where);
    chart.words.push_back(std::move(w));
    if (places) places->push_back("line " + std::to_string(line.number));
  }
  return chart;
}

TimingChart tsvChart(std::string_view text, std::string_view sourceName, std::vector<std::string>* places) {
  checkUtf8(text, sourceName);
  TimingChart chart;
  for (const auto& line : detail::splitLines(text)) {
    if (skippable(line.text) || line.text.front() == '\\') continue;
    const std::string where = at(sourceName, line.number);
    const auto fields = detail::splitFields(line.text, '\t');
    if (fields.size() < 3 || fields.size() > 5) {
      throw InputError(where + "expected start<TAB>end<TAB>word (3 to 5 tab-separated columns), "
                       "found " + std::to_string(fields.size()) + " in '" + std::string(line.text) + "'");
    }
    TimedWord w;
    w.text = std::string(trim(fields[2]));
    if (w.text.empty()) throw InputError(where + "empty word at start time " + std::string(trim(fields[0])));
    w.startSec = parseTime(fields[0], "start time", where);
    w.endSec = parseTime(fields[1], "end time", where);
    checkWithinADay(w.startSec, "start time", fields[0], where);
    checkWithinADay(w.endSec, "end time", fields[1], where);
    checkOrder(w, "time", w.startSec, w.endSec, where);
    bool haveEmotion = false;
    for (std::size_t c = 3; c < fields.size(); ++c) {
      const std::string_view field = trim(fields[c]);
      const std::string col = "column " + std::to_string(c + 1) + " ";
      if (parseNumber(field)) {
        if (w.dominance) throw InputError(where + col + "is a second dominance '" + std::string(field) + "'");
        w.dominance = parseDominance(field, where);
      } else if (const auto emotion = parseEmotionTag(field)) {
        if (haveEmotion) throw InputError(where + col + "is a second emotion '" + std::string(field) + "'");
        w.emotion = emotion->emotion;
        w.emotionIntensity = emotion->intensity;
        haveEmotion = true;
      } else {
        throw InputError(where + col + "'" + std::string(field) + "' is neither a dominance in "
                         "[0, 1] nor an emotion (None, " + emotionList() + ")");
      }
    }
    chart.words.push_back(std::move(w));
    if (places) places->push_back("line " + std::to_string(line.number));
  }
  return chart;
}

using nlohmann::json;

/// Errors inside a parsed JSON document name the JSON path; the line is not known any more.
struct JsonReader {
  std::string_view source;

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw InputError("timing: " + std::string(source) + ": " + path + ": " + what);
  }
  const json& member(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) fail(path, std::string("missing \"") + key + "\"");
    return obj.at(key);
  }
  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number, found " + v.dump());
    return v.get<double>();
  }
  double time(const json& v, const std::string& path) const {
    const double t = number(v, path);
    if (t < 0.0) fail(path, "time " + v.dump() + " is negative; times start at 0");
    if (t > kMaxChartSec) {
      fail(path, "time " + v.dump() + " is beyond the " + formatDecimal(kMaxChartSec / 3600.0, 0) +
                     " hours a chart can hold; check the number");
    }
    return t;
  }
  double unit(const json& v, const std::string& path) const {
    const double x = number(v, path);
    if (x < 0.0 || x > 1.0) fail(path, v.dump() + " is not in [0, 1]");
    return x;
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string, found " + v.dump());
    return v.get<std::string>();
  }
};

TimingChart jsonChart(std::string_view text, std::string_view sourceName, std::vector<std::string>* places) {
  checkUtf8(text, sourceName);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(at(sourceName, detail::lineOfOffset(text, e.byte > 0 ? e.byte - 1 : 0)) +
                     "not valid JSON: " + e.what());
  } catch (const json::exception& e) {  // a number too large for a double (1e400): out_of_range.406
    throw InputError("timing: " + std::string(sourceName) + ": not a chart JSON can hold: " + e.what() +
                     "; check the numbers");
  }
  const JsonReader r{sourceName};
  if (!doc.is_object()) r.fail("(top level)", "expected an object with \"version\" and \"words\"");
  if (doc.contains("format") && r.string(doc["format"], "format") != kJsonFormatName) {
    r.fail("format", "expected \"" + std::string(kJsonFormatName) + "\", found " + doc["format"].dump());
  }
  const json& version = r.member(doc, "(top level)", "version");
  if (!version.is_number_integer() || version.get<int>() != kJsonVersion) {
    r.fail("version", "unsupported version " + version.dump() + "; this reader knows version " +
                          std::to_string(kJsonVersion));
  }
  const json& words = r.member(doc, "(top level)", "words");
  if (!words.is_array()) r.fail("words", "expected an array");
  TimingChart chart;
  if (doc.contains("language")) chart.language = std::string(r.string(doc["language"], "language"));
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string path = "words[" + std::to_string(i) + "]";
    const json& jw = words[i];
    if (!jw.is_object()) r.fail(path, "expected an object");
    TimedWord w;
    w.text = std::string(trim(r.string(r.member(jw, path, "word"), path + ".word")));
    if (w.text.empty()) r.fail(path + ".word", "empty word");
    w.startSec = r.time(r.member(jw, path, "start"), path + ".start");
    w.endSec = r.time(r.member(jw, path, "end"), path + ".end");
    if (w.endSec < w.startSec) {
      r.fail(path, "end time " + formatDecimal(w.endSec, 0) + " is before start time " +
                       formatDecimal(w.startSec, 0) + " for '" + w.text + "'");
    }
    if (jw.contains("dominance") && !jw["dominance"].is_null()) {
      w.dominance = r.unit(jw["dominance"], path + ".dominance");
    }
    if (jw.contains("emotion")) {
      const std::string tag = r.string(jw["emotion"], path + ".emotion");
      const auto emotion = parseEmotionTag(tag);
      if (!emotion) r.fail(path + ".emotion", "unknown emotion '" + tag + "'; valid ones are None, " + emotionList());
      w.emotion = emotion->emotion;
      w.emotionIntensity = emotion->intensity;
    }
    if (jw.contains("intensity") && !jw["intensity"].is_null()) {
      w.emotionIntensity = r.unit(jw["intensity"], path + ".intensity");
    }
    if (jw.contains("confidence")) w.confidence = r.unit(jw["confidence"], path + ".confidence");
    if (jw.contains("source")) {
      const std::string name = r.string(jw["source"], path + ".source");
      const auto source = timingSourceFromString(name);
      if (!source) r.fail(path + ".source", "unknown source '" + name + "' (manual, energy, acoustic, fallback, locked)");
      w.source = *source;
    }
    if (jw.contains("flagged")) {
      if (!jw["flagged"].is_boolean()) r.fail(path + ".flagged", "expected true or false");
      w.flagged = jw["flagged"].get<bool>();
    }
    chart.words.push_back(std::move(w));
    if (places) places->push_back(path);
  }
  if (doc.contains("phones")) {
    const json& phones = doc["phones"];
    if (!phones.is_array()) r.fail("phones", "expected an array");
    for (std::size_t i = 0; i < phones.size(); ++i) {
      const std::string path = "phones[" + std::to_string(i) + "]";
      const json& jp = phones[i];
      if (!jp.is_object()) r.fail(path, "expected an object");
      TimedPhone p;
      p.phone = r.string(r.member(jp, path, "phone"), path + ".phone");
      if (p.phone.empty()) r.fail(path + ".phone", "empty phone");
      p.startSec = r.time(r.member(jp, path, "start"), path + ".start");
      p.endSec = r.time(r.member(jp, path, "end"), path + ".end");
      if (p.endSec < p.startSec) r.fail(path, "end time is before start time");
      if (jp.contains("word")) {
        const json& wi = jp["word"];
        if (!wi.is_number_integer() || wi.get<long long>() < -1 ||
            wi.get<long long>() >= static_cast<long long>(chart.words.size())) {
          r.fail(path + ".word", "expected an index into words (or -1), found " + wi.dump());
        }
        p.wordIndex = wi.get<int>();
      }
      if (jp.contains("confidence")) p.confidence = r.unit(jp["confidence"], path + ".confidence");
      chart.phones.push_back(std::move(p));
    }
  }
  return chart;
}

}  // namespace

TimingChart parseThesisChart(std::string_view text, double fps, std::string_view sourceName) {
  return thesisChart(text, fps, sourceName, nullptr);
}

TimingChart parseTsvChart(std::string_view text, std::string_view sourceName) {
  return tsvChart(text, sourceName, nullptr);
}

TimingChart parseJsonChart(std::string_view text, std::string_view sourceName) {
  return jsonChart(text, sourceName, nullptr);
}

TimingChart parseChart(std::string_view text, ChartFormat format, double fps,
                       std::string_view sourceName) {
  return parseChart(text, format, fps, sourceName, nullptr);
}

TimingChart parseChart(std::string_view text, ChartFormat format, double fps,
                       std::string_view sourceName, std::vector<std::string>* wordPlaces) {
  if (wordPlaces) wordPlaces->clear();
  switch (format) {
    case ChartFormat::Thesis: return thesisChart(text, fps, sourceName, wordPlaces);
    case ChartFormat::Tsv: return tsvChart(text, sourceName, wordPlaces);
    case ChartFormat::Json: return jsonChart(text, sourceName, wordPlaces);
  }
  throw InvalidArgument("timing: unknown chart format");
}

TimingChart readChart(const std::filesystem::path& path, double fps) {
  const std::string text = readTextFile(path, "timing", "save the chart as UTF-8");
  return parseChart(text, detectChartFormat(path, text), fps, path.string());
}

std::string formatThesisChart(const TimingChart& chart, double fps) {
  checkFps(fps);
  std::string out;
  for (const auto& w : chart.words) {
    checkWordText(w, '\\', "a thesis chart");
    out += w.text + "\\" + std::to_string(secondsToFrame(w.startSec, fps)) + "\\" +
           std::to_string(secondsToFrame(w.endSec, fps)) + "\\" +
           formatEmotionTag(w.emotion, w.emotionIntensity, true);
    if (w.dominance) out += "\\" + formatDecimal(*w.dominance, 1);
    out += "\n";
  }
  return out;
}

std::string formatWordsTsv(const TimingChart& chart) {
  std::string out;
  for (const auto& w : chart.words) {
    checkWordText(w, '\t', "TSV");
    out += formatSeconds(w.startSec) + "\t" + formatSeconds(w.endSec) + "\t" + w.text;
    if (w.dominance) out += "\t" + formatDecimal(*w.dominance, 1);
    if (!w.emotion.empty() || w.emotionIntensity) out += "\t" + formatEmotionTag(w.emotion, w.emotionIntensity, false);
    out += "\n";
  }
  return out;
}

std::string formatPhonesTsv(const TimingChart& chart) {
  std::string out;
  for (const auto& p : chart.phones) {
    out += formatSeconds(p.startSec) + "\t" + formatSeconds(p.endSec) + "\t" + p.phone + "\n";
  }
  return out;
}

namespace {

/// One JSON object as `"key": value` members, laid out like nlohmann's dump(2) at `indent`.
/// Written by hand, not with nlohmann::json::dump, because that one's Grisu2 number output is
/// not always the shortest (43.011571 came out as 43.011571000000004).
class JsonObjectWriter {
 public:
  explicit JsonObjectWriter(std::string indent) : indent_(std::move(indent)) {}
  JsonObjectWriter& raw(std::string_view key, const std::string& value) {
    out_ += (out_.empty() ? "" : ",\n") + indent_ + "  " + nlohmann::json(key).dump() + ": " + value;
    return *this;
  }
  JsonObjectWriter& string(std::string_view key, std::string_view value) {
    return raw(key, nlohmann::json(value).dump());
  }
  std::string done() const { return indent_ + "{\n" + out_ + "\n" + indent_ + "}"; }

 private:
  std::string indent_;
  std::string out_;
};

/// Shortest decimal that reads back exactly, with a point (1 -> "1.0"), as JSON numbers.
std::string jsonNumber(double x) { return formatDecimal(x, 1); }

/// Confidences are estimates: three decimals say all they mean (0.901, not 0.9011776325981627).
std::string jsonConfidence(double c) { return jsonNumber(std::round(c * 1000.0) / 1000.0); }

std::string jsonArray(const std::vector<std::string>& items) {
  if (items.empty()) return "[]";
  std::string out = "[\n";
  for (std::size_t i = 0; i < items.size(); ++i) out += items[i] + (i + 1 < items.size() ? ",\n" : "\n");
  return out + "  ]";
}

}  // namespace

std::string formatJsonChart(const TimingChart& chart) {
  std::vector<std::string> words;
  for (const auto& w : chart.words) {
    JsonObjectWriter jw("    ");
    // Seconds as in the TSV (microseconds, 3 to 6 decimals), so 0.0075 is not written
    // 0.007500000000000001 and a file read and written again is byte-identical.
    jw.string("word", w.text).raw("start", formatSeconds(w.startSec)).raw("end", formatSeconds(w.endSec));
    if (w.dominance) jw.raw("dominance", jsonNumber(*w.dominance));
    if (!w.emotion.empty()) jw.string("emotion", w.emotion);
    if (w.emotionIntensity) jw.raw("intensity", jsonNumber(*w.emotionIntensity));
    jw.raw("confidence", jsonConfidence(w.confidence))
        .string("source", toString(w.source))
        .raw("flagged", w.flagged ? "true" : "false");
    words.push_back(jw.done());
  }
  JsonObjectWriter doc("");
  doc.string("format", kJsonFormatName)
      .raw("version", std::to_string(kJsonVersion));
  if (!chart.language.empty() && chart.language != "en") doc.string("language", chart.language);
  doc.raw("words", jsonArray(words));
  if (!chart.phones.empty()) {
    std::vector<std::string> phones;
    for (const auto& p : chart.phones) {
      JsonObjectWriter jp("    ");
      jp.string("phone", p.phone)
          .raw("start", formatSeconds(p.startSec))
          .raw("end", formatSeconds(p.endSec))
          .raw("word", std::to_string(p.wordIndex))
          .raw("confidence", jsonConfidence(p.confidence));
      phones.push_back(jp.done());
    }
    doc.raw("phones", jsonArray(phones));
  }
  return doc.done() + "\n";
}

std::string formatChart(const TimingChart& chart, ChartFormat format, double fps) {
  switch (format) {
    case ChartFormat::Thesis: return formatThesisChart(chart, fps);
    case ChartFormat::Tsv: return formatWordsTsv(chart);
    case ChartFormat::Json: return formatJsonChart(chart);
  }
  throw InvalidArgument("timing: unknown chart format");
}

}  // namespace speaku2::core
