// Batch summary (TSV and JSON), shard merging, and the per-item records --resume reads.
#include <algorithm>
#include <cstdio>
#include <map>
#include <tuple>
#include <nlohmann/json.hpp>
#include <sstream>

#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/batch.hpp"

namespace speaku2::pipeline {
namespace {

using nlohmann::json;

const std::vector<std::string>& tsvColumns() {
  static const std::vector<std::string> kColumns = {
      "name",    "status", "resumed", "audio_sec", "processing_sec", "aligner", "mean_confidence",
      "flagged", "words",  "audio",   "input_hash", "outputs",       "error", "notes"};
  return kColumns;
}



json recordToJson(const BatchRecord& r) {
  json j{{"name", r.name},
              {"status", r.status},
              {"resumed", r.resumed},
              {"audio", r.audio},
              {"audio_sec", r.audioSec},
              {"processing_sec", r.processingSec},
              {"aligner", r.aligner},
              {"mean_confidence", r.meanConfidence},
              {"flagged", r.flaggedWords},
              {"words", r.words},
              {"input_hash", r.inputHash},
              {"outputs", r.outputs},
              {"error", r.error},
              {"notes", r.notes}};
  // Named only when not English, so English summaries are what they were.
  if (!r.language.empty()) j["language"] = r.language;
  return j;
}

BatchRecord recordFromJson(const json& j) {
  BatchRecord r;
  r.name = j.at("name").get<std::string>();
  r.status = j.at("status").get<std::string>();
  r.resumed = j.value("resumed", false);
  r.audio = j.value("audio", "");
  r.audioSec = j.value("audio_sec", 0.0);
  r.processingSec = j.value("processing_sec", 0.0);
  r.aligner = j.value("aligner", "");
  r.language = j.value("language", "");
  r.meanConfidence = j.value("mean_confidence", 0.0);
  r.flaggedWords = j.value("flagged", 0);
  r.words = j.value("words", 0);
  r.inputHash = j.value("input_hash", "");
  r.outputs = j.value("outputs", std::vector<std::string>{});
  r.error = j.value("error", "");
  r.notes = j.value("notes", std::vector<std::string>{});
  if (r.status != "ok" && r.status != "failed") {
    throw InputError("status '" + r.status + "' of '" + r.name + "' is not ok or failed");
  }
  for (const auto& [key, v, most] : {std::tuple{"audio_sec", r.audioSec, 1e15}, std::tuple{"processing_sec", r.processingSec, 1e15},
                                     std::tuple{"mean_confidence", r.meanConfidence, 1.0},
                                     std::tuple{"flagged", double(r.flaggedWords), 1e15}, std::tuple{"words", double(r.words), 1e15}}) {
    if (!(v >= 0.0 && v <= most)) {
      throw InputError(std::string(key) + " " + core::fixedDecimals(v, 3) + " of '" + r.name +
                       "' is not a number from 0 to " + core::fixedDecimals(most, 0) +
                       "; the summary is damaged: run the shard again");
    }
  }
  return r;
}

/// A count or a quantity of the summary: a finite number >= 0 (and <= `most`).
double toNumber(const std::string& s, std::string_view src, std::size_t line, const char* col,
                double most = 1e15) {
  double v = 0.0;
  try {
    std::size_t used = 0;
    v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
  } catch (const std::exception&) {
    throw InputError("batch-merge: " + std::string(src) + ": line " + std::to_string(line) +
                     ": column " + col + " '" + s + "' is not a number");
  }
  if (!(v >= 0.0 && v <= most)) {  // nan, -5, inf
    throw InputError("batch-merge: " + std::string(src) + ": line " + std::to_string(line) +
                     ": column " + col + " '" + s + "' is not a number from 0 to " +
                     core::fixedDecimals(most, 0) + "; the summary is damaged: run the shard again");
  }
  return v;
}

}  // namespace

int BatchSummary::failed() const {
  return int(std::count_if(records.begin(), records.end(),
                           [](const BatchRecord& r) { return r.status != "ok"; }));
}
int BatchSummary::ok() const { return int(records.size()) - failed(); }
double BatchSummary::audioSec() const {
  double s = 0;
  for (const auto& r : records) s += r.status == "ok" ? r.audioSec : 0.0;
  return s;
}

std::string formatSummaryTsv(const BatchSummary& summary) {
  std::ostringstream out;
  const auto& cols = tsvColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "\t" : "") << cols[i];
  out << "\n";
  for (const auto& r : summary.records) {
    const std::string outputs = core::joined(r.outputs, ",");
    const std::string notes = core::joined(r.notes, " | ");  // in one cell
    out << core::tsvCell(r.name) << '\t' << r.status << '\t' << (r.resumed ? "yes" : "no") << '\t'
        << core::fixedDecimals(r.audioSec, 3) << '\t' << core::fixedDecimals(r.processingSec, 3) << '\t' << core::tsvCell(r.aligner)
        << '\t' << core::fixedDecimals(r.meanConfidence, 3) << '\t' << r.flaggedWords << '\t' << r.words << '\t'
        << core::tsvCell(r.audio) << '\t' << r.inputHash << '\t' << core::tsvCell(outputs) << '\t' << core::tsvCell(r.error)
        << '\t' << core::tsvCell(notes) << "\n";
  }
  return out.str();
}

std::string formatSummaryJson(const BatchSummary& summary) {
  json items = json::array();
  double processing = 0;
  for (const auto& r : summary.records) {
    items.push_back(recordToJson(r));
    processing += r.processingSec;
  }
  json j{{"version", 1},
         {"shard", summary.shard},
         {"totals",
          {{"files", summary.records.size()},
           {"ok", summary.ok()},
           {"failed", summary.failed()},
           {"audio_sec", summary.audioSec()},
           {"processing_sec", processing}}},
         {"items", items}};
  return j.dump(2) + "\n";
}

