// Timing charts: the thesis' word\start\end\emotion (frames), TSV seconds, JSON; frame <->
// seconds at common rates; every bad input names file, line and value.
#include "speaku2/core/timing_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include "speaku2/core/error.hpp"
#include "scratch_dir.hpp"

namespace speaku2::core {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class FrameConversion : public ::testing::TestWithParam<double> {};

TEST_P(FrameConversion, RoundTripsEveryWholeFrame) {
  const double fps = GetParam();
  for (int frame = 0; frame < 20000; frame += 7) {
    EXPECT_EQ(secondsToFrame(frameToSeconds(frame, fps), fps), frame) << fps << " fps";
  }
  EXPECT_DOUBLE_EQ(frameToSeconds(fps * 10, fps), 10.0);
  // Rounding to the nearest frame: a time 0.4 frame after frame 100 is frame 100, 0.6 is 101.
  EXPECT_EQ(secondsToFrame((100.4) / fps, fps), 100);
  EXPECT_EQ(secondsToFrame((100.6) / fps, fps), 101);
}

TEST_P(FrameConversion, HalfFramesRoundAwayFromZeroHoweverTheirSecondsWereRounded) {
  // A thesis chart's 14.5 at 25 fps is 0.58 s, which multiplies back to 14.4999...: it was
  // keyed at 14 while 10.5 went to 11. Charts keep times to the microsecond, too.
  const double fps = GetParam();
  for (int frame = 0; frame < 20000; frame += 7) {
    const double half = frame + 0.5;
    EXPECT_EQ(secondsToFrame(frameToSeconds(half, fps), fps), frame + 1) << half << " at " << fps << " fps";
    const double us = std::round(frameToSeconds(half, fps) * 1e6) / 1e6;
    EXPECT_EQ(secondsToFrame(us, fps), frame + 1) << half << " at " << fps << " fps, to the microsecond";
  }
  // Only halves: a time 2 microseconds before one still rounds down.
  EXPECT_EQ(secondsToFrame(frameToSeconds(14.5, fps) - 2e-6, fps), 14);
}

INSTANTIATE_TEST_SUITE_P(Rates, FrameConversion,
                         ::testing::Values(24.0, 25.0, 29.97, 30.0, 48.0, 50.0, 60.0),
                         [](const auto& paramInfo) {
                           std::string n = std::to_string(paramInfo.param);
                           n = n.substr(0, n.find('.') + 3);
                           std::replace(n.begin(), n.end(), '.', '_');
                           return "fps" + n;
                         });

TEST(ThesisChart, ParsesTheThesisFormat) {
  // The thesis' default line is "xxx\0\1\None" (§5.3); a fifth field is our per-word dominance.
  const TimingChart c =
      parseThesisChart("Hi\\10\\16\\None\r\nmyname's\\17\\32\\happy\n\nwow\\52\\62\\Surprised\\0.75\n",
                       24.0, "demo.txt");
  ASSERT_EQ(c.words.size(), 3u);
  EXPECT_EQ(c.words[0].text, "Hi");
  EXPECT_DOUBLE_EQ(c.words[0].startSec, 10.0 / 24.0);
  EXPECT_DOUBLE_EQ(c.words[0].endSec, 16.0 / 24.0);
  EXPECT_EQ(c.words[0].emotion, "");
  EXPECT_FALSE(c.words[0].dominance);
  EXPECT_EQ(c.words[1].text, "myname's");
  EXPECT_EQ(c.words[1].emotion, "happy");
  EXPECT_EQ(c.words[2].emotion, "surprised");
  EXPECT_EQ(c.words[2].dominance, 0.75);
  EXPECT_EQ(c.words[2].source, TimingSource::Manual);
}

class ThesisRoundTrip : public ::testing::TestWithParam<double> {};

TEST_P(ThesisRoundTrip, TextAndChartComeBackExactly) {
  const std::string text =
      "Hi\\10\\16\\None\nmyname's\\17\\32\\None\nAnne\\33\\42\\Happy\\0.7\nwow\\40\\62\\Surprised\n"
      "xxx\\0\\1\\None\n";
  const TimingChart c = parseThesisChart(text, GetParam(), "t.txt");
  EXPECT_EQ(formatThesisChart(c, GetParam()), text);
  EXPECT_EQ(parseThesisChart(formatThesisChart(c, GetParam()), GetParam(), "t.txt"), c);
}

INSTANTIATE_TEST_SUITE_P(Rates, ThesisRoundTrip, ::testing::Values(24.0, 25.0, 29.97, 30.0, 60.0));

TEST(TsvChart, ParsesAudacityLabelsAndExtraColumns) {
  const TimingChart c = parseTsvChart(
      "0.500000\t0.750000\thello\n\\\t200.0\t4000.0\n0.8\t1.2\tworld\t0.9\thappy\n"
      "1.2\t1.5\tagain\tsad\n",
      "labels.txt");
  ASSERT_EQ(c.words.size(), 3u);
  EXPECT_EQ(c.words[0].text, "hello");
  EXPECT_EQ(c.words[0].startSec, 0.5);
  EXPECT_EQ(c.words[1].dominance, 0.9);
  EXPECT_EQ(c.words[1].emotion, "happy");
  EXPECT_FALSE(c.words[2].dominance);
  EXPECT_EQ(c.words[2].emotion, "sad");
}

TEST(TsvChart, RoundTripsExactly) {
  const std::string text =
      "0.000\t0.125\tone\n0.125\t0.333333\ttwo\t0.6\n0.300\t1.000\tthree\tangry\n"
      "12.345\t13.0075\tfour\t1.0\tsad\n";
  const TimingChart c = parseTsvChart(text, "w.tsv");
  EXPECT_EQ(formatWordsTsv(c), text);
  EXPECT_EQ(parseTsvChart(formatWordsTsv(c), "w.tsv"), c);
}

struct SecondsCase {
  double seconds;
  std::string text;
};

class TsvSeconds : public ::testing::TestWithParam<SecondsCase> {};

// At least 3 decimals (Audacity's 1 ms), at most 6 (rounded to the microsecond), trailing zeros
// beyond the third trimmed.
TEST_P(TsvSeconds, AreRoundedToTheMicrosecondWithThreeToSixDecimals) {
  TimingChart c;
  c.words.push_back({"w", GetParam().seconds, GetParam().seconds});
  c.phones.push_back({"AH", GetParam().seconds, GetParam().seconds});
  const std::string t = GetParam().text;
  EXPECT_EQ(formatWordsTsv(c), t + "\t" + t + "\tw\n");
  EXPECT_EQ(formatPhonesTsv(c), t + "\t" + t + "\tAH\n");
}

INSTANTIATE_TEST_SUITE_P(
    Values, TsvSeconds,
    ::testing::Values(SecondsCase{0.0, "0.000"}, SecondsCase{-0.0, "0.000"}, SecondsCase{1.0, "1.000"},
                      SecondsCase{0.5, "0.500"}, SecondsCase{0.0025 * 3, "0.0075"},  // 0.007500000000000001
                      SecondsCase{0.1 + 0.2, "0.300"}, SecondsCase{1.0 / 3.0, "0.333333"},
                      SecondsCase{2.0 / 3.0, "0.666667"}, SecondsCase{0.0000004, "0.000"},
                      SecondsCase{0.0000006, "0.000001"}, SecondsCase{12.3456789, "12.345679"},
                      SecondsCase{3599.99999949, "3599.999999"}, SecondsCase{3599.9999996, "3600.000"},
                      SecondsCase{41.7 / 1000.0, "0.0417"}),
    [](const auto& paramInfo) { return "case" + std::to_string(paramInfo.index); });

// Times as aligners and frame conversions produce them (sums of hops, frames / 29.97): writing,
// reading and writing again gives the same bytes, in TSV and in JSON.
TEST(ChartOutput, WriteReadWriteIsByteIdentical) {
  TimingChart c;
  double t = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double start = t;
    t += 0.0025 * (1 + i % 7) + frameToSeconds(i % 5, 29.97);
    c.words.push_back({"w" + std::to_string(i), start, t});
    c.phones.push_back({"AH", start, t, i});
  }
  const std::string words = formatWordsTsv(c);
  const std::string phones = formatPhonesTsv(c);
  const std::string json = formatJsonChart(c);
  EXPECT_THAT(words, Not(HasSubstr("00000000")));
  EXPECT_THAT(json, Not(HasSubstr("00000000")));
  const TimingChart fromTsv = parseTsvChart(words, "w.tsv");
  EXPECT_EQ(formatWordsTsv(fromTsv), words);
  const TimingChart fromJson = parseJsonChart(json, "w.json");
  EXPECT_EQ(formatJsonChart(fromJson), json);
  EXPECT_EQ(formatWordsTsv(fromJson), words);
  EXPECT_EQ(formatPhonesTsv(fromJson), phones);
  for (std::size_t i = 0; i < c.words.size(); ++i) {
    EXPECT_NEAR(fromTsv.words[i].startSec, c.words[i].startSec, 0.5e-6);
    EXPECT_NEAR(fromJson.words[i].endSec, c.words[i].endSec, 0.5e-6);
  }
}

