// Reader for the model definition and transition matrices of a PocketSphinx model
// (see ps_model.hpp).
#include "ps_model.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "speaku2/core/error.hpp"

namespace speaku2::align::detail {
namespace {

constexpr std::int32_t kMdefMagic = 0x46444d42;  // "BMDF", little-endian (bin_mdef.h)
constexpr std::uint32_t kS3Magic = 0x11223344;   // sphinxbase bio.h BYTE_ORDER_MAGIC
constexpr double kTmatFloor = 1e-4;               // PocketSphinx -tmatfloor default


/// Bounds-checked little-endian reader over a file's bytes.
class Bytes {
 public:
  Bytes(const std::string& data, const std::filesystem::path& file) : d_(data), file_(file) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  const char* take(std::size_t n) {
    need(n);
    const char* p = d_.data() + at_;
    at_ += n;
    return p;
  }
  std::size_t at() const { return at_; }
  void seek(std::size_t to) {
    if (to > d_.size()) fail("is shorter than its header says");
    at_ = to;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("acoustic: model file " + file_.string() + " " + what +
                     "; reinstall pocketsphinx-en-us or use --aligner energy");
  }

 private:
  void need(std::size_t n) const {
    if (at_ + n > d_.size()) fail("ends early (truncated?)");
  }
  const std::string& d_;
  std::filesystem::path file_;
  std::size_t at_ = 0;
};

}  // namespace

PsModel::PsModel(const std::filesystem::path& modelDir) {
  {
    const auto file = modelDir / "mdef";
    const std::string data = readModelFile(file);
    Bytes b(data, file);
    if (b.get<std::int32_t>() != kMdefMagic) b.fail("is not a binary PocketSphinx model definition");
    b.get<std::int32_t>();  // format version
    const auto hdr = b.get<std::int32_t>();
    if (hdr < 0) b.fail("has a bad header");
    b.take(std::size_t(hdr));
    nCi_ = b.get<std::int32_t>();
    const auto nPhone = b.get<std::int32_t>();
    const auto nEmit = b.get<std::int32_t>();
    b.get<std::int32_t>();  // CI senones
    nSen_ = b.get<std::int32_t>();
    const auto nTmat = b.get<std::int32_t>();
    const auto nSseq = b.get<std::int32_t>();
    b.get<std::int32_t>();  // phones of context
    const auto nTree = b.get<std::int32_t>();
    b.get<std::int32_t>();  // silence (recomputed by name below, as bin_mdef_read does)
    if (nCi_ <= 0 || nPhone < nCi_ || nEmit != 3 || nSen_ <= 0 || nTmat <= 0 || nSseq <= 0 || nTree < 4) {
      b.fail("describes a model this aligner does not support (needs 3-state HMMs)");
    }
    const std::size_t names = b.at();
    for (int i = 0; i < nCi_; ++i) {
      std::string name;
      for (char c = *b.take(1); c != '\0'; c = *b.take(1)) name += c;
      ciNames_.push_back(name);
    }
    b.seek(names + ((b.at() - names + 3) & ~std::size_t(3)));
    tree_.resize(std::size_t(nTree));
    for (auto& n : tree_) {
      n.ctx = b.get<std::int16_t>();
      n.nDown = b.get<std::int16_t>();
      n.down = b.get<std::int32_t>();
    }
    phones_.resize(std::size_t(nPhone));
    for (auto& p : phones_) {
      p.ssid = b.get<std::int32_t>();
      p.tmat = b.get<std::int32_t>();
      std::memcpy(p.info, b.take(4), 4);
      if (p.ssid < 0 || p.ssid >= nSseq || p.tmat < 0 || p.tmat >= nTmat) b.fail("has a phone out of range");
    }
    const auto sseqSize = b.get<std::int32_t>();
    if (sseqSize != nSseq * 3) b.fail("has senone sequences of an unexpected size");
    sseq_.resize(std::size_t(sseqSize));
    for (auto& s : sseq_) {
      s = b.get<std::uint16_t>();
      if (s >= nSen_) b.fail("has a senone out of range");
    }
    sil_ = ciPhone("SIL");
    if (sil_ < 0) b.fail("has no SIL phone");
  }
  {
    const auto file = modelDir / "transition_matrices";
    const std::string data = readModelFile(file);
    Bytes b(data, file);
    // s3 header: "s3\n", "name value\n" lines, "endhdr\n", then the byte-order mark.
    const auto end = data.find("endhdr\n");
    if (data.rfind("s3\n", 0) != 0 || end == std::string::npos) b.fail("has no s3 header");
    b.seek(end + 7);
    if (b.get<std::uint32_t>() != kS3Magic) b.fail("is in the other byte order (not supported)");
    const auto n = b.get<std::int32_t>();
    const auto src = b.get<std::int32_t>();
    const auto dst = b.get<std::int32_t>();
    const auto count = b.get<std::int32_t>();
    if (src != 3 || dst != 4 || n <= 0 || count != n * src * dst) b.fail("does not hold 3-state transition matrices");
    tmat_.resize(std::size_t(n));
    for (auto& t : tmat_) {
      for (auto& row : t) {
        double p[4];
        double sum = 0;
        for (double& v : p) sum += (v = double(b.get<float>()));
        for (double& v : p) {
          v = sum > 0 ? v / sum : 0.0;
          if (v > 0 && v < kTmatFloor) v = kTmatFloor;  // vector_nz_floor, as tmat_init
        }
        sum = p[0] + p[1] + p[2] + p[3];
        for (int k = 0; k < 4; ++k) {
          row[std::size_t(k)] = p[k] > 0 ? float(std::log(p[k] / sum))
                                         : -std::numeric_limits<float>::infinity();
        }
      }
    }
    for (const auto& p : phones_) {
      if (std::size_t(p.tmat) >= tmat_.size()) b.fail("has fewer matrices than the model definition uses");
    }
  }
}

int PsModel::ciPhone(const std::string& name) const {
  for (int i = 0; i < nCi_; ++i)
    if (ciNames_[std::size_t(i)] == name) return i;
  return -1;
}

bool PsModel::filler(int ci) const { return phones_[std::size_t(ci)].info[0] != 0; }

int PsModel::exact(int b, int l, int r, int pos) const {
  const int ctx[4] = {pos, b, filler(l) ? sil_ : l, filler(r) ? sil_ : r};
  std::size_t first = 0;
  int count = 4;  // the top level holds the word positions
  for (int level = 0; level < 4; ++level) {
    std::size_t i = first;
    for (; i < first + std::size_t(count); ++i)
      if (i < tree_.size() && tree_[i].ctx == ctx[level]) break;
    if (i == first + std::size_t(count) || i >= tree_.size()) return -1;
    if (tree_[i].nDown == 0) return tree_[i].down;
    first = std::size_t(tree_[i].down);
    count = tree_[i].nDown;
  }
  return -1;
}

int PsModel::phone(int b, int l, int r, WordPos pos) const {
  if (b < 0 || b >= nCi_) return -1;
  if (l < 0 || r < 0 || filler(b)) return b;
  const int want = int(pos);
  if (int p = exact(b, l, r, want); p >= 0) return p;
  for (int other = 0; other < 4; ++other)
    if (other != want)
      if (int p = exact(b, l, r, other); p >= 0) return p;
  int nl = l, nr = r;
  if (filler(l) || pos == WordPos::Begin || pos == WordPos::Single) nl = sil_;
  if (filler(r) || pos == WordPos::End || pos == WordPos::Single) nr = sil_;
  if (nl != l || nr != r) {
    if (int p = exact(b, nl, nr, want); p >= 0) return p;
    for (int other = 0; other < 4; ++other)
      if (other != want)
        if (int p = exact(b, nl, nr, other); p >= 0) return p;
  }
  return b;
}

std::array<int, 3> PsModel::senones(int phoneId) const {
  const auto ss = std::size_t(phones_[std::size_t(phoneId)].ssid) * 3;
  return {int(sseq_[ss]), int(sseq_[ss + 1]), int(sseq_[ss + 2])};
}

const std::array<std::array<float, 4>, 3>& PsModel::transitions(int phoneId) const {
  return tmat_[std::size_t(phones_[std::size_t(phoneId)].tmat)];
}

std::vector<int> PsModel::senoneCodebooks() const {
  std::vector<int> cb(std::size_t(nSen_), -1);
  for (std::size_t i = 0; i < phones_.size(); ++i) {
    const int base = int(i) < nCi_ ? int(i) : int(phones_[i].info[1]);
    for (int s : senones(int(i)))
      if (cb[std::size_t(s)] < 0) cb[std::size_t(s)] = base;
  }
  for (auto& c : cb)
    if (c < 0) c = 0;  // a senone no phone uses: never scored for a path
  return cb;
}

void PsModel::markSenones(int b, int l, int r, WordPos pos, std::vector<char>& mark) const {
  if (b < 0 || b >= nCi_) return;
  mark.resize(std::size_t(nSen_), 0);
  for (int s : senones(b)) mark[std::size_t(s)] = 1;
  for (int cl = l < 0 ? 0 : l; cl < (l < 0 ? nCi_ : l + 1); ++cl)
    for (int cr = r < 0 ? 0 : r; cr < (r < 0 ? nCi_ : r + 1); ++cr)
      for (int s : senones(phone(b, cl, cr, pos))) mark[std::size_t(s)] = 1;
}

void PsModel::markFillerSenones(std::vector<char>& mark) const {
  mark.resize(std::size_t(nSen_), 0);
  for (int ci = 0; ci < nCi_; ++ci)
    if (ci == sil_ || filler(ci))
      for (int s : senones(ci)) mark[std::size_t(s)] = 1;
}

std::string readModelFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    throw InputError("acoustic: cannot read " + p.string() +
                     "; reinstall pocketsphinx-en-us or use --aligner energy");
  }
  // In one read of the file's size (growing a string character by character cost a fifth of
  // a short take's start-up: copies and page faults).
  std::string data;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0 && in) {
    data.resize(std::size_t(size));
    in.read(data.data(), size);
    if (in.gcount() == size) return data;
    in.clear();
    in.seekg(0, std::ios::beg);
  }
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace speaku2::align::detail
