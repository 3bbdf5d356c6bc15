#pragma once
// Reading and writing timing charts: the thesis' own format (word\start\end\emotion, frames,
// §4.1.2), TSV in seconds (start<TAB>end<TAB>word: also an Audacity label track), and JSON.
//
// (Owner: core keyframe work. Shared; extend, do not break.)

#include <filesystem>
#include <string>
#include <string_view>

#include "speaku2/core/timing.hpp"

namespace speaku2::core {

enum class ChartFormat { Thesis, Tsv, Json };

/// Format from the file name (.json, .tsv/.words.tsv/.labels.txt -> Tsv, other .txt -> Thesis
/// unless the content is tab-separated numbers first).
ChartFormat detectChartFormat(const std::filesystem::path& path, std::string_view content);

/// Reads a chart in any supported format. `fps` converts the thesis' frames to seconds.
/// Throws InputError naming the file, the line and the value (end before start, negative or
/// non-numeric times, empty word, unknown emotion, wrong column count, non-UTF-8 text).
TimingChart readChart(const std::filesystem::path& path, double fps);

TimingChart parseThesisChart(std::string_view text, double fps, std::string_view sourceName);
TimingChart parseTsvChart(std::string_view text, std::string_view sourceName);
TimingChart parseJsonChart(std::string_view text, std::string_view sourceName);

std::string formatThesisChart(const TimingChart& chart, double fps);
/// start<TAB>end<TAB>word, seconds with 3+ decimals.
std::string formatWordsTsv(const TimingChart& chart);
/// start<TAB>end<TAB>PHONE (ARPAbet, no stress), seconds; gaps are silence.
std::string formatPhonesTsv(const TimingChart& chart);
std::string formatJsonChart(const TimingChart& chart);

}  // namespace speaku2::core
