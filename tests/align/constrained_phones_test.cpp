// Constrained alignment, phones and joins: a locked word's locked phones come back exactly with
// its pronunciation, its other phones are aligned between them, and words that must touch do,
// even where the inner aligner leaves gaps (its energy fallback), which the notes then name.
// The inner aligner is a small deterministic one defined here (words over the range it is given
// with an optional gap after each, one phone per pronunciation slot, every call recorded), so
// that the arithmetic can be checked exactly; it is not a stand-in for a library.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "speaku2/align/constrained.hpp"
#include "speaku2/core/phoneme.hpp"

namespace speaku2::align {
namespace {

using ::testing::HasSubstr;

class GapAligner : public Aligner {
 public:
  std::string name() const override { return "acoustic"; }
  core::TimingChart align(const AlignInput& input) const override {
    const double lo = input.rangeStartSec;
    const double hi = input.rangeEndSec < 0 ? input.signal->durationSec() : input.rangeEndSec;
    calls.push_back(input);
    core::TimingChart c;
    const double step = (hi - lo) / double(input.words.size());
    for (std::size_t i = 0; i < input.words.size(); ++i) {
      core::TimedWord w;
      w.text = input.words[i].text;
      w.startSec = lo + step * double(i) + (i > 0 ? gapSec : 0.0);
      w.endSec = lo + step * double(i + 1) - gapSec;
      w.confidence = 0.5;
      w.source = source;
      c.words.push_back(w);
      const auto& slots = input.pronunciations[i].slots;
      for (std::size_t k = 0; k < slots.size(); ++k) {
        const double d = (w.endSec - w.startSec) / double(slots.size());
        c.phones.push_back({std::string(core::toArpabet(slots[k].phoneme)), w.startSec + d * double(k),
                            w.startSec + d * double(k + 1), int(i), 0.5});
      }
    }
    return c;
  }
  mutable std::vector<AlignInput> calls;
  double gapSec = 0.0;
  core::TimingSource source = core::TimingSource::Acoustic;
};

core::PhonemeSlot slot(core::Phoneme p) { return {p, false}; }

struct Fixture {
  audio::Signal signal;
  AlignInput input;
  Fixture() {
    signal.samples.assign(std::size_t(4.0 * audio::kAnalysisRateHz), 0.0f);
    input.signal = &signal;
    input.sourceName = "take1.wav";
    // "the blue knew": "knew" has two dictionary pronunciations, N UW first, N Y UW second.
    for (const char* w : {"the", "blue", "knew"}) {
      core::ScriptWord s;
      s.text = w;
      s.typed = w;
      input.words.push_back(s);
    }
    using core::Phoneme;
    input.pronunciations.resize(3);
    input.pronunciations[0].slots = {slot(Phoneme::DH), slot(Phoneme::AX)};
    input.pronunciations[1].slots = {slot(Phoneme::b), slot(Phoneme::l), slot(Phoneme::UW)};
    input.pronunciations[2].slots = {slot(Phoneme::n), slot(Phoneme::UW)};
    input.pronunciations[2].variants = {{slot(Phoneme::n), slot(Phoneme::y), slot(Phoneme::UW)}};
  }
};

std::vector<core::TimedPhone> phonesOf(const core::TimingChart& c, int word) {
  std::vector<core::TimedPhone> out;
  for (const auto& p : c.phones) {
    if (p.wordIndex == word) out.push_back(p);
  }
  return out;
}

TEST(ConstrainedPhones, AKeptWordsLockedPhonesComeBackExactlyWithoutAnAlignment) {
  Fixture f;
  WordLock knew{2, 1.0, 1.6, std::vector<PhoneLock>{{"N", 1.0, 1.1234}, {"Y", 1.1234, 1.2}, {"UW", 1.2, 1.55}}};
  f.input.locks = {knew};
  GapAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  const auto phones = phonesOf(r.chart, 2);
  ASSERT_EQ(phones.size(), 3u);
  EXPECT_EQ(phones[0].phone, "N");
  EXPECT_EQ(phones[1].phone, "Y");  // the variant it had, not the first pronunciation's N UW
  EXPECT_EQ(phones[2].phone, "UW");
  EXPECT_EQ(phones[0].endSec, 1.1234);
  EXPECT_EQ(phones[2].endSec, 1.55);  // a gap before the word's end stays
  // One call, for the span before it; none for the kept word.
  ASSERT_EQ(inner.calls.size(), 1u);
  EXPECT_EQ(inner.calls[0].words.size(), 2u);
}

TEST(ConstrainedPhones, ALockedWordIsAlignedOnlyWithThePronunciationItKeeps) {
  Fixture f;
  // "knew" corrected: its times moved, its phone times aligned again, its variant kept.
  WordLock knew{2, 1.0, 1.6, std::vector<PhoneLock>{{"N", std::nullopt, std::nullopt},
                                                     {"Y", std::nullopt, std::nullopt},
                                                     {"UW", std::nullopt, std::nullopt}}};
  f.input.locks = {knew};
  GapAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  ASSERT_EQ(inner.calls.size(), 2u);
  const AlignInput& phoneCall = inner.calls[1];
  ASSERT_EQ(phoneCall.pronunciations.size(), 1u);
  EXPECT_EQ(phoneCall.pronunciations[0].slots.size(), 3u);
  EXPECT_TRUE(phoneCall.pronunciations[0].variants.empty()) << "no other variant to choose";
  const auto phones = phonesOf(r.chart, 2);
  ASSERT_EQ(phones.size(), 3u);
  EXPECT_EQ(phones[1].phone, "Y");
  EXPECT_DOUBLE_EQ(phones[0].startSec, 1.0);
  EXPECT_DOUBLE_EQ(phones[2].endSec, 1.6);
}

TEST(ConstrainedPhones, AMovedPhoneEdgeIsExactAndTheOtherPhonesAlignBetween) {
  Fixture f;
  // "blue" kept at 0.5-1.1; the user moved the boundary between B and L to 0.6 (B and L are
  // locked, both edges), UW's end is the word's: UW is aligned between L's end and 1.1.
  WordLock blue{1, 0.5, 1.1, std::vector<PhoneLock>{{"B", 0.5, 0.6}, {"L", 0.6, 0.75}, {"UW", std::nullopt, std::nullopt}}};
  f.input.locks = {blue};
  GapAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  const auto phones = phonesOf(r.chart, 1);
  ASSERT_EQ(phones.size(), 3u);
  EXPECT_EQ(phones[0].endSec, 0.6);
  EXPECT_EQ(phones[1].startSec, 0.6);
  EXPECT_EQ(phones[1].endSec, 0.75);
  EXPECT_DOUBLE_EQ(phones[2].startSec, 0.75) << "continuous with the locked phone";
  EXPECT_DOUBLE_EQ(phones[2].endSec, 1.1);
}

TEST(ConstrainedPhones, UnlockedPhonesMapPiecewiseBetweenLockedTimes) {
  Fixture f;
  // The aligner puts N Y UW at thirds of 1.0-1.6 (1.2, 1.4); Y's end is locked at 1.5, so N's
  // end (1.2 of 1.0-1.4) maps to 1.0 + 0.5 * 0.5 = 1.25.
  WordLock knew{2, 1.0, 1.6, std::vector<PhoneLock>{{"N", std::nullopt, std::nullopt},
                                                     {"Y", std::nullopt, 1.5},
                                                     {"UW", 1.5, std::nullopt}}};
  f.input.locks = {knew};
  GapAligner inner;
  const auto r = alignWithLocks(inner, f.input);
  const auto phones = phonesOf(r.chart, 2);
  ASSERT_EQ(phones.size(), 3u);
  EXPECT_DOUBLE_EQ(phones[0].endSec, 1.25);
  EXPECT_DOUBLE_EQ(phones[1].startSec, 1.25);
  EXPECT_EQ(phones[1].endSec, 1.5);
}

// "the" ended at 0.584 and "blue" started at 0.599 after a correction: the re-aligned span fell
// back to the energy segmenter, which leaves pauses between words. Words that touched before
// and were not moved must still touch, and the notes say why the span is doubtful.
TEST(ConstrainedPhones, JoinedWordsTouchEvenWhereTheFallbackLeavesGaps) {
  Fixture f;
  f.input.locks = {{2, 1.2, 1.6}};  // "knew" locked; "the blue" re-aligned in 0-1.2
  f.input.joinedAfter = {0, 1};     // the|blue and blue|knew touched and were not moved
  GapAligner inner;
  inner.gapSec = 0.015;
  inner.source = core::TimingSource::Fallback;
  const auto r = alignWithLocks(inner, f.input);
  const auto& w = r.chart.words;
  EXPECT_EQ(w[0].endSec, w[1].startSec) << "the|blue";
  EXPECT_DOUBLE_EQ(w[0].endSec, 0.6);  // the gap 0.585-0.615 closed at its middle
  EXPECT_EQ(w[1].endSec, 1.2) << "blue touches the locked 'knew'";
  // The phones follow the words' edges.
  const auto blue = phonesOf(r.chart, 1);
  ASSERT_FALSE(blue.empty());
  EXPECT_EQ(blue.front().startSec, w[1].startSec);
  EXPECT_EQ(blue.back().endSec, 1.2);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0].first, 0u);
  EXPECT_EQ(r.notes[0].last, 2u);
  EXPECT_THAT(r.notes[0].reason, HasSubstr("could not match these 2 words to the recording"));
  EXPECT_THAT(r.notes[0].reason, HasSubstr("placed by the energy segmenter"));
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_THAT(r.diagnostics[0], HasSubstr("2 words between 0.000 and 1.200 s ('the'..'blue')"));
}

TEST(ConstrainedPhones, WordsNotJoinedKeepTheGapsTheAlignerFinds) {
  Fixture f;
  f.input.locks = {{2, 1.2, 1.6}};
  GapAligner inner;
  inner.gapSec = 0.015;
  const auto r = alignWithLocks(inner, f.input);
  EXPECT_DOUBLE_EQ(r.chart.words[0].endSec, 0.585);
  EXPECT_DOUBLE_EQ(r.chart.words[1].startSec, 0.615);
  EXPECT_TRUE(r.notes.empty());
}

}  // namespace
}  // namespace speaku2::align