TEST(JsonChart, TimesAreRoundedToTheMicrosecond) {
  TimingChart c;
  c.words.push_back({"a", 0.0025 * 3, 1.0 / 3.0});
  const std::string json = formatJsonChart(c);
  EXPECT_THAT(json, HasSubstr("\"start\": 0.0075,"));
  EXPECT_THAT(json, HasSubstr("\"end\": 0.333333,"));
  c.words[0].startSec = 43.011571;  // nlohmann's dump writes 43.011571000000004
  c.words[0].endSec = 2.0;
  EXPECT_THAT(formatJsonChart(c), HasSubstr("\"start\": 43.011571,\n      \"end\": 2.000,"));
}

TimingChart richChart() {
  TimingChart c;
  TimedWord a{"ev'ry", 0.1, 0.45};
  a.dominance = 0.8;
  a.emotion = "questioning";
  TimedWord b{"na\xC3\xAFve", 0.45, 0.9};  // a UTF-8 word
  b.confidence = 0.25;
  b.source = TimingSource::Acoustic;
  b.flagged = true;
  c.words = {a, b};
  c.phones = {{"EH", 0.1, 0.2, 0, 0.5}, {"V", 0.2, 0.3, 0}, {"N", 0.45, 0.5, 1, 1.0}};
  return c;
}

