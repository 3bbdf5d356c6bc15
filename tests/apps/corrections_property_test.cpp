// Property test of the corrections round trip on real takes (test_audio/): each take is aligned
// once with the default aligner (acoustic when its model is installed), then goes through
// rounds of random edits as an animator makes them, each round's output being the next round's
// file: move a word's edge (alone, or dragging the neighbour's with it as Praat does), shift a
// word, lock it (a nudge under a frame), unlock it (put a correction back where the aligner had
// it), delete a word's times, move a boundary between two phones. Every round goes through what
// sync --corrections runs (a JSON chart with phones read back, planCorrections against the
// history file, align::alignWithLocks) and checks the invariants of docs/corrections.md:
//  - locked words and phones come back exactly: every lock's times, every locked phone time,
//    and a kept word's (or an earlier correction's) times and phones are the recorded run's;
//  - no overlaps (words, and phones inside their words); no new gaps: two words that touched
//    in the run the file was made from, whose boundary the file did not move, still touch;
//  - the same input gives the same output;
//  - giving the output back unchanged changes nothing.
// Seeded (kSeed, the take's index and the round are in every failure message), so a failure
// reproduces. The aligner runs once per take for the first pass and on the re-aligned spans only.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "speaku2/align/constrained.hpp"
#include "speaku2/align/factory.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phonemizer.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/pipeline/corrections.hpp"
#include "speaku2/pipeline/timing_history.hpp"
#include "run_cli.hpp"

namespace speaku2::pipeline {
namespace {

constexpr unsigned kSeed = 20261224;
constexpr double kTol = 0.0005;  // correctionToleranceSec() of a JSON chart
constexpr double kMinWordSec = 0.03;

enum class EditKind { MoveEdge, DragBoundary, Shift, Lock, Unlock, DeleteTimes, MovePhoneEdge };

const char* nameOf(EditKind k) {
  switch (k) {
    case EditKind::MoveEdge: return "move an edge";
    case EditKind::DragBoundary: return "drag a boundary";
    case EditKind::Shift: return "shift";
    case EditKind::Lock: return "lock";
    case EditKind::Unlock: return "unlock";
    case EditKind::DeleteTimes: return "delete times";
    case EditKind::MovePhoneEdge: return "move a phone edge";
  }
  return "?";
}

struct TakeCase {
  const char* name;
  int rounds;
};

// The file an animator hands back: the last output with one edit. `deleted`: script word whose
// times were deleted; `phoneWord`/`phoneEdge`: the phone boundary moved (script word, boundary k
// between its phones k and k+1) and where to.
struct Edit {
  EditKind kind = EditKind::MoveEdge;
  std::size_t word = 0;
  std::optional<std::size_t> deleted;
  std::optional<std::pair<std::size_t, double>> phoneEdge;
  std::pair<double, double> unlockedAt;  ///< Unlock: where a recorded run's aligner had the word
};

std::vector<core::TimedPhone> phonesOf(const core::TimingChart& c, std::size_t word) {
  std::vector<core::TimedPhone> out;
  for (const auto& p : c.phones) {
    if (p.wordIndex == int(word)) out.push_back(p);
  }
  return out;
}

class CorrectionsProperty : public ::testing::TestWithParam<TakeCase> {
 protected:
  void SetUp() override {
    const std::string base = std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/" + GetParam().name;
    signal_ = audio::loadAudio(base + ".wav", audio::kAnalysisRateHz);
    script_ = core::tokenizeScript(core::readTextFile(base + ".txt"), "script");
    static const core::Phonemizer phonemizer;
    for (const auto& w : script_) prons_.push_back(phonemizer.pronounce(w.text));
    aligner_ = align::makeAligner("auto");
    input_.signal = &signal_;
    input_.words = script_;
    input_.pronunciations = prons_;
    input_.sourceName = GetParam().name;
  }

