// Manual correction: deciding which script words a corrections file locks (planCorrections).
// Reading the file and aligning around its locks: corrections_file.cpp.
#include "speaku2/pipeline/corrections.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/pipeline/timing_history.hpp"
#include "corrections_detail.hpp"

namespace speaku2::pipeline {
namespace fs = std::filesystem;
namespace {

// A run of re-aligned words keeps at least this share of the time it had before; otherwise the
// kept word next to it is re-aligned too. 0.6 is a judgement: a speaker's articulation rate
// varies by tens of percent between phrases (Miller, Grosjean & Lomanto 1984), so words the
// aligner had right can shrink that much; squeezed further, they are being crushed.
constexpr double kMinRunShare = 0.6;
// A corrections file of which fewer than this share of the words line up with the script's
// (retyped and dropped words do not) is taken for another recording's. Measured on the 39
// scripts of the dev set (../shared/data/dev), each script's words given as every other one's
// corrections (1482 pairs): at most half of a file's words line up by chance (the same "the",
// "of", "in" in the same order; 2 pairs at exactly half, median 6%). An animator's own file
// only differs where they retyped or typed in words, which leaves most of it lining up.
constexpr double kMinMatchedShare = 0.5;
// Duration assumed for a word with no previous time (added or retyped): about the mean word
// length in the dev set's read speech (LJ Speech: 0.3 s per word including short pauses).
constexpr double kTypicalWordSec = 0.3;

// One step of a word-level edit script between sequences A and B.
struct Step {
  int a = -1;  ///< index into A, -1: B's word is extra
  int b = -1;  ///< index into B, -1: A's word is missing in B
  bool same = false;
};

// Levenshtein alignment of two word lists (unit costs), traced back preferring a match, then a
// missing or extra word, then a substitution: a substitution only where it is strictly cheaper,
// so "one word retyped" is one, but "one word added here, one dropped there" is not two.
std::vector<Step> diffWords(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<int> d((n + 1) * (m + 1));
  auto at = [&](std::size_t i, std::size_t j) -> int& { return d[i * (m + 1) + j]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = int(i);
  for (std::size_t j = 0; j <= m; ++j) at(0, j) = int(j);
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const int sub = at(i - 1, j - 1) + (a[i - 1] == b[j - 1] ? 0 : 1);
      at(i, j) = std::min({sub, at(i - 1, j) + 1, at(i, j - 1) + 1});
    }
  }
  std::vector<Step> steps;
  std::size_t i = n, j = m;
  while (i > 0 || j > 0) {
    if (i > 0 && j > 0 && a[i - 1] == b[j - 1] && at(i, j) == at(i - 1, j - 1)) {
      steps.push_back({int(i - 1), int(j - 1), true});
      --i, --j;
    } else if (i > 0 && at(i, j) == at(i - 1, j) + 1) {
      steps.push_back({int(i - 1), -1, false});
      --i;
    } else if (j > 0 && at(i, j) == at(i, j - 1) + 1) {
      steps.push_back({-1, int(j - 1), false});
      --j;
    } else {
      steps.push_back({int(i - 1), int(j - 1), false});
      --i, --j;
    }
  }
  std::reverse(steps.begin(), steps.end());
  return steps;
}

std::vector<std::string> keys(const std::vector<core::TimedWord>& words) {
  std::vector<std::string> k;
  for (const auto& w : words) k.push_back(matchKey(w.text));
  return k;
}

// How a corrections file relates to one recorded run: per file word, the run's word with the
// same text in the diff (if any) and whether the word is the user's.
struct RunMatch {
  std::vector<std::optional<std::size_t>> runWord;  ///< per file word
  std::vector<bool> users;                          ///< per file word: corrected by the user
  std::size_t usersCount = 0;
  /// File words not where the run wrote them (no word of the run, or other times), whatever
  /// the run did to them: what a chart read at the wrong frame rate shows.
  std::size_t offCount = 0;
  /// Seconds the file's words not the user's are from the run's times, summed: 0 for the run
  /// whose output the file is.
  double offSec = 0.0;
};

// Which words of the file the user changed, were the file made from `run`'s output: those with
// no word of the run, with other times than the run's, or that the run had locked as corrected
// (a correction made earlier and still at its time).
RunMatch matchRun(const std::vector<core::TimedWord>& file, const TimingRecord& run, double toleranceSec) {
  RunMatch m;
  m.runWord.assign(file.size(), std::nullopt);
  m.users.assign(file.size(), true);
  std::size_t where = 0;  // file words at the run's times
  for (const Step& s : diffWords(keys(run.words), keys(file))) {
    if (!s.same) continue;
    const auto a = std::size_t(s.a), b = std::size_t(s.b);
    const auto& p = run.words[a];
    const auto& f = file[b];
    m.runWord[b] = a;
    const bool moved = std::abs(p.startSec - f.startSec) > toleranceSec ||
                       std::abs(p.endSec - f.endSec) > toleranceSec;
    m.users[b] = moved || (a < run.edits.size() && run.edits[a] == WordEdit::Corrected);
    if (!moved) ++where;
    if (!m.users[b]) m.offSec += std::abs(p.startSec - f.startSec) + std::abs(p.endSec - f.endSec);
  }
  m.usersCount = std::size_t(std::count(m.users.begin(), m.users.end(), true));
  m.offCount = file.size() - where;
  return m;
}

// The recorded run the file was made from: the one that leaves the fewest words to the user,
// then the fewest words off its times, then the fewest phone times (a round that only moved phone boundaries), then the one whose
// times the file's other words have (two runs a few microseconds apart: the file is one of
// them). On a tie the oldest, so that the output of a correction (recorded after the run the
// file was made from) never takes its place: re-running the same command compares with the
// same run.
std::optional<std::size_t> baseRun(const core::TimingChart& file, const TimingHistory& history,
                                   double toleranceSec, RunMatch* match) {
  std::optional<std::size_t> best;
  detail::PhoneChanges bestPhones;
  double bestOffSec = 0.0;
  for (std::size_t r = 0; r < history.size(); ++r) {
    RunMatch m = matchRun(file.words, history[r], toleranceSec);
    // Equal users: fewer words off the run's times (a word locked in a run at the file's time
    // explains it better than a word moved from another time).
    const bool tie = best && m.usersCount == match->usersCount && m.offCount == match->offCount;
    const bool fewer = best && (m.usersCount < match->usersCount ||
                                (m.usersCount == match->usersCount && m.offCount < match->offCount));
    if (best && !tie && !fewer) continue;
    const detail::PhoneChanges phones = detail::phoneChanges(file, history[r], m.runWord, toleranceSec);
    // Closer by more than rounding (the history keeps microseconds).
    constexpr double kCloserSec = 1e-7;
    const double offSec = m.offSec + phones.offSec;
    const bool closer = phones.count == bestPhones.count && offSec < bestOffSec - kCloserSec;
    if (!best || fewer || (tie && (phones.count < bestPhones.count || closer))) {
      best = r;
      bestPhones = phones;
      bestOffSec = offSec;
      *match = std::move(m);
    }
  }
  return best;
}

// Undo: per file word, the times a recorded run's aligner gave it, when the run the file was
// made from (`base`, matched as `match`) had locked it as corrected and the file now puts it
// back there (within `toleranceSec`) in another run that did not lock it: the newest such run.
// Compared with the base run alone such a word differs from the locked time, so it was taken as
// a new correction at the aligner's time, and the words re-aligned around the old correction
// stayed where it had pushed them.
std::vector<std::optional<std::pair<double, double>>> undoneTimes(const std::vector<core::TimedWord>& file,
                                                                  const TimingHistory& history, std::size_t base,
                                                                  const RunMatch& match, double toleranceSec) {
  std::vector<std::optional<std::pair<double, double>>> at(file.size());
  const TimingRecord& b = history[base];
  std::vector<std::size_t> undoable;  // file words the base run had locked and the file moved
  for (std::size_t j = 0; j < file.size(); ++j) {
    const auto a = match.runWord[j];
    if (a && *a < b.edits.size() && b.edits[*a] == WordEdit::Corrected && match.users[j] &&
        (std::abs(b.words[*a].startSec - file[j].startSec) > toleranceSec ||
         std::abs(b.words[*a].endSec - file[j].endSec) > toleranceSec)) {
      undoable.push_back(j);
    }
  }
  for (std::size_t r = history.size(); r-- > 0 && !undoable.empty();) {
    if (r == base) continue;
    const RunMatch m = matchRun(file, history[r], toleranceSec);
    for (const std::size_t j : undoable) {
      if (at[j] || !m.runWord[j] || m.users[j]) continue;  // not at this run's time, or locked there
      const auto& w = history[r].words[*m.runWord[j]];
      at[j] = std::make_pair(w.startSec, w.endSec);
    }
  }
  return at;
}

}  // namespace

