#include "text_lines.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <system_error>

namespace speaku2::core {

std::vector<TextLine> splitLines(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<TextLine> lines;
  std::size_t number = 1;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back({number++, line});
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
  return lines;
}

}  // namespace speaku2::core

namespace speaku2::core::detail {

std::vector<std::string_view> splitFields(std::string_view line, char sep) {
  std::vector<std::string_view> fields;
  while (true) {
    const std::size_t pos = line.find(sep);
    fields.push_back(line.substr(0, pos));
    if (pos == std::string_view::npos) break;
    line.remove_prefix(pos + 1);
  }
  return fields;
}

std::string_view trim(std::string_view s) {
  const auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::optional<double> parseNumber(std::string_view s) {
  s = trim(s);
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<std::size_t> firstInvalidUtf8(std::string_view text) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  std::size_t i = 0;
  while (i < size) {
    const unsigned char c = bytes[i];
    std::size_t extra = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1;
      cp = c & 0x1Fu;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2;
      cp = c & 0x0Fu;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3;
      cp = c & 0x07u;
    } else {
      return i;
    }
    for (std::size_t k = 1; k <= extra; ++k) {
      if (i + k >= size || (bytes[i + k] & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (bytes[i + k] & 0x3Fu);
    }
    static constexpr std::uint32_t kMinForLength[4] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMinForLength[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += extra + 1;
  }
  return std::nullopt;
}

std::size_t lineOfOffset(std::string_view text, std::size_t offset) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
  }
  return line;
}

std::string formatDecimal(double value, int minDecimals) {
  if (value == 0.0) value = 0.0;  // no "-0"
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed);
  std::string out = ec == std::errc() ? std::string(buf, ptr) : std::to_string(value);
  std::size_t dot = out.find('.');
  if (dot == std::string::npos) {
    if (minDecimals <= 0) return out;
    out += '.';
    dot = out.size() - 1;
  }
  const std::size_t decimals = out.size() - dot - 1;
  if (decimals < static_cast<std::size_t>(minDecimals)) {
    out.append(static_cast<std::size_t>(minDecimals) - decimals, '0');
  }
  return out;
}

std::string formatSeconds(double seconds) {
  constexpr int kMaxDecimals = 6;  // 1 us: far below a frame at any rate (16.7 ms at 60 fps)
  constexpr int kMinDecimals = 3;  // 1 ms, Audacity's own label precision
  if (!std::isfinite(seconds)) return std::to_string(seconds);
  double value = roundToMicrosecond(seconds);
  if (value == 0.0) value = 0.0;  // no "-0.000"
  char buf[64];
  // to_chars with a precision rounds correctly from the binary value, so the 6-decimal text of
  // a double parsed from 6-decimal text is that text again.
  const auto [ptr, ec] =
      std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, kMaxDecimals);
  std::string out = ec == std::errc() ? std::string(buf, ptr) : std::to_string(value);
  const std::size_t dot = out.find('.');
  std::size_t keep = out.size();
  while (keep > dot + 1 + kMinDecimals && out[keep - 1] == '0') --keep;
  out.resize(keep);
  return out;
}

double roundToMicrosecond(double seconds) {
  constexpr double kMicrosecondsPerSecond = 1e6;
  if (!std::isfinite(seconds)) return seconds;
  return std::round(seconds * kMicrosecondsPerSecond) / kMicrosecondsPerSecond;
}

}  // namespace speaku2::core::detail
