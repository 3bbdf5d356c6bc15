#pragma once
// Small text helpers shared by the readers and report writers of every module (manifests,
// TextGrids, summaries, review reports), so each does not keep its own copy.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace speaku2::core {

/// ASCII lower case ("Hello.WAV" -> "hello.wav"); bytes outside A-Z (UTF-8 included) unchanged.
std::string asciiLower(std::string_view s);

/// `s` without leading and trailing ASCII white space.
std::string trimmed(std::string_view s);

/// `value` with exactly `decimals` digits after the point ("%.*f"), for reports.
std::string fixedDecimals(double value, int decimals);

/// `s` with TAB, CR and LF replaced by spaces, so it fits in one TSV cell.
std::string tsvCell(std::string s);

/// A text file's bytes as UTF-8. A UTF-8 byte order mark is dropped; UTF-16 little or big
/// endian with its byte order mark (FF FE or FE FF: what Windows Notepad saves as "Unicode",
/// what Praat writes for non-ASCII labels) is converted, an unpaired surrogate becoming U+FFFD;
/// any other bytes must be UTF-8 and are returned as they are.
/// Throws InputError "<what>: UTF-16 file has an odd number of bytes (truncated?); <fix>",
/// "<what>: line L, column C: control character 0x1B ...; <fix>" for a control character other
/// than tab, CR, LF, form feed and vertical tab (a NUL, an escape sequence, a binary file,
/// UTF-16 without a byte order mark), and "<what>: line L, byte B: invalid UTF-8 byte 0xE9;
/// <fix>" (a Latin-1 or Windows-1252 file, overlong forms, surrogates).
std::string utf8FromFileBytes(std::string_view bytes, std::string_view what, std::string_view fix);

/// One line of a text: its 1-based number and its text, without the line break ('\n' or "\r\n").
struct TextLine {
  std::size_t number = 0;
  std::string_view text;
};

/// The lines of `text` (LF or CRLF; a leading UTF-8 byte order mark dropped), numbered from 1,
/// for the line-based readers of data files, so that each does not keep its own loop. A final
/// line break ends the last line and starts none. The views point into `text`.
std::vector<TextLine> splitLines(std::string_view text);

/// The fields of one TSV line, split at every TAB ("a\t\tb" -> {"a", "", "b"}; "" -> {""}).
std::vector<std::string> splitTabs(std::string_view line);

/// The items with `sep` between them ({"a", "b"}, " | " -> "a | b"), for help texts.
std::string joined(const std::vector<std::string>& items, std::string_view sep);

}  // namespace speaku2::core