std::string_view toString(WordEdit edit) {
  switch (edit) {
    case WordEdit::Aligned: return "aligned";
    case WordEdit::Corrected: return "corrected";
    case WordEdit::Kept: return "kept";
    case WordEdit::Realigned: return "realigned";
    case WordEdit::Added: return "added";
    case WordEdit::Retyped: return "retyped";
  }
  return "aligned";
}

std::optional<WordEdit> wordEditFromString(std::string_view name) {
  for (const WordEdit e : {WordEdit::Aligned, WordEdit::Corrected, WordEdit::Kept, WordEdit::Realigned,
                           WordEdit::Added, WordEdit::Retyped}) {
    if (toString(e) == name) return e;
  }
  return std::nullopt;
}

TimingHistory alignedHistory(const core::TimingChart& chart, double fps) {
  TimingRecord r;
  r.run = 1;
  r.fps = fps;
  r.words = chart.words;
  r.edits.assign(chart.words.size(), WordEdit::Aligned);
  return {r};
}

int CorrectionPlan::count(WordEdit edit) const {
  return int(std::count(edits.begin(), edits.end(), edit));
}

int CorrectionPlan::count(WordReason reason) const {
  return int(std::count(reasons.begin(), reasons.end(), reason));
}

std::string_view describe(WordReason reason) {
  switch (reason) {
    case WordReason::None: return "aligned";
    case WordReason::Moved: return "you moved its times";
    case WordReason::SharedBoundary: return "shares a boundary you moved with the word next to it";
    case WordReason::EarlierRound: return "corrected in an earlier round, still at your times";
    case WordReason::Unchanged: return "unchanged since the output the file was made from";
    case WordReason::Undone: return "correction undone: back where the aligner had it";
    case WordReason::NextToCorrection: return "next to a correction";
    case WordReason::Overlapped: return "a correction overlaps it";
    case WordReason::Squeezed: return "the re-aligned words next to it had too little time";
    case WordReason::Added: return "not in the corrections file";
    case WordReason::Retyped: return "the corrections file has another word here";
  }
  return "aligned";
}

