// The accuracy harness's table of errors by boundary kind (eval.hpp, formatBoundaryKinds):
// where speech starts and stops against where it runs on.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>
#include <sstream>

#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/eval.hpp"

namespace speaku2::pipeline {
namespace {

/// One row of the table: which kinds it pools and what it is called.
struct KindRow {
  const char* label;
  std::array<bool, kLabelBoundaryKinds> pools;
};

// In LabelBoundary order: FirstStart, LastEnd, PauseStart, PauseEnd, Connected.
constexpr KindRow kRows[] = {
    {"first word's start", {true, false, false, false, false}},
    {"last word's end", {false, true, false, false, false}},
    {"start after an inner pause", {false, false, true, false, false}},
    {"end before an inner pause", {false, false, false, true, false}},
    {"starts next to silence", {true, false, true, false, false}},
    {"ends next to silence", {false, true, false, true, false}},
    {"next to silence (all four)", {true, true, true, true, false}},
    {"connected speech", {false, false, false, false, true}},
};

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}

}  // namespace

std::string formatBoundaryKinds(const std::vector<SetScore>& sets, const std::string& aligner) {
  std::ostringstream os;
  os << "| set | aligner | boundary | count | share | MAE ms | signed median ms | <=50 ms |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : sets) {
    std::size_t total = 0;
    for (const auto& f : s.files) total += f.kindErrors.size();
    for (const auto& row : kRows) {
      std::vector<double> signedMs;
      for (const auto& f : s.files) {
        for (const auto& e : f.kindErrors) {
          if (row.pools[std::size_t(e.kind)]) signedMs.push_back(1000.0 * e.errorSec);
        }
      }
      os << "| " << s.name << " | " << aligner << " | " << row.label << " | " << signedMs.size() << " | ";
      if (signedMs.empty()) {
        os << "– | – | – | – |\n";
        continue;
      }
      double abs = 0.0;
      std::size_t within = 0;
      for (double e : signedMs) {
        abs += std::abs(e);
        within += std::abs(e) <= 50.0;
      }
      const double n = double(signedMs.size());
      os << core::fixedDecimals(100.0 * n / double(total), 1) << "% | " << core::fixedDecimals(abs / n, 1) << " | "
         << core::fixedDecimals(medianOf(signedMs), 1) << " | " << core::fixedDecimals(100.0 * double(within) / n, 1)
         << "% |\n";
    }
  }
  os << "\n| set | aligner | edge | phone class | count | MAE ms | signed median ms | <=50 ms |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : sets) {
    for (const bool start : {true, false}) {
      std::map<std::string, std::vector<double>> byClass;
      for (const auto& f : s.files) {
        for (const auto& e : f.kindErrors) {
          const bool isStart = e.kind == LabelBoundary::FirstStart || e.kind == LabelBoundary::PauseStart;
          const bool isEnd = e.kind == LabelBoundary::LastEnd || e.kind == LabelBoundary::PauseEnd;
          if (start ? isStart : isEnd) byClass[e.phoneClass.empty() ? "other" : e.phoneClass].push_back(1000.0 * e.errorSec);
        }
      }
      for (const auto& [cls, v] : byClass) {
        double abs = 0.0;
        std::size_t within = 0;
        for (double e : v) {
          abs += std::abs(e);
          within += std::abs(e) <= 50.0;
        }
        const double n = double(v.size());
        os << "| " << s.name << " | " << aligner << " | " << (start ? "start" : "end") << " | " << cls << " | "
           << v.size() << " | " << core::fixedDecimals(abs / n, 1) << " | " << core::fixedDecimals(medianOf(v), 1)
           << " | " << core::fixedDecimals(100.0 * double(within) / n, 1) << "% |\n";
      }
    }
  }
  return os.str();
}

}  // namespace speaku2::pipeline