BatchSummary parseSummary(std::string_view text, std::string_view sourceName) {
  BatchSummary s;
  const std::string src(sourceName);
  std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && text[first] == '{') {
    try {
      const json j = json::parse(text);
      if (j.value("version", 0) != 1) {
        throw InputError("version " + j.value("version", json(nullptr)).dump() + " is not 1");
      }
      s.shard = j.value("shard", "");
      for (const auto& item : j.at("items")) s.records.push_back(recordFromJson(item));
    } catch (const json::exception& e) {
      throw InputError("batch-merge: " + src + ": not a batch summary: " + e.what());
    } catch (const InputError& e) {
      throw InputError("batch-merge: " + src + ": " + e.what());
    }
    return s;
  }
  // Every line the batch writes ends in a newline: a last line without one is a file cut short
  // (a copy interrupted inside its header merged as no recordings at all).
  if (!text.empty() && text.back() != '\n') {
    const auto lines = std::size_t(std::count(text.begin(), text.end(), '\n')) + 1;
    throw InputError("batch-merge: " + src + ": line " + std::to_string(lines) +
                     ": the file is cut short (its last line does not end); copy it again or run its batch again");
  }
  std::istringstream in{std::string(text)};
  std::string line;
  std::size_t lineNo = 0;
  std::map<std::string, std::size_t> col;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> cells = core::splitTabs(line);
    if (lineNo == 1) {
      for (std::size_t i = 0; i < cells.size(); ++i) col[cells[i]] = i;
      for (const char* need : {"name", "status"}) {
        if (!col.count(need)) {
          throw InputError("batch-merge: " + src + ": line 1: not a batch summary (no '" +
                           need + "' column)");
        }
      }
      continue;
    }
    if (line.empty()) continue;
    auto get = [&](const char* name) -> std::string {
      auto it = col.find(name);
      return it != col.end() && it->second < cells.size() ? cells[it->second] : std::string();
    };
    BatchRecord r;
    r.name = get("name");
    r.status = get("status");
    if (r.status != "ok" && r.status != "failed") {
      throw InputError("batch-merge: " + src + ": line " + std::to_string(lineNo) + ": status '" +
                       r.status + "' is not ok or failed");
    }
    r.resumed = get("resumed") == "yes";
    r.audioSec = toNumber(get("audio_sec"), src, lineNo, "audio_sec");
    r.processingSec = toNumber(get("processing_sec"), src, lineNo, "processing_sec");
    r.aligner = get("aligner");
    r.meanConfidence = toNumber(get("mean_confidence"), src, lineNo, "mean_confidence", 1.0);
    r.flaggedWords = int(toNumber(get("flagged"), src, lineNo, "flagged"));
    r.words = int(toNumber(get("words"), src, lineNo, "words"));
    r.audio = get("audio");
    r.inputHash = get("input_hash");
    std::string outputs = get("outputs");
    std::size_t p = 0;
    while (!outputs.empty() && p <= outputs.size()) {
      const std::size_t comma = outputs.find(',', p);
      r.outputs.push_back(outputs.substr(p, comma == std::string::npos ? std::string::npos : comma - p));
      if (comma == std::string::npos) break;
      p = comma + 1;
    }
    r.error = get("error");
    const std::string notes = get("notes");  // summaries before this column have none
    for (std::size_t q = 0; !notes.empty() && q <= notes.size();) {
      const std::size_t bar = notes.find(" | ", q);
      r.notes.push_back(notes.substr(q, bar == std::string::npos ? std::string::npos : bar - q));
      if (bar == std::string::npos) break;
      q = bar + 3;
    }
    s.records.push_back(std::move(r));
  }
  if (lineNo == 0) throw InputError("batch-merge: " + src + ": empty file");
  return s;
}

BatchSummary mergeSummaries(const std::vector<BatchSummary>& parts) {
  // Per name, the rows of one summary together: a summary can hold two rows of one name (a.wav
  // and a.flac in one folder, both refused), and both are kept.
  const auto anyOk = [](const std::vector<BatchRecord>& rows) {
    return std::any_of(rows.begin(), rows.end(), [](const BatchRecord& r) { return r.status == "ok"; });
  };
  std::map<std::string, std::vector<BatchRecord>> byName;
  for (const auto& part : parts) {
    std::map<std::string, std::vector<BatchRecord>> here;
    for (const auto& r : part.records) here[r.name].push_back(r);
    for (auto& [name, rows] : here) {
      auto it = byName.find(name);
      if (it == byName.end() || !(anyOk(it->second) && !anyOk(rows))) byName[name] = std::move(rows);
    }
  }
  BatchSummary merged;
  merged.shard = "merged";
  for (auto& [name, rows] : byName) {
    for (auto& r : rows) merged.records.push_back(std::move(r));
  }
  return merged;
}

std::string formatRecordJson(const BatchRecord& record) {
  json j = recordToJson(record);
  json checks = json::array();
  for (const auto& c : record.outputChecks) checks.push_back({{"file", c.file}, {"bytes", c.bytes}, {"fnv1a64", c.hash}});
  j["output_checks"] = checks;
  return j.dump(2) + "\n";
}

std::optional<BatchRecord> parseRecordJson(std::string_view text) {
  try {
    const json j = json::parse(text);
    auto r = recordFromJson(j);
    if (j.contains("output_checks")) {
      for (const auto& c : j.at("output_checks")) {
        r.outputChecks.push_back({c.at("file").get<std::string>(), c.at("bytes").get<std::uint64_t>(),
                                  c.at("fnv1a64").get<std::string>()});
      }
    }
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // an unreadable record only means "not finished": the item reruns
  }
}

}  // namespace speaku2::pipeline
