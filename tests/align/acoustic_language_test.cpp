// The acoustic aligner's "script does not match" check is a language setting (language.tsv
// script_check): on for English, off for Italian, which reaches the English model through its
// phone mapping and scores low even when its script is right (docs/languages.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "align_fixture.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::align {
namespace {
using namespace testing;

TEST(AcousticLanguage, TheScriptCheckFollowsTheLanguageFile) {
  if (!AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // LJ001-0001 with another sentence of 25 words: most of them do not fit the speech.
  const std::string other =
      "The old lighthouse keeper watched the storm roll in across the bay while his dog slept "
      "by the fire and the kettle began to sing";
  Prepared p = prepare("LJ001-0001", other);
  AlignerConfig english;
  const auto checked = makeAcousticAligner(english);
  EXPECT_THROW(checked->align(p.input), InputError);
  AlignerConfig italian;
  italian.language = "it";
  const auto unchecked = makeAcousticAligner(italian);
  const auto chart = unchecked->align(p.input);
  ASSERT_EQ(chart.words.size(), 25u);
  const auto flagged = std::count_if(chart.words.begin(), chart.words.end(),
                                     [](const core::TimedWord& w) { return w.flagged; });
  EXPECT_GE(double(flagged), 0.6 * 25) << "the words still say they do not fit";
}

}  // namespace
}  // namespace speaku2::align
