// The shared text helpers the readers use: TSV fields.
#include "speaku2/core/text.hpp"

#include "speaku2/core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

using ::testing::HasSubstr;

namespace speaku2::core {
namespace {

using Fields = std::vector<std::string>;

TEST(SplitTabs, KeepsEmptyFieldsAndSpaces) {
  EXPECT_EQ(splitTabs("a\tb c\t\td"), (Fields{"a", "b c", "", "d"}));
  EXPECT_EQ(splitTabs("\ta\t"), (Fields{"", "a", ""}));
  EXPECT_EQ(splitTabs(""), (Fields{""}));
  EXPECT_EQ(splitTabs("one field"), (Fields{"one field"}));
}

TEST(SplitLines, NumbersLinesOfLfAndCrlfTextWithoutTheirBreaks) {
  const auto lines = splitLines("\xEF\xBB\xBFparam\ta\r\n\n# note\nlast");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].number, 1u);
  EXPECT_EQ(lines[0].text, "param\ta");  // the byte order mark and the CR dropped
  EXPECT_EQ(lines[1].text, "");
  EXPECT_EQ(lines[2].text, "# note");
  EXPECT_EQ(lines[3].number, 4u);
  EXPECT_EQ(lines[3].text, "last");
  EXPECT_EQ(splitLines("a\n").size(), 1u);  // a final break starts no line
  EXPECT_TRUE(splitLines("").empty());
}

}  // namespace
}  // namespace speaku2::core

namespace speaku2::core {
namespace {

std::string controlMessage(const std::string& bytes) {
  try {
    (void)utf8FromFileBytes(bytes, "lines.txt", "save it as UTF-8 text");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Utf8FromFileBytes, ControlCharactersAreRefusedWithLineAndColumn) {
  // A NUL split "only" into "on ly"; ESC[31m was read as "thirty one".
  EXPECT_EQ(controlMessage(std::string("On the\non\0ly sense\n", 19)),
            "lines.txt: line 2, column 3: control character 0x00 (a binary file?); save it as UTF-8 text");
  EXPECT_THAT(controlMessage("\x1b[31mPrinting\n"), HasSubstr("line 1, column 1: control character 0x1B (an escape sequence"));
  // UTF-16 without its byte order mark: every other byte is a NUL.
  EXPECT_THAT(controlMessage(std::string("O\0n\0 \0t\0h\0e\0", 12)), HasSubstr("UTF-16 without a byte order mark"));
  // Tabs, CR LF, form feeds are text; so is UTF-8 and UTF-16 with its mark.
  EXPECT_EQ(utf8FromFileBytes("a\tb\r\nc\f\n", "x", ""), "a\tb\r\nc\f\n");
  EXPECT_EQ(utf8FromFileBytes(std::string("\xff\xfe" "h\0i\0", 6), "x", ""), "hi");
  EXPECT_EQ(utf8FromFileBytes("caf\xc3\xa9", "x", ""), "caf\xc3\xa9");
  // Praat's binary TextGrid: said so, with the way to a text one.
  EXPECT_EQ(controlMessage(std::string("ooBinaryFile\bTextGrid\0\0\0\0", 25)),
            "lines.txt: a binary Praat file; in Praat, save it with Save as text file (or Save as short text file) "
            "and give that file");
}

TEST(Utf8FromFileBytes, BytesThatAreNotUtf8AreRefusedWithLineAndByte) {
  // A lexicon saved as Latin-1: its "caf\xE9" never matched the script's "café", and the
  // user's pronunciation was silently not used.
  EXPECT_EQ(controlMessage("bob B AA B\ncaf\xe9 K AE F EY\n"),
            "lines.txt: line 2, byte 4: invalid UTF-8 byte 0xE9; save it as UTF-8 text");
  EXPECT_THAT(controlMessage("\xc3"), HasSubstr("line 1, byte 1: invalid UTF-8 byte 0xC3"));  // cut short
  EXPECT_THAT(controlMessage("a\xc0\xaf" "b"), HasSubstr("byte 2: invalid UTF-8 byte 0xC0"));   // overlong
  EXPECT_THAT(controlMessage("\xed\xa0\x80"), HasSubstr("invalid UTF-8 byte 0xED"));       // surrogate
  EXPECT_THAT(controlMessage("\xf4\x90\x80\x80"), HasSubstr("invalid UTF-8 byte 0xF4"));  // past U+10FFFF
  EXPECT_EQ(utf8FromFileBytes("\xe2\x80\x99 \xf0\x9f\x98\x80", "x", ""), "\xe2\x80\x99 \xf0\x9f\x98\x80");
}

}  // namespace
}  // namespace speaku2::core
