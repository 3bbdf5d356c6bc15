#pragma once
// The parts of a PocketSphinx acoustic model that a state-level forced alignment needs, read
// from the model folder: the phone set and triphone tree of the binary model definition
// (`mdef`, format of sphinxbase/pocketsphinx 5prealpha bin_mdef.c) and the HMM transition
// matrices (`transition_matrices`, s3 binary, tmat.c). Senone scores come from the decoder
// itself (PsDecoder::takeScores), so no Gaussians are read here.
//
// (Private to speaku2::align; owner: acoustic aligner work.)

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace speaku2::align::detail {

/// Word position of a triphone, as in PocketSphinx (mdef.h WORD_POSN_*).
enum class WordPos : int { Internal = 0, Begin = 1, End = 2, Single = 3 };

class PsModel {
 public:
  /// Reads `mdef` and `transition_matrices` in `modelDir`. Throws InputError naming the file
  /// when one is missing or not in the expected format.
  explicit PsModel(const std::filesystem::path& modelDir);

  /// CI phone id of an ARPAbet name ("AH", "SIL", "+NSN+"), -1 if the model lacks it.
  int ciPhone(const std::string& name) const;
  int silence() const { return sil_; }
  int senoneCount() const { return nSen_; }
  /// Phone id of base `b` between left context `l` and right context `r` at `pos`, backing off
  /// as PocketSphinx does (bin_mdef_phone_id_nearest): other word positions, then silence
  /// for filler or word-edge contexts, then the CI phone.
  int phone(int b, int l, int r, WordPos pos) const;
  /// The three emitting states' senones of a phone.
  std::array<int, 3> senones(int phoneId) const;
  /// Natural-log transition probabilities of a phone's HMM: [from state 0..2][to 0..3],
  /// 3 = exit; -infinity where a transition is not allowed.
  const std::array<std::array<float, 4>, 3>& transitions(int phoneId) const;
  /// The codebook (CI phone) of every senone, as bin_mdef_read's sen2cimap: the base phone of
  /// the first phone that uses it.
  std::vector<int> senoneCodebooks() const;
  /// Sets mark[s] for the senones of phone(b, l, r, pos) and of the CI phone `b`; a context
  /// of -1 stands for every phone of the model (a word edge: whatever the grammar puts there).
  void markSenones(int b, int l, int r, WordPos pos, std::vector<char>& mark) const;
  /// Sets mark[s] for the senones of silence and of every filler phone.
  void markFillerSenones(std::vector<char>& mark) const;

 private:
  int exact(int b, int l, int r, int pos) const;
  bool filler(int ci) const;

  struct TreeNode {
    std::int16_t ctx;
    std::int16_t nDown;
    std::int32_t down;  ///< child offset, or phone id at a leaf
  };
  struct Phone {
    std::int32_t ssid;
    std::int32_t tmat;
    std::uint8_t info[4];  ///< CI: filler flag; CD: word position, base, left, right
  };
  std::vector<std::string> ciNames_;
  std::vector<TreeNode> tree_;
  std::vector<Phone> phones_;
  std::vector<std::uint16_t> sseq_;  ///< nSseq x 3 senone ids
  std::vector<std::array<std::array<float, 4>, 3>> tmat_;
  int nCi_ = 0;
  int nSen_ = 0;
  int sil_ = -1;
};

/// The bytes of one of the acoustic model's files, in one read of its size. Throws InputError
/// naming the file (and the package to reinstall) when it cannot be read.
std::string readModelFile(const std::filesystem::path& p);

}  // namespace speaku2::align::detail