std::string matchKey(std::string_view word) {
  std::string k;
  for (const char c : word) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '\'' || u >= 0x80) k += static_cast<char>(std::tolower(u));
  }
  return k;
}

namespace {

// What the run the file was made from says of one file word.
struct FileWordPast {
  bool changed = true;  ///< the user's (every word, without a recorded run)
  std::optional<std::size_t> runWord;  ///< its word in the base run
  std::optional<std::pair<double, double>> times;  ///< the base run's times for it
  std::optional<WordEdit> edit;                    ///< what the base run did to it
  std::optional<std::pair<double, double>> undone;  ///< a correction undone: the aligner's times
};

// What planCorrections decides for one script word, besides CorrectionPlan's per-word fields.
struct WordDecision {
  std::optional<std::pair<double, double>> lockAt;  ///< locked there; nullopt: aligned
  std::optional<double> previousDurSec;  ///< from the run the file was made from
  bool undone = false;                   ///< a correction undone (kept where the aligner had it)
  std::optional<WordEdit> baseEdit;      ///< what the base run did to it
  std::optional<std::pair<double, double>> baseAt;  ///< the base run's times for it
  std::optional<std::size_t> baseWord;   ///< its word in the base run
};

// Which file words the user changed since the run the file was made from (all of them
// without a recorded run), with that run's times and edits.
std::vector<FileWordPast> pastOf(const std::vector<core::TimedWord>& file, const TimingHistory& history,
                                 std::optional<std::size_t> base, const RunMatch& match, double toleranceSec) {
  std::vector<FileWordPast> past(file.size());
  if (!base) return past;
  const TimingRecord& b = history[*base];
  for (std::size_t j = 0; j < file.size(); ++j) {
    past[j].changed = match.users[j];
    past[j].runWord = match.runWord[j];
    if (const auto a = match.runWord[j]) {
      past[j].times = std::make_pair(b.words[*a].startSec, b.words[*a].endSec);
      if (*a < b.edits.size()) past[j].edit = b.edits[*a];
    }
  }
  const auto undone = undoneTimes(file, history, *base, match, toleranceSec);
  for (std::size_t j = 0; j < file.size(); ++j) past[j].undone = undone[j];
  return past;
}

// Lines the script's words up with the file's: each script word's first edit and lock, the
// file words the script lacks. Returns how many words are the same in both.
int lineUp(const std::vector<core::ScriptWord>& script, const std::vector<core::TimedWord>& file,
           const std::vector<FileWordPast>& past, double toleranceSec, CorrectionPlan& plan,
           std::vector<WordDecision>& words) {
  std::vector<std::string> scriptKeys;
  for (const auto& w : script) scriptKeys.push_back(matchKey(w.text));
  int matched = 0;
  for (const Step& s : diffWords(scriptKeys, keys(file))) {
    if (s.a < 0) {
      const auto& f = file[std::size_t(s.b)];
      plan.dropped.push_back({f.text, f.startSec, f.endSec});
      continue;
    }
    const auto i = std::size_t(s.a);
    if (s.b < 0) continue;  // stays Added
    const auto j = std::size_t(s.b);
    plan.fileWord[i] = j;
    if (!s.same) {
      plan.edits[i] = WordEdit::Retyped;
      plan.reasons[i] = WordReason::Retyped;
      plan.fileText[i] = file[j].text;
      continue;
    }
    ++matched;
    const FileWordPast& p = past[j];
    WordDecision& w = words[i];
    if (p.times) w.previousDurSec = p.times->second - p.times->first;
    w.baseEdit = p.edit;
    w.baseAt = p.times;
    w.baseWord = p.runWord;
    if (p.undone) {  // a correction undone: kept where the aligner had it
      plan.edits[i] = WordEdit::Kept;
      plan.reasons[i] = WordReason::Undone;
      w.lockAt = *p.undone;
      w.undone = true;
    } else if (p.changed || !p.times) {
      plan.edits[i] = WordEdit::Corrected;
      const bool moved = !p.times || std::abs(p.times->first - file[j].startSec) > toleranceSec ||
                         std::abs(p.times->second - file[j].endSec) > toleranceSec;
      plan.reasons[i] = moved ? WordReason::Moved : WordReason::EarlierRound;
      w.lockAt = std::make_pair(file[j].startSec, file[j].endSec);
    } else {
      plan.edits[i] = WordEdit::Kept;
      plan.reasons[i] = WordReason::Unchanged;
      w.lockAt = *p.times;
    }
  }
  return matched;
}

// Throws InputError when too few of the file's words line up with the script's.
void checkLinedUp(const CorrectionPlan& plan, int matched, std::size_t fileWords, const std::string& src) {
  if (matched == 0) {
    throw InputError("corrections: " + src + ": none of its " + std::to_string(fileWords) +
                     " words matches the script's words; is it the file for this recording?");
  }
  if (double(matched) < kMinMatchedShare * double(fileWords)) {
    throw InputError("corrections: " + src + ": only " + std::to_string(matched) + " of its " +
                     std::to_string(fileWords) + " words line up with the script's (" +
                     std::to_string(plan.count(WordEdit::Retyped)) + " retyped, " +
                     std::to_string(plan.dropped.size()) + " not in the script), so it does not seem "
                     "to be this recording's chart; give the file made from this recording's "
                     "output (NAME.words.tsv, NAME.TextGrid, NAME.chart.txt), or, if the script "
                     "changed since, run sync without --corrections first");
  }
}

// Word k is aligned again (it was kept), for `why`.
void realign(CorrectionPlan& plan, std::vector<WordDecision>& words, std::size_t k, WordReason why) {
  plan.edits[k] = WordEdit::Realigned;
  plan.reasons[k] = why;
  words[k].lockAt.reset();
}

// Neighbours follow: a kept word next to a word corrected in this round, an added or retyped
// word, or a correction undone, is re-aligned. An undone correction also frees the words the base run had
// re-aligned around it (contiguous on either side): they were where that correction pushed them.
void releaseNeighbours(CorrectionPlan& plan, std::vector<WordDecision>& words) {
  const std::size_t n = words.size();
  std::vector<WordEdit> before = plan.edits;
  const auto release = [&](std::size_t k) {
    if (k < n && plan.edits[k] == WordEdit::Kept && !words[k].undone) {
      realign(plan, words, k, WordReason::NextToCorrection);
    }
  };
  // Word k continues the base run's re-aligned block that reaches the undone word from `from`.
  const auto pushed = [&](std::size_t k, std::size_t from) {
    return k < n && words[from].baseEdit == WordEdit::Realigned && words[k].baseEdit == WordEdit::Realigned &&
           (plan.edits[k] == WordEdit::Kept || plan.edits[k] == WordEdit::Realigned) && !words[k].undone;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const WordEdit e = before[i];
    if (e != WordEdit::Corrected && e != WordEdit::Added && e != WordEdit::Retyped && !words[i].undone) continue;
    // A correction from an earlier round is where it was: its neighbours followed it then, and
    // stay where they are now (kept).
    if (e == WordEdit::Corrected && plan.reasons[i] == WordReason::EarlierRound) continue;
    release(i - 1);
    release(i + 1);
    if (!words[i].undone) continue;
    for (std::size_t k = i + 2; pushed(k, k - 1); ++k) release(k);
    for (std::size_t k = i - 2; pushed(k, k + 1); --k) release(k);
  }
}

// Overlaps between locks: a kept word gives way (re-aligned); two corrected words that
// overlap are the user's to resolve (InputError).
void resolveOverlaps(const std::vector<core::ScriptWord>& script, CorrectionPlan& plan,
                     std::vector<WordDecision>& words, double toleranceSec, bool previous,
                     const std::string& src) {
  const std::size_t n = words.size();
  for (bool again = true; again;) {
    again = false;
    std::optional<std::size_t> last;
    for (std::size_t i = 0; i < n; ++i) {
      if (!words[i].lockAt) continue;
      if (last && words[i].lockAt->first < words[*last].lockAt->second - toleranceSec) {
        // A kept word gives way, one put back by an undo last: it is where the user put it.
        const auto gives = [&](std::size_t k, bool undoneToo) {
          return plan.edits[k] == WordEdit::Kept && (undoneToo || !words[k].undone);
        };
        std::size_t give = gives(i, false) ? i : gives(*last, false) ? *last : gives(i, true) ? i
                           : gives(*last, true) ? *last : n;
        if (give == n) {
          auto locked = [&](std::size_t k) {
            core::TimedWord w;
            w.text = script[k].text;
            std::tie(w.startSec, w.endSec) = *words[k].lockAt;
            return w;
          };
          throw InputError(
              "corrections: " + src + ": " + core::describeOverlap(locked(*last), locked(i)) +
              "; both are kept exactly as corrected, so move one boundary" +
              (previous ? std::string()
                        : " (no earlier sync output of this name is recorded in OUTDIR, so every "
                          "word of the file is locked; correct a file that sync wrote into OUTDIR "
                          "and only the words you change are locked)"));
        }
        realign(plan, words, give, WordReason::Overlapped);
        again = true;
        break;
      }
      last = i;
    }
  }
}

// A re-aligned run squeezed to less than kMinRunShare of its previous length frees the kept
// word beyond it (right first), so a big correction ripples as far as it needs to.
void rippleSqueezedRuns(CorrectionPlan& plan, std::vector<WordDecision>& words) {
  const std::size_t n = words.size();
  for (bool again = true; again;) {
    again = false;
    for (std::size_t a = 0; a < n && !again; ++a) {
      if (words[a].lockAt || (a > 0 && !words[a - 1].lockAt)) continue;  // a starts a run of free words
      std::size_t b = a;
      double needSec = 0.0;
      for (; b < n && !words[b].lockAt; ++b) needSec += words[b].previousDurSec.value_or(kTypicalWordSec);
      const double fromSec = a > 0 ? words[a - 1].lockAt->second : 0.0;
      if (b == n || words[b].lockAt->first - fromSec >= kMinRunShare * needSec) continue;
      for (const std::size_t k : {b, a - 1}) {
        if (k < n && plan.edits[k] == WordEdit::Kept && !words[k].undone) {
          realign(plan, words, k, WordReason::Squeezed);
          again = true;
          break;
        }
      }
    }
  }
}

// The plan's locks, in word order, without overlap.
void addLocks(CorrectionPlan& plan, const std::vector<WordDecision>& words) {
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (!words[i].lockAt) continue;
    align::WordLock l{i, words[i].lockAt->first, words[i].lockAt->second};
    // Locks that touch within the file's rounding overlap by at most toleranceSec: the kept
    // word gives way, so a corrected word keeps its times exactly and the chart has no overlap.
    if (!plan.locks.empty() && l.startSec < plan.locks.back().endSec) {
      auto& prev = plan.locks.back();
      if (plan.edits[prev.wordIndex] == WordEdit::Kept || plan.edits[i] != WordEdit::Kept) {
        prev.endSec = std::max(prev.startSec, l.startSec);
      }
      l.startSec = std::max(l.startSec, prev.endSec);
    }
    l.endSec = std::max(l.endSec, l.startSec);
    plan.locks.push_back(l);
  }
}

}  // namespace

