// See speaku2/core/text.hpp.
#include "speaku2/core/text.hpp"

#include <cstdint>
#include <cstdio>

#include "speaku2/core/error.hpp"
#include "text_lines.hpp"

namespace speaku2::core {
namespace {

bool isAsciiSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

void appendUtf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

/// U+FFFD REPLACEMENT CHARACTER, for a UTF-16 surrogate without its other half.
constexpr std::uint32_t kReplacementChar = 0xFFFD;

}  // namespace

std::vector<std::string> splitTabs(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    out.emplace_back(line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start));
    if (tab == std::string_view::npos) break;
    start = tab + 1;
  }
  return out;
}

std::string asciiLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::string trimmed(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && isAsciiSpace(s[b])) ++b;
  while (e > b && isAsciiSpace(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

std::string fixedDecimals(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

std::string tsvCell(std::string s) {
  for (char& c : s) {
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

namespace {

/// Text files hold no control characters but tab, line and page breaks: a NUL split a word in
/// two ("on\0ly" aligned as "on ly"), an escape sequence (ESC[31m) was read as "thirty one".
void checkNoControlCharacters(std::string_view text, std::string_view what, std::string_view fix) {
  std::size_t line = 1, column = 0;
  bool nulSeen = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
      continue;
    }
    if (c >= 0x20 && c != 0x7F) continue;
    if (c == '\t' || c == '\r' || c == '\f' || c == '\v') continue;
    nulSeen = c == 0;
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", c);
    const bool utf16 = nulSeen && text.size() >= 4 && (text[0] == '\0' || text[1] == '\0');
    if (text.rfind("ooBinaryFile", 0) == 0) {  // Praat's binary format (Save as binary file)
      throw InputError(std::string(what) + ": a binary Praat file; in Praat, save it with Save as text file "
                                           "(or Save as short text file) and give that file");
    }
    throw InputError(std::string(what) + ": line " + std::to_string(line) + ", column " + std::to_string(column) +
                     ": control character " + hex +
                     (utf16 ? " (the file looks like UTF-16 without a byte order mark)"
                            : c == 0x1B ? " (an escape sequence pasted from a terminal?)" : c == 0 ? " (a binary file?)" : "") +
                     "; " + std::string(fix));
  }
}

/// The file must be UTF-8: a lexicon saved as Latin-1 ("caf\xE9") read without complaint
/// never matched the script's "café", so the user's pronunciation was silently not used.
void checkUtf8(std::string_view text, std::string_view what, std::string_view fix) {
  const auto bad = detail::firstInvalidUtf8(text);
  if (!bad) return;
  const std::size_t lineStart = *bad == 0 ? std::string_view::npos : text.rfind('\n', *bad - 1);
  const std::size_t byte = lineStart == std::string_view::npos ? *bad + 1 : *bad - lineStart;
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(text[*bad]));
  throw InputError(std::string(what) + ": line " + std::to_string(detail::lineOfOffset(text, *bad)) + ", byte " +
                   std::to_string(byte) + ": invalid UTF-8 byte " + hex + "; " + std::string(fix));
}

std::string utf8FromUtf16(std::string_view bytes, std::string_view what, std::string_view fix);

}  // namespace

std::string utf8FromFileBytes(std::string_view bytes, std::string_view what, std::string_view fix) {
  auto byteAt = [&](std::size_t i) { return static_cast<unsigned char>(bytes[i]); };
  std::string text;
  if (bytes.size() >= 3 && byteAt(0) == 0xEF && byteAt(1) == 0xBB && byteAt(2) == 0xBF) {
    text = std::string(bytes.substr(3));
  } else if (bytes.size() >= 2 && ((byteAt(0) == 0xFF && byteAt(1) == 0xFE) || (byteAt(0) == 0xFE && byteAt(1) == 0xFF))) {
    text = utf8FromUtf16(bytes, what, fix);
  } else {
    text = std::string(bytes);
  }
  checkNoControlCharacters(text, what, fix);
  checkUtf8(text, what, fix);
  return text;
}

namespace {

std::string utf8FromUtf16(std::string_view bytes, std::string_view what, std::string_view fix) {
  auto byteAt = [&](std::size_t i) { return static_cast<unsigned char>(bytes[i]); };
  const bool le = byteAt(0) == 0xFF && byteAt(1) == 0xFE;
  if (bytes.size() % 2 != 0) {
    throw InputError(std::string(what) + ": UTF-16 file has an odd number of bytes (truncated?); " +
                     std::string(fix));
  }
  auto unit = [&](std::size_t i) -> std::uint32_t {
    return le ? (std::uint32_t(byteAt(i + 1)) << 8 | byteAt(i)) : (std::uint32_t(byteAt(i)) << 8 | byteAt(i + 1));
  };
  std::string out;
  out.reserve(bytes.size() / 2);
  for (std::size_t i = 2; i + 1 < bytes.size(); i += 2) {
    std::uint32_t cp = unit(i);
    if (cp >= 0xD800 && cp < 0xDC00) {  // a high surrogate: the low one must follow
      const std::uint32_t lo = i + 3 < bytes.size() ? unit(i + 2) : 0;
      if (lo >= 0xDC00 && lo < 0xE000) {
        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        i += 2;
      } else {
        cp = kReplacementChar;
      }
    } else if (cp >= 0xDC00 && cp < 0xE000) {
      cp = kReplacementChar;
    }
    appendUtf8(out, cp);
  }
  return out;
}

}  // namespace

std::string joined(const std::vector<std::string>& items, std::string_view sep) {
  std::string s;
  for (const auto& item : items) {
    if (!s.empty()) s += sep;
    s += item;
  }
  return s;
}

}  // namespace speaku2::core