  // Records `chart` (with `edits`) in the history file as sync does, and returns the chart as
  // its files hold it (microseconds).
  core::TimingChart record(const core::TimingChart& chart, const std::vector<WordEdit>& edits) {
    TimingRecord r;
    r.fps = 24;
    for (const auto& w : chart.words) r.words.push_back({w.text, w.startSec, w.endSec});
    r.edits = edits;
    for (const auto& p : chart.phones) {
      if (p.wordIndex >= 0) r.phones.push_back({p.phone, p.startSec, p.endSec, p.wordIndex, 1.0});
    }
    if (const auto text = updatedTimingHistory(historyPath(), r)) test::spit(historyPath(), *text);
    core::TimingChart files = chart;
    core::roundTimesToMicrosecond(files);
    return files;
  }

  std::filesystem::path historyPath() const { return scratch_.path() / "take.history.tsv"; }

  // The file handed back: `output` with `e` applied, written as a JSON chart and read back.
  core::TimingChart fileOf(const core::TimingChart& output, const Edit& e) const;

  // Draws an edit of `output` (whose edits were `lastEdits`); nullopt when the drawn one does
  // not apply (no room, nothing to unlock), so the caller draws again.
  std::optional<Edit> draw(std::mt19937& rng, core::TimingChart& output, const std::vector<WordEdit>& lastEdits,
                           const TimingHistory& history) const;

  struct Round {
    CorrectionPlan plan;
    core::TimingChart chart;
  };
  Round correct(const core::TimingChart& file, const TimingHistory& history,
                const align::Aligner* aligner = nullptr) const {
    Round r;
    r.plan = planCorrections(script_, file, history, kTol, "take.fixed.json", prons_);
    align::AlignInput in = input_;
    in.locks = r.plan.locks;
    in.joinedAfter = r.plan.joinedAfter;
    r.chart = align::alignWithLocks(aligner ? *aligner : *aligner_, in).chart;
    return r;
  }