CorrectionPlan planCorrections(const std::vector<core::ScriptWord>& script,
                               const core::TimingChart& corrections, const TimingHistory& history,
                               double toleranceSec, std::string_view sourceName,
                               const std::vector<core::Pronunciation>& pronunciations) {
  const std::string src(sourceName);
  CorrectionPlan plan;
  const std::size_t n = script.size();
  plan.edits.assign(n, WordEdit::Added);
  plan.reasons.assign(n, WordReason::Added);
  plan.fileText.assign(n, "");
  plan.fileWord.assign(n, std::nullopt);
  plan.movedPhoneEdges.assign(n, 0);
  plan.alignNotes.assign(n, "");
  std::vector<WordDecision> words(n);

  const auto& file = corrections.words;
  RunMatch match;
  const std::optional<std::size_t> base = baseRun(corrections, history, toleranceSec, &match);
  const bool previous = base.has_value();
  if (base) plan.baseRun = history[*base].run;
  const std::vector<FileWordPast> past = pastOf(file, history, base, match, toleranceSec);

  const int matched = lineUp(script, file, past, toleranceSec, plan, words);
  checkLinedUp(plan, matched, file.size(), src);
  std::vector<detail::BaseWord> bases(n);
  for (std::size_t i = 0; i < n; ++i) bases[i] = {words[i].baseAt, words[i].baseWord};
  if (previous) detail::markSharedBoundaries(plan, bases, file, toleranceSec);
  if (previous) releaseNeighbours(plan, words);
  resolveOverlaps(script, plan, words, toleranceSec, previous, src);
  if (previous) rippleSqueezedRuns(plan, words);
  addLocks(plan, words);
  if (previous) detail::findJoins(plan, bases, file, toleranceSec);
  detail::lockPhones(plan, corrections, base ? &history[*base] : nullptr, bases, pronunciations, toleranceSec);
  return plan;
}