TEST(JsonChart, RoundTripsEveryField) {
  const TimingChart c = richChart();
  const std::string json = formatJsonChart(c);
  EXPECT_THAT(json, HasSubstr("\"format\": \"speaku2.timing\""));
  EXPECT_THAT(json, HasSubstr("\"version\": 1"));
  const TimingChart back = parseJsonChart(json, "c.json");
  EXPECT_EQ(back, c);
  EXPECT_EQ(formatJsonChart(back), json);
}

TEST(JsonChart, MinimalDocument) {
  const TimingChart c =
      parseJsonChart(R"({"version": 1, "words": [{"word": "hi", "start": 0.5, "end": 0.7}]})", "m.json");
  ASSERT_EQ(c.words.size(), 1u);
  EXPECT_EQ(c.words[0].confidence, 1.0);
  EXPECT_EQ(c.words[0].source, TimingSource::Manual);
  EXPECT_TRUE(c.phones.empty());
}

TEST(ChartFiles, DetectAndReadEachFormat) {
  const test::ScratchDir scratch("timing-io");
  const auto dir = scratch.path();
  const TimingChart c = richChart();
  const std::string tsv = formatWordsTsv(c);
  EXPECT_EQ(detectChartFormat("a.json", "{}"), ChartFormat::Json);
  EXPECT_EQ(detectChartFormat("a.tsv", ""), ChartFormat::Tsv);
  EXPECT_EQ(detectChartFormat("labels.txt", tsv), ChartFormat::Tsv);
  EXPECT_EQ(detectChartFormat("scene.txt", "Hi\\10\\16\\None\n"), ChartFormat::Thesis);
  EXPECT_EQ(detectChartFormat("chart", "{\"version\":1}"), ChartFormat::Json);
  for (const auto format : {ChartFormat::Thesis, ChartFormat::Tsv, ChartFormat::Json}) {
    const auto path = dir / (format == ChartFormat::Json ? "c.json" : format == ChartFormat::Tsv ? "c.words.txt" : "c.txt");
    std::FILE* f = std::fopen(path.c_str(), "wb");
    const std::string text = formatChart(c, format, 30.0);
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    const TimingChart back = readChart(path, 30.0);
    ASSERT_EQ(back.words.size(), 2u);
    EXPECT_EQ(back.words[1].text, c.words[1].text);
    EXPECT_EQ(back.words[0].dominance, 0.8);
    EXPECT_EQ(back.words[0].emotion, "questioning");
  }
}