  audio::Signal signal_;
  std::vector<core::ScriptWord> script_;
  std::vector<core::Pronunciation> prons_;
  std::unique_ptr<align::Aligner> aligner_;
  align::AlignInput input_;
  test::ScratchDir scratch_{"corrections-property"};
};

core::TimingChart CorrectionsProperty::fileOf(const core::TimingChart& output, const Edit& e) const {
  core::TimingChart file = output;
  if (e.phoneEdge) {
    auto& phones = file.phones;
    std::vector<std::size_t> its;
    for (std::size_t p = 0; p < phones.size(); ++p) {
      if (phones[p].wordIndex == int(e.word)) its.push_back(p);
    }
    phones[its[e.phoneEdge->first]].endSec = e.phoneEdge->second;
    phones[its[e.phoneEdge->first + 1]].startSec = e.phoneEdge->second;
  }
  if (e.deleted) {
    const int d = int(*e.deleted);
    file.words.erase(file.words.begin() + d);
    std::vector<core::TimedPhone> kept;
    for (auto p : file.phones) {
      if (p.wordIndex == d) continue;
      if (p.wordIndex > d) --p.wordIndex;
      kept.push_back(p);
    }
    file.phones = kept;
  }
  return core::parseJsonChart(core::formatJsonChart(file), "take.fixed.json");
}

std::optional<Edit> CorrectionsProperty::draw(std::mt19937& rng, core::TimingChart& output,
                                              const std::vector<WordEdit>& lastEdits,
                                              const TimingHistory& history) const {
  auto& w = output.words;
  const std::size_t n = w.size();
  std::uniform_int_distribution<int> kindOf(0, 6);
  std::uniform_int_distribution<std::size_t> wordOf(0, n - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Edit e;
  e.kind = EditKind(kindOf(rng));
  e.word = wordOf(rng);
  const std::size_t k = e.word;
  const double audioSec = signal_.durationSec();
  const auto isCorrected = [&](std::size_t i) { return i < lastEdits.size() && lastEdits[i] == WordEdit::Corrected; };
  // How far word k's start may go (not into a word locked as corrected, not past the previous
  // word's start, not into its own end) and its end.
  const double startLo = k == 0 ? 0.0 : (isCorrected(k - 1) ? w[k - 1].endSec : w[k - 1].startSec + kMinWordSec);
  const double endHi = k + 1 == n ? audioSec : (isCorrected(k + 1) ? w[k + 1].startSec : w[k + 1].endSec - kMinWordSec);
  const double sign = unit(rng) < 0.5 ? -1.0 : 1.0;
  const auto roundMs = [](double t) { return std::round(t * 1000.0) / 1000.0; };
  switch (e.kind) {
    case EditKind::MoveEdge:
    case EditKind::DragBoundary:
    case EditKind::Lock: {
      const bool end = unit(rng) < 0.5;
      const double by = e.kind == EditKind::Lock ? 0.001 + 0.002 * unit(rng) : 0.01 + 0.11 * unit(rng);
      double& t = end ? w[k].endSec : w[k].startSec;
      const double lo = end ? w[k].startSec + kMinWordSec : startLo;
      const double hi = end ? endHi : w[k].endSec - kMinWordSec;
      const double to = roundMs(std::clamp(t + sign * by, lo, hi));
      if (std::abs(to - t) <= 2 * kTol) return std::nullopt;
      if (e.kind == EditKind::DragBoundary) {
        // The neighbour's edge at the same time moves with it (one boundary in Praat).
        const std::size_t other = end ? k + 1 : k - 1;
        if ((end && k + 1 == n) || (!end && k == 0)) return std::nullopt;
        double& u = end ? w[other].startSec : w[other].endSec;
        if (u != t || isCorrected(other)) return std::nullopt;
        if (end ? to > w[other].endSec - kMinWordSec : to < w[other].startSec + kMinWordSec) return std::nullopt;
        u = to;
      }
      t = to;
      return e;
    }
    case EditKind::Shift: {
      const double by = sign * (0.01 + 0.07 * unit(rng));
      const double s = roundMs(w[k].startSec + by), t = roundMs(w[k].endSec + by);
      if (s < startLo || t > endHi) return std::nullopt;
      w[k].startSec = s;
      w[k].endSec = t;
      return e;
    }
    case EditKind::Unlock: {
      // A correction put back where the aligner had it in the oldest recorded run that did not
      // lock it (the history keeps the last 20 runs): kept again, at those times.
      std::vector<std::size_t> locked;
      for (std::size_t i = 0; i < n; ++i) {
        if (isCorrected(i)) locked.push_back(i);
      }
      if (locked.empty()) return std::nullopt;
      const std::size_t u = locked[std::uniform_int_distribution<std::size_t>(0, locked.size() - 1)(rng)];
      const TimingRecord* from = nullptr;
      for (const auto& run : history) {
        if (!from && run.words.size() == n && run.edits[u] != WordEdit::Corrected) from = &run;
      }
      if (!from) return std::nullopt;
      const auto& was = from->words[u];
      e.unlockedAt = {was.startSec, was.endSec};
      if ((u > 0 && isCorrected(u - 1) && was.startSec < w[u - 1].endSec) ||
          (u + 1 < n && isCorrected(u + 1) && was.endSec > w[u + 1].startSec) ||
          (u > 0 && was.startSec < w[u - 1].startSec + kMinWordSec) ||
          (u + 1 < n && was.endSec > w[u + 1].endSec - kMinWordSec)) {
        return std::nullopt;
      }
      e.word = u;
      w[u].startSec = was.startSec;
      w[u].endSec = was.endSec;
      return e;
    }
    case EditKind::DeleteTimes:
      e.deleted = k;
      return e;
    case EditKind::MovePhoneEdge: {
      const auto phones = phonesOf(output, k);
      if (phones.size() < 2) return std::nullopt;
      const std::size_t b = std::uniform_int_distribution<std::size_t>(0, phones.size() - 2)(rng);
      if (phones[b].endSec != phones[b + 1].startSec) return std::nullopt;
      const double lo = phones[b].startSec + 0.012, hi = phones[b + 1].endSec - 0.012;
      if (hi - lo < 0.004) return std::nullopt;
      const double to = roundMs(lo + (hi - lo) * unit(rng));
      if (std::abs(to - phones[b].endSec) <= 2 * kTol) return std::nullopt;
      e.phoneEdge = std::make_pair(b, to);
      return e;
    }
  }
  return std::nullopt;
}

TEST_P(CorrectionsProperty, RandomEditsKeepWhatWasNotTouched) {
  const TakeCase& c = GetParam();
  const auto first = aligner_->align(input_);
  core::TimingChart output = record(first, std::vector<WordEdit>(first.words.size(), WordEdit::Aligned));
  std::vector<WordEdit> lastEdits(first.words.size(), WordEdit::Aligned);
  std::mt19937 rng(kSeed + unsigned(c.rounds) + unsigned(script_.size()));
  int edits = 0, undoneChecked = 0, determinismChecked = 0, phoneEditsChecked = 0, keptPhonesChecked = 0, joinsChecked = 0;
  for (int round = 0; round < c.rounds; ++round) {
    core::TimingChart edited = output;
    std::optional<Edit> e;
    for (int tries = 0; !e && tries < 50; ++tries) {
      edited = output;
      e = draw(rng, edited, lastEdits, readTimingHistory(historyPath()));
    }
    ASSERT_TRUE(e.has_value()) << "no edit applies at round " << round;
    ++edits;
    SCOPED_TRACE(std::string(c.name) + " seed " + std::to_string(kSeed) + " round " + std::to_string(round) +
                 ": " + nameOf(e->kind) + " word " + std::to_string(e->word + 1) + " '" + script_[e->word].text + "'");
    const core::TimingChart file = fileOf(edited, *e);
    const TimingHistory history = readTimingHistory(historyPath());
    Round r;
    try {
      r = correct(file, history);
    } catch (const Error& err) {
      FAIL() << err.what();
    }
    const auto& plan = r.plan;
    const auto& out = r.chart.words;
    ASSERT_EQ(out.size(), script_.size());
    ASSERT_TRUE(plan.baseRun.has_value());
    const TimingRecord* base = nullptr;
    for (const auto& run : history) {
      if (run.run == *plan.baseRun) base = &run;
    }
    ASSERT_NE(base, nullptr);
    const core::TimingChart baseChart{base->words, base->phones};

    // Locked words and phones come back exactly.
    for (const auto& l : plan.locks) {
      EXPECT_EQ(out[l.wordIndex].startSec, l.startSec) << "word " << l.wordIndex + 1;
      EXPECT_EQ(out[l.wordIndex].endSec, l.endSec) << "word " << l.wordIndex + 1;
      if (!l.phones) continue;
      const auto got = phonesOf(r.chart, l.wordIndex);
      ASSERT_EQ(got.size(), l.phones->size()) << "word " << l.wordIndex + 1;
      for (std::size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].phone, (*l.phones)[k].phone);
        if ((*l.phones)[k].startSec) {
          EXPECT_EQ(got[k].startSec, *(*l.phones)[k].startSec) << "word " << l.wordIndex + 1;
        }
        if ((*l.phones)[k].endSec) {
          EXPECT_EQ(got[k].endSec, *(*l.phones)[k].endSec) << "word " << l.wordIndex + 1;
        }
      }
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
      const WordReason why = plan.reasons[i];
      if (why != WordReason::Unchanged && why != WordReason::EarlierRound) continue;
      EXPECT_EQ(out[i].startSec, base->words[i].startSec) << "kept word " << i + 1;
      EXPECT_EQ(out[i].endSec, base->words[i].endSec) << "kept word " << i + 1;
      if (plan.movedPhoneEdges[i] > 0) continue;
      const auto was = phonesOf(baseChart, i);
      const auto got = phonesOf(r.chart, i);
      ASSERT_EQ(got.size(), was.size()) << "kept word " << i + 1;
      for (std::size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].phone, was[k].phone) << "kept word " << i + 1;
        EXPECT_EQ(got[k].startSec, was[k].startSec) << "kept word " << i + 1 << " phone " << k;
        EXPECT_EQ(got[k].endSec, was[k].endSec) << "kept word " << i + 1 << " phone " << k;
        ++keptPhonesChecked;
      }
    }
    // The edit itself comes back exactly.
    if (e->kind != EditKind::DeleteTimes && !e->phoneEdge && e->kind != EditKind::Unlock) {
      EXPECT_EQ(plan.edits[e->word], WordEdit::Corrected);
      EXPECT_EQ(out[e->word].startSec, edited.words[e->word].startSec);
      EXPECT_EQ(out[e->word].endSec, edited.words[e->word].endSec);
    }
    if (e->kind == EditKind::Unlock) {
      // Kept where the aligner had it; or, when the file is best explained by that run with a
      // correction next to the word, re-aligned next to that correction.
      if (plan.edits[e->word] == WordEdit::Kept) {
        // Exactly where a recorded run's aligner had it, the one the file put it back at (within
        // the file's resolution of it).
        bool atARun = false;
        for (const auto& run : history) {
          const auto& w = run.words[e->word];
          atARun = atARun || (run.edits[e->word] != WordEdit::Corrected && w.startSec == out[e->word].startSec &&
                              w.endSec == out[e->word].endSec);
        }
        EXPECT_TRUE(atARun) << out[e->word].startSec << "-" << out[e->word].endSec;
        EXPECT_NEAR(out[e->word].startSec, e->unlockedAt.first, kTol);
        EXPECT_NEAR(out[e->word].endSec, e->unlockedAt.second, kTol);
        ++undoneChecked;
      } else {
        EXPECT_EQ(plan.reasons[e->word], WordReason::NextToCorrection) << describe(plan.reasons[e->word]);
      }
    }
    if (e->phoneEdge && plan.edits[e->word] == WordEdit::Kept) {
      const auto got = phonesOf(r.chart, e->word);
      ASSERT_GT(got.size(), e->phoneEdge->first + 1);
      EXPECT_EQ(got[e->phoneEdge->first].endSec, e->phoneEdge->second) << "the moved phone boundary";
      EXPECT_EQ(got[e->phoneEdge->first + 1].startSec, e->phoneEdge->second) << "the moved phone boundary";
      EXPECT_EQ(plan.movedPhoneEdges[e->word], 1);
      ++phoneEditsChecked;
    }
    // No overlaps: words in order inside the audio, phones inside their words.
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_LE(out[i].startSec, out[i].endSec) << i;
      EXPECT_GE(out[i].startSec, 0.0);
      EXPECT_LE(out[i].endSec, signal_.durationSec() + 1e-9);
      if (i > 0) {
        EXPECT_GE(out[i].startSec, out[i - 1].endSec) << "overlap at word " << i + 1;
      }
    }
    for (std::size_t p = 0; p < r.chart.phones.size(); ++p) {
      const auto& ph = r.chart.phones[p];
      ASSERT_GE(ph.wordIndex, 0);
      const auto& w = out[std::size_t(ph.wordIndex)];
      EXPECT_GE(ph.startSec, w.startSec) << ph.phone << " of word " << ph.wordIndex + 1;
      EXPECT_LE(ph.endSec, w.endSec) << ph.phone << " of word " << ph.wordIndex + 1;
      EXPECT_LE(ph.startSec, ph.endSec);
      if (p > 0) {
        EXPECT_GE(ph.startSec, r.chart.phones[p - 1].endSec - 1e-9) << "phones overlap at " << p;
      }
    }
    // No new gaps: words next to each other that touched in the base run, and whose boundary
    // the file did not move, still touch (whatever happened to their other edges).
    for (std::size_t i = 0; i + 1 < out.size(); ++i) {
      const auto fa = plan.fileWord[i], fb = plan.fileWord[i + 1];
      if (!fa || !fb || plan.edits[i] == WordEdit::Retyped || plan.edits[i + 1] == WordEdit::Retyped) continue;
      if (base->words[i].endSec != base->words[i + 1].startSec) continue;
      if (std::abs(file.words[*fa].endSec - base->words[i].endSec) > kTol ||
          std::abs(file.words[*fb].startSec - base->words[i + 1].startSec) > kTol) {
        continue;
      }
      EXPECT_EQ(out[i].endSec, out[i + 1].startSec) << "'" << out[i].text << "' and '" << out[i + 1].text
                                                      << "' touched and were not moved";
      ++joinsChecked;
    }
    // The same input gives the same output, as two runs of sync --corrections (each with an
    // aligner of its own) see it: every few rounds, as it costs two model loads. (One aligner
    // used for many takes keeps decoder state from one alignment to the next, which moves a
    // re-aligned phone by a fraction of a millisecond.)
    if (round % 8 == 0) {
      const auto a = align::makeAligner("auto");
      const auto b = align::makeAligner("auto");
      const Round one = correct(file, history, a.get());
      const Round two = correct(file, history, b.get());
      EXPECT_EQ(one.chart, two.chart);
      EXPECT_EQ(one.plan.edits, plan.edits);
      EXPECT_EQ(two.plan.edits, plan.edits);
      ++determinismChecked;
    }
    // Giving the output back unchanged changes nothing.
    output = record(r.chart, plan.edits);
    lastEdits = plan.edits;
    const Round back = correct(core::parseJsonChart(core::formatJsonChart(output), "take.json"),
                               readTimingHistory(historyPath()));
    EXPECT_EQ(back.plan.count(WordEdit::Realigned), 0);
    EXPECT_EQ(back.plan.count(WordReason::Moved), 0);
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(back.chart.words[i].startSec, output.words[i].startSec) << "given back: word " << i + 1;
      EXPECT_EQ(back.chart.words[i].endSec, output.words[i].endSec) << "given back: word " << i + 1;
    }
    ASSERT_EQ(back.chart.phones.size(), output.phones.size());
    for (std::size_t p = 0; p < output.phones.size(); ++p) {
      EXPECT_EQ(back.chart.phones[p].phone, output.phones[p].phone);
      EXPECT_EQ(back.chart.phones[p].startSec, output.phones[p].startSec) << "given back: phone " << p;
      EXPECT_EQ(back.chart.phones[p].endSec, output.phones[p].endSec) << "given back: phone " << p;
    }
    if (::testing::Test::HasFailure()) break;  // one round's failures, not a cascade
  }
  // The test saw what it claims to test.
  EXPECT_EQ(edits, c.rounds);
  EXPECT_GT(keptPhonesChecked, 5 * c.rounds);
  EXPECT_GT(joinsChecked, c.rounds);
  EXPECT_GT(phoneEditsChecked, 0);
  EXPECT_GT(determinismChecked, 0);
  EXPECT_GT(undoneChecked, 0);
  std::printf("%s: %d edits, %d kept phones, %d joins, %d phone edits, %d undos checked\n", c.name, edits,
              keptPhonesChecked, joinsChecked, phoneEditsChecked, undoneChecked);
}

// 320 edits over four takes: read speech (LJ Speech) and spontaneous, hoarse speech (MFA).
INSTANTIATE_TEST_SUITE_P(Takes, CorrectionsProperty,
                         ::testing::Values(TakeCase{"LJ001-0001", 90}, TakeCase{"LJ001-0003", 90},
                                           TakeCase{"mfa_acoustic_um", 80}, TakeCase{"mfa_cold_um", 60}),
                         [](const auto& param) {
                           std::string n = param.param.name;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

}  // namespace
}  // namespace speaku2::pipeline
