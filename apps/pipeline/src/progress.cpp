// Batch progress: a one-line bar for terminals and JSON lines for pipelines.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "speaku2/core/error.hpp"
#include "speaku2/pipeline/batch.hpp"

namespace speaku2::pipeline {
namespace {

std::string duration(double sec) {
  if (sec < 0) return "--";
  const long s = std::lround(sec);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lds", s);
  }
  return buf;
}

}  // namespace

double BatchProgress::etaSec() const {
  if (filesDone >= filesTotal) return 0.0;
  if (audioSecDone <= 0.0 || elapsedSec <= 0.0) return -1.0;
  return elapsedSec * std::max(0.0, audioSecTotal - audioSecDone) / audioSecDone;
}

ProgressMode parseProgressMode(std::string_view text) {
  if (text == "auto") return ProgressMode::Auto;
  if (text == "bar") return ProgressMode::Bar;
  if (text == "json") return ProgressMode::Json;
  if (text == "none") return ProgressMode::None;
  throw InvalidArgument("batch: --progress '" + std::string(text) + "' must be bar, json, none or auto");
}

std::string formatProgressBar(const BatchProgress& p, int barWidth) {
  const double fraction =
      p.audioSecTotal > 0 ? std::clamp(p.audioSecDone / p.audioSecTotal, 0.0, 1.0)
                          : (p.filesTotal > 0 ? double(p.filesDone) / p.filesTotal : 0.0);
  const int filled = int(std::floor(fraction * barWidth + 1e-9));
  std::string bar = "[" + std::string(std::size_t(filled), '#') +
                    std::string(std::size_t(barWidth - filled), '.') + "]";
  char buf[160];
  std::snprintf(buf, sizeof buf, " %3d%%  %d/%d files  %.2f/%.2f h audio  ETA %s",
                int(std::floor(fraction * 100 + 1e-9)), p.filesDone, p.filesTotal,
                p.audioSecDone / 3600.0, p.audioSecTotal / 3600.0, duration(p.etaSec()).c_str());
  std::string out = bar + buf;
  if (p.filesFailed > 0) out += "  " + std::to_string(p.filesFailed) + " failed";
  return out;
}

std::string formatProgressJson(std::string_view event, const BatchProgress& p,
                               const BatchRecord* record) {
  nlohmann::json j{{"event", std::string(event)},
                   {"files_done", p.filesDone},
                   {"files_total", p.filesTotal},
                   {"files_failed", p.filesFailed},
                   {"audio_sec_done", std::round(p.audioSecDone * 1000) / 1000},
                   {"audio_sec_total", std::round(p.audioSecTotal * 1000) / 1000},
                   {"elapsed_sec", std::round(p.elapsedSec * 1000) / 1000}};
  const double eta = p.etaSec();
  j["eta_sec"] = eta < 0 ? nlohmann::json(nullptr) : nlohmann::json(std::round(eta * 10) / 10);
  if (record) {
    j["name"] = record->name;
    j["status"] = record->status;
    j["resumed"] = record->resumed;
    j["audio_sec"] = record->audioSec;
    j["processing_sec"] = record->processingSec;
    if (!record->error.empty()) j["error"] = record->error;
  }
  return j.dump();
}

}  // namespace speaku2::pipeline