struct BadChartCase {
  std::string name;
  ChartFormat format;
  std::string text;
  std::string message;
};

class BadChart : public ::testing::TestWithParam<BadChartCase> {};

TEST_P(BadChart, ThrowsInputErrorNamingFileLineAndValue) {
  const auto& c = GetParam();
  try {
    parseChart(c.text, c.format, 24.0, "take1.chart");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(c.message));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, BadChart,
    ::testing::Values(
        BadChartCase{"thesis_end_before_start", ChartFormat::Thesis, "a\\1\\2\\None\nhi\\130\\120\\None\n",
                     "timing: take1.chart: line 2: end frame 120 is before start frame 130 for 'hi'"},
        BadChartCase{"thesis_negative", ChartFormat::Thesis, "hi\\-3\\4\\None\n",
                     "line 1: start frame -3 is negative"},
        BadChartCase{"thesis_not_a_number", ChartFormat::Thesis, "hi\\1\\four\\None\n",
                     "line 1: end frame 'four' is not a number"},
        BadChartCase{"thesis_empty_word", ChartFormat::Thesis, "ok\\0\\1\n \\3\\4\\None\n",
                     "line 2: empty word before start frame 3"},
        BadChartCase{"thesis_unknown_emotion", ChartFormat::Thesis, "hi\\1\\2\\Grumpy\n",
                     "line 1: unknown emotion 'Grumpy'; valid ones are None, neutral, afraid, angry"},
        BadChartCase{"thesis_columns", ChartFormat::Thesis, "hi\\1\n",
                     "line 1: expected word\\start\\end\\emotion (3 to 5 backslash-separated fields), found 2"},
        BadChartCase{"thesis_dominance", ChartFormat::Thesis, "hi\\1\\2\\None\\1.5\n",
                     "line 1: dominance '1.5' is not a number in [0, 1]"},
        BadChartCase{"thesis_not_utf8", ChartFormat::Thesis, "hi\\1\\2\\None\ncaf\xe9\\3\\4\\None\n",
                     "line 2: text is not UTF-8 (byte 4 of the line is 0xE9); save the chart as UTF-8"},
        BadChartCase{"tsv_end_before_start", ChartFormat::Tsv, "1.5\t1.2\tword\n",
                     "line 1: end time 1.2 is before start time 1.5 for 'word'"},
        BadChartCase{"tsv_columns", ChartFormat::Tsv, "0.1\t0.2\n", "line 1: expected start<TAB>end<TAB>word (3 to 5 tab-separated columns), found 2"},
        BadChartCase{"tsv_negative", ChartFormat::Tsv, "0.1\t0.2\ta\n-0.5\t0.2\tb\n", "line 2: start time -0.5 is negative"},
        BadChartCase{"tsv_nan", ChartFormat::Tsv, "nan\t0.2\ta\n", "line 1: start time 'nan' is not a number"},
        BadChartCase{"tsv_empty_word", ChartFormat::Tsv, "0.1\t0.2\t \n", "line 1: empty word at start time 0.1"},
        BadChartCase{"tsv_bad_extra", ChartFormat::Tsv, "0.1\t0.2\ta\tloud\n",
                     "line 1: column 4 'loud' is neither a dominance in [0, 1] nor an emotion"},
        BadChartCase{"tsv_two_dominances", ChartFormat::Tsv, "0.1\t0.2\ta\t0.5\t0.6\n", "line 1: column 5 is a second dominance '0.6'"},
        BadChartCase{"tsv_not_utf8", ChartFormat::Tsv, "0.1\t0.2\t\xc3\x28\n", "line 1: text is not UTF-8 (byte 9 of the line is 0xC3)"},
        BadChartCase{"json_syntax", ChartFormat::Json, "{\"version\": 1,\n \"words\": [\n}", "take1.chart: line 3: not valid JSON"},
        BadChartCase{"json_version", ChartFormat::Json, R"({"version": 2, "words": []})", "version: unsupported version 2"},
        BadChartCase{"json_end_before_start", ChartFormat::Json,
                     R"({"version": 1, "words": [{"word": "a", "start": 1, "end": 0.5}]})",
                     "take1.chart: words[0]: end time 0.5 is before start time 1 for 'a'"},
        BadChartCase{"json_string_time", ChartFormat::Json,
                     R"({"version": 1, "words": [{"word": "a", "start": "0", "end": 0.5}]})",
                     "words[0].start: expected a number, found \"0\""},
        BadChartCase{"json_missing_word", ChartFormat::Json, R"({"version": 1, "words": [{"start": 0, "end": 0.5}]})",
                     "words[0]: missing \"word\""},
        BadChartCase{"json_emotion", ChartFormat::Json,
                     R"({"version": 1, "words": [{"word": "a", "start": 0, "end": 0.5, "emotion": "meh"}]})",
                     "words[0].emotion: unknown emotion 'meh'"},
        BadChartCase{"json_phone_word", ChartFormat::Json,
                     R"({"version": 1, "words": [], "phones": [{"phone": "AH", "start": 0, "end": 0.5, "word": 3}]})",
                     "phones[0].word: expected an index into words"}),
    [](const auto& paramInfo) { return paramInfo.param.name; });

