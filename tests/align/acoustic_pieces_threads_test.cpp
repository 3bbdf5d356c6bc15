// A span aligned in pieces on several workers (acoustic_pieces.cpp): the cut recognitions,
// the pieces (longest first, each as soon as the cuts before its end are known) and edge
// refinement's tracks share one queue, so which worker runs what, and in which order, changes
// with the thread count. The chart must not.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "align_fixture.hpp"
#include "speaku2/align/acoustic_aligner.hpp"
#include "speaku2/align/energy_aligner.hpp"
#include "speaku2/core/script.hpp"

namespace speaku2::align {
namespace {
using namespace testing;

AcousticAligner piecesOn(int threads, double pieceSec) {
  AcousticOptions o;
  o.fallback = std::make_shared<EnergyAligner>();
  o.threads = threads;
  o.pieceSec = pieceSec;
  return AcousticAligner(o);
}

TEST(AcousticPiecesThreads, ThreeWorkersAndShortPiecesGiveTheOneThreadChart) {
  if (!AcousticAligner::modelInstalled()) GTEST_SKIP() << "pocketsphinx-en-us not installed";
  // Pieces of about 7 s: more cuts than workers, so pieces start while cuts are still being
  // recognised, and three workers on a machine that may have fewer cores.
  Prepared p = speakersTake();
  const auto one = piecesOn(1, 7.0);
  const auto three = piecesOn(3, 7.0);
  const auto a = one.align(p.input);
  const auto b = three.align(p.input);
  EXPECT_GE(one.lastStats().pieces, 4u) << "the take was hardly cut: the test shows little";
  EXPECT_EQ(one.lastStats().pieces, three.lastStats().pieces);
  EXPECT_EQ(one.lastStats().chunks, three.lastStats().chunks);
  EXPECT_EQ(one.lastStats().failedPieceSpans, three.lastStats().failedPieceSpans);
  expectSameChart(a, b);
  // Aligned again by the same aligners (their decoders kept): the same chart.
  EXPECT_EQ(three.align(p.input).words, b.words);
}

}  // namespace
}  // namespace speaku2::align