namespace {

bool sameFps(double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(a, b); }

}  // namespace

std::string detail::fpsText(double fps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", fps);
  return buf;
}

void checkChartFrameRate(std::string_view chartText, double fps, const TimingHistory& history,
                         std::string_view sourceName, std::string_view who) {
  if (history.empty()) return;
  std::vector<double> rates = {fps};
  for (const auto& r : history) rates.push_back(r.fps);
  rates.insert(rates.end(), std::begin(kCommonFps), std::end(kCommonFps));
  // Per rate: how many of the chart's words are not where a recorded run wrote them, read at
  // that rate (the fewest over the runs). Where the run wrote them, not whether the user had
  // locked them: after a round that corrected many words, those are still where that round's
  // output put them, and counting them as changes hid a wrong rate behind them.
  std::size_t words = 0;
  const auto offAt = [&](double rate) -> std::optional<std::size_t> {
    core::TimingChart chart;
    try {
      chart = core::parseThesisChart(chartText, rate, sourceName);
    } catch (const Error&) {
      return std::nullopt;
    }
    words = chart.words.size();
    std::optional<std::size_t> fewest;
    for (const auto& run : history) {
      const std::size_t off = matchRun(chart.words, run, correctionToleranceSec("thesis", rate)).offCount;
      if (!fewest || off < *fewest) fewest = off;
    }
    return fewest;
  };
  const auto atFps = offAt(fps);
  if (!atFps || words < 2 || 2 * *atFps <= words) return;  // most words are where sync put them
  std::optional<std::pair<double, std::size_t>> best;
  for (std::size_t i = 1; i < rates.size(); ++i) {
    bool seen = false;
    for (std::size_t k = 0; k < i; ++k) seen = seen || sameFps(rates[k], rates[i]);
    if (seen) continue;
    const auto u = offAt(rates[i]);
    if (u && (!best || *u < best->second)) best = std::make_pair(rates[i], *u);
  }
  if (!best || 4 * best->second > words) return;
  const std::string n = std::to_string(words);
  throw InputError(std::string(who) + ": " + std::string(sourceName) + ": this chart was written at " +
                   detail::fpsText(best->first) + " fps, not at --fps " + detail::fpsText(fps) + " (read at " +
                   detail::fpsText(best->first) + " fps, " + std::to_string(words - best->second) + " of its " + n +
                   " words are where sync put them; at " + detail::fpsText(fps) + " fps, " +
                   std::to_string(words - *atFps) + (words - *atFps == 1 ? " is" : " are") +
                   "); a thesis chart does not store its frame "
                   "rate: pass --fps " + detail::fpsText(best->first));
}

}  // namespace speaku2::pipeline