TEST(ChartErrors, FpsMustBePositive) {
  try {
    parseThesisChart("hi\\1\\2\\None\n", 0.0, "x.txt");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("fps must be a number of frames per second in [1, 1000], got 0"));
  }
  EXPECT_THAT([&] { (void)parseThesisChart("hi\\1\\2\\None\n", 1e9, "x.txt"); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("timing: fps must be a number of frames per second in [")));
}

TEST(ChartErrors, TimesBeyondADayAreRefusedInEveryFormat) {
  // 1e15 frames wrapped to negative frame numbers; 99999999999 to a frame mod 2^32.
  const auto message = [](auto parse) -> std::string {
    try {
      parse();
    } catch (const InputError& e) {
      return e.what();
    }
    return "no throw";
  };
  EXPECT_THAT(message([] { parseThesisChart("Hi\\0\\1e15\\None\n", 24.0, "x.txt"); }),
              HasSubstr("x.txt: line 1: end frame 1e15 is "));
  EXPECT_THAT(message([] { parseThesisChart("Hi\\0\\99999999999\\None\n", 24.0, "x.txt"); }),
              HasSubstr("beyond the 24 hours a chart can hold"));
  EXPECT_THAT(message([] { parseTsvChart("0\t90000\tHi\n", "x.tsv"); }), HasSubstr("x.tsv: line 1: end time 90000 is 25 hours"));
  EXPECT_THAT(message([] { parseJsonChart(R"({"version": 1, "words": [{"word": "Hi", "start": 0, "end": 1e12}]})", "x.json"); }),
              HasSubstr("x.json: words[0].end: time 1000000000000.0 is beyond"));
  EXPECT_THAT(message([] { parseJsonChart(R"({"version": 1, "words": [{"word": "Hi", "start": 1e400, "end": 1}]})", "x.json"); }),
              HasSubstr("x.json: not a chart JSON can hold"));
  EXPECT_NO_THROW(parseThesisChart("Hi\\0\\2073600\\None\n", 24.0, "x.txt"));  // exactly one day
}

TEST(ChartErrors, WordsThatCannotBeWritten) {
  TimingChart c;
  c.words.push_back({"a\\b", 0.0, 1.0});
  EXPECT_THAT([&] { (void)formatThesisChart(c, 24.0); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("word 'a\\b' cannot be written as ")));
  c.words[0].text = "a\tb";
  EXPECT_THAT([&] { (void)formatWordsTsv(c); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::HasSubstr("word 'a\tb' cannot be written as ")));
}

TEST(ChartFiles, MissingFileNamesThePath) {
  try {
    readChart("/nonexistent/take.txt", 24.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/take.txt"));
  }
}

// ---- Overlapping words (keys and sync --corrections reject them) ----------------------------

TimedWord word(const char* text, double startSec, double endSec) {
  TimedWord w;
  w.text = text;
  w.startSec = startSec;
  w.endSec = endSec;
  return w;
}

struct OverlapCase {
  const char* name;
  std::vector<TimedWord> words;
  double toleranceSec;
  std::optional<std::pair<std::size_t, std::size_t>> expected;  ///< earlier, later
};

void PrintTo(const OverlapCase& c, std::ostream* os) { *os << c.name; }

class FirstOverlapTest : public ::testing::TestWithParam<OverlapCase> {};

TEST_P(FirstOverlapTest, FindsTheFirstWordStartingBeforeAnEarlierOneEnds) {
  const auto& c = GetParam();
  const auto o = firstOverlap(c.words, c.toleranceSec);
  ASSERT_EQ(o.has_value(), c.expected.has_value());
  if (o) {
    EXPECT_EQ(o->earlier, c.expected->first);
    EXPECT_EQ(o->later, c.expected->second);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Charts, FirstOverlapTest,
    ::testing::Values(
        OverlapCase{"touching", {word("a", 0, 1), word("b", 1, 2), word("c", 2.5, 3)}, 0.0, std::nullopt},
        OverlapCase{"neighbours", {word("a", 0, 1), word("b", 1, 2), word("c", 1.5, 3)}, 0.0, std::pair{1u, 2u}},
        OverlapCase{"within_tolerance", {word("a", 0, 1), word("b", 0.9996, 2)}, 0.0005, std::nullopt},
        OverlapCase{"beyond_tolerance", {word("a", 0, 1), word("b", 0.999, 2)}, 0.0005, std::pair{0u, 1u}},
        // c does not overlap b, but a (which spans both) is not over yet.
        OverlapCase{"inside_a_long_word", {word("a", 0, 3), word("b", 3, 3), word("c", 2, 4)}, 0.0,
                    std::pair{0u, 2u}},
        OverlapCase{"empty", {}, 0.0, std::nullopt}),
    [](const auto& tp) { return std::string(tp.param.name); });

TEST(WordOverlap, DescribedInSecondsOrFrames) {
  const TimedWord hello = word("Hello", 0.0, 10.0 / 24);
  const TimedWord world = word("world", 5.0 / 24, 20.0 / 24);
  EXPECT_EQ(describeOverlap(hello, world), "'Hello' (0.000-0.417 s) and 'world' (0.208-0.833 s) overlap");
  EXPECT_EQ(describeOverlap(hello, world, 24.0), "'Hello' (frames 0-10) and 'world' (frames 5-20) overlap");
}

TEST(ChartPlaces, NameTheLineOrJsonPathOfEachWord) {
  std::vector<std::string> places;
  parseChart("# take 1\nHello\\0\\10\\None\n\nworld\\5\\20\\Happy\n", ChartFormat::Thesis, 24.0, "c.txt", &places);
  EXPECT_EQ(places, (std::vector<std::string>{"line 2", "line 4"}));
  parseChart("0\t1\ta\n\\ 100 200\n1\t2\tb\n", ChartFormat::Tsv, 24.0, "w.tsv", &places);
  EXPECT_EQ(places, (std::vector<std::string>{"line 1", "line 3"}));
  parseChart(R"({"version":1,"words":[{"word":"a","start":0,"end":1},{"word":"b","start":1,"end":2}]})",
             ChartFormat::Json, 24.0, "c.json", &places);
  EXPECT_EQ(places, (std::vector<std::string>{"words[0]", "words[1]"}));
}

}  // namespace
}  // namespace speaku2::core
