#include "speaku2/core/dictionary.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cstdio>
#include <memory>
#include <string>
#include <unordered_map>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "text_lines.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace speaku2::core {
namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// NRL-only upper-case symbols: never ARPAbet, so a lexicon symbol spelled like this is NRL.
bool isNrlOnly(std::string_view sym) {
  return sym == "AX" || sym == "WH" || sym == "YU" || sym == "WW" || sym == "AN";
}

bool hasLower(std::string_view s) {
  for (const char c : s) {
    if (c >= 'a' && c <= 'z') return true;
  }
  return false;
}

/// "word(2)" -> "word"; anything else unchanged.
std::string_view stripVariant(std::string_view word) {
  if (word.size() < 4 || word.back() != ')') return word;
  const std::size_t open = word.rfind('(');
  if (open == std::string_view::npos || open == 0 || open + 2 >= word.size()) return word;
  for (std::size_t i = open + 1; i + 1 < word.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(word[i]))) return word;
  }
  return word.substr(0, open);
}

/// ARPAbet phone (optional stress digit) -> phoneme, as phonemeFromArpabet() but by a table
/// indexed by the first two letters: a linear search over 44 symbols per phone was most of the
/// CMUdict load time. Built from phonemeFromArpabet itself, so the two cannot disagree.
class ArpabetTable {
 public:
  ArpabetTable() {
    codes_.fill(kUnknown);
    for (const Phoneme ph : allPhonemes()) {
      const std::string_view a = toArpabet(ph);
      if (const auto back = phonemeFromArpabet(a); back && *back == ph) {
        codes_[slot(a)] = static_cast<std::uint8_t>(ph);
      }
    }
  }
  std::optional<Phoneme> find(std::string_view phone) const {
    std::size_t n = phone.size();
    char stress = 0;
    if (n > 1 && phone[n - 1] >= '0' && phone[n - 1] <= '9') {
      stress = phone[n - 1];
      --n;
    }
    if (n == 0 || n > 2) return std::nullopt;
    for (std::size_t i = 0; i < n; ++i) {
      if (phone[i] < 'A' || phone[i] > 'Z') return std::nullopt;
    }
    const std::uint8_t code = codes_[slot(phone.substr(0, n))];
    if (code == kUnknown) return std::nullopt;
    const auto ph = static_cast<Phoneme>(code);
    if (ph == Phoneme::AH && stress == '0') return Phoneme::AX;  // unstressed AH is the schwa
    return ph;
  }

 private:
  static constexpr std::uint8_t kUnknown = 0xFF;
  static std::size_t slot(std::string_view a) {
    const std::size_t c0 = static_cast<std::size_t>(a[0] - 'A');
    const std::size_t c1 = a.size() > 1 ? static_cast<std::size_t>(a[1] - 'A' + 1) : 0;
    return c0 * 27 + c1;
  }
  std::array<std::uint8_t, 26 * 27> codes_{};
};

const ArpabetTable& arpabetTable() {
  static const ArpabetTable kTable;
  return kTable;
}

/// Whole file in one read (3 MB for CMUdict; a stream copy took ~0.1 s of the load).
std::string readWholeFile(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || std::filesystem::is_directory(path, ec)) return readTextFile(path);  // its errors
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return readTextFile(path);
  std::string text(size, '\0');
  const std::size_t got = std::fread(text.data(), 1, size, f.get());
  text.resize(got);
  return utf8FromFileBytes(text, path.string(), "save it as UTF-8 text");  // as readTextFile
}

}  // namespace

std::string dictionaryKey(std::string_view word) {
  std::string key;
  key.reserve(word.size());
  for (std::size_t i = 0; i < word.size(); ++i) {
    const auto c = static_cast<unsigned char>(word[i]);
    if (c == 0xE2 && i + 2 < word.size() && static_cast<unsigned char>(word[i + 1]) == 0x80 &&
        (static_cast<unsigned char>(word[i + 2]) == 0x98 ||
         static_cast<unsigned char>(word[i + 2]) == 0x99)) {
      key.push_back('\'');  // U+2018 / U+2019
      i += 2;
    } else if (c == 0xCA && i + 1 < word.size() && static_cast<unsigned char>(word[i + 1]) == 0xBC) {
      key.push_back('\'');  // U+02BC modifier letter apostrophe
      i += 1;
    } else if (c >= 'A' && c <= 'Z') {
      key.push_back(static_cast<char>(c - 'A' + 'a'));
    } else {
      key.push_back(static_cast<char>(c));
    }
  }
  return key;
}

namespace {

/// core/data/g2p/latin_letters.tsv: UTF-8 letter -> plain lower-case letters.
const std::unordered_map<std::string, std::string>& latinLetters() {
  static const auto kTable = [] {
    constexpr std::string_view kFile = "g2p/latin_letters.tsv";
    const auto text = embeddedData(kFile);
    if (!text) throw Error("g2p: the embedded " + std::string(kFile) + " is missing from the build");
    std::unordered_map<std::string, std::string> table;
    for (const auto& line : detail::splitLines(*text)) {
      if (line.text.empty() || line.text.front() == '#') continue;
      const auto fields = detail::splitFields(line.text, '\t');
      if (fields.size() < 2 || fields[0].empty() || fields[1].empty()) {
        throw Error("g2p: " + std::string(kFile) + ": line " + std::to_string(line.number) +
                    ": expected LETTER<TAB>PLAIN LETTERS");
      }
      table.emplace(std::string(fields[0]), std::string(fields[1]));
    }
    return table;
  }();
  return kTable;
}

/// Length of the UTF-8 sequence that starts with byte `b` (1 for ASCII and stray bytes).
std::size_t utf8Length(unsigned char b) {
  if (b >= 0xF0) return 4;
  if (b >= 0xE0) return 3;
  if (b >= 0xC0) return 2;
  return 1;
}

}  // namespace

std::string foldLatinLetters(std::string_view key) {
  const auto& table = latinLetters();
  std::string out;
  out.reserve(key.size());
  for (std::size_t i = 0; i < key.size();) {
    const std::size_t len = std::min(utf8Length(static_cast<unsigned char>(key[i])), key.size() - i);
    if (len > 1) {
      if (const auto it = table.find(std::string(key.substr(i, len))); it != table.end()) {
        out += it->second;
        i += len;
        continue;
      }
    }
    out.append(key.substr(i, len));
    i += len;
  }
  return out;
}

/// The longest word a lexicon line may give: Phonemizer::pronounce() takes at most 100 bytes.
constexpr std::size_t kMaxLexiconWordBytes = 100;

PronunciationDictionary PronunciationDictionary::parse(std::string_view text,
                                                       std::string_view sourceName,
                                                       Symbols symbols, const LanguageSymbols* language) {
  PronunciationDictionary dict;
  // CMUdict has one line per ~24 bytes; reserving avoids rehashing while loading 134k words.
  dict.keys_.reserve(text.size() / 3);
  dict.reserveEntries(text.size() / 24 + 16);
  dict.variants_.reserve(text.size() / 24 + 16);
  dict.pool_.reserve(text.size() / 3);
  const ArpabetTable& arpabet = arpabetTable();
  std::size_t lineNo = 0;
  std::size_t start = 0;
  std::vector<PhonemeSlot> slots;
  std::vector<std::string_view> symbolsOfLine;
  std::unordered_map<std::string, std::size_t> lexiconLines;  // a lexicon's word as written -> its first line
  while (start < text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(start, nl - start);
    start = nl + 1;
    ++lineNo;
    // Strip a comment: a whole-line '#', or " #" after the phones.
    std::size_t p = 0;
    while (p < line.size() && isSpace(line[p])) ++p;
    if (p == line.size() || line[p] == '#') continue;
    std::size_t e = p;
    while (e < line.size() && !isSpace(line[e])) ++e;
    const std::string_view word = line.substr(p, e - p);
    // pronounce() refuses a word this long; said here, at its line of the lexicon, not later as
    // a word of the script.
    if (symbols == Symbols::Lexicon && word.size() > kMaxLexiconWordBytes) {
      throw InputError("g2p: " + std::string(sourceName) + ": line " + std::to_string(lineNo) + ": the word \"" +
                       std::string(word.substr(0, 20)) + "...\" has " + std::to_string(word.size()) +
                       " characters, longer than any word (at most " + std::to_string(kMaxLexiconWordBytes) +
                       "); check the line (a missing line break or space?)");
    }
    slots.clear();
    p = e;
    // The line's symbols, up to a comment.
    symbolsOfLine.clear();
    for (;;) {
      while (p < line.size() && isSpace(line[p])) ++p;
      if (p == line.size() || line[p] == '#') break;
      e = p;
      while (e < line.size() && !isSpace(line[e])) ++e;
      symbolsOfLine.push_back(line.substr(p, e - p));
      p = e;
    }
    const auto where = [&] { return "g2p: " + std::string(sourceName) + ": line " + std::to_string(lineNo) + ": "; };
    std::optional<std::size_t> stressed;
    const auto markStress = [&](std::string_view sym, bool vowel, char digit) {
      if (!language || !language->stress || digit == 0) return;
      if (!vowel) {
        throw InputError(where() + "\"" + std::string(word) + "\": '" + std::string(sym) +
                         "' is not a vowel; the stress mark 1 goes after the stressed vowel (a1, or ARPAbet AA1)");
      }
      if (digit != '0' && digit != '1' && digit != '2') {
        throw InputError(where() + "\"" + std::string(word) + "\": '" + std::string(sym) +
                         "': the stress digit is 1 for the stressed vowel (AA1; AA0 and AA2 mark none)");
      }
      if (digit != '1') return;
      if (stressed) {
        throw InputError(where() + "\"" + std::string(word) + "\": two vowels are marked stressed (1); a word has one");
      }
      stressed = slots.size();
    };
    // A line of the language's own symbols (lexicon.tsv's format), when every symbol is one.
    const auto inInventory = [&](std::string_view sym) {
      if (language->inventory->count(sym)) return true;
      return sym.size() > 1 && sym.back() >= '0' && sym.back() <= '9' && language->inventory->count(sym.substr(0, sym.size() - 1));
    };
    const bool own = symbols == Symbols::Lexicon && language && language->inventory && !language->inventory->empty() &&
                     std::all_of(symbolsOfLine.begin(), symbolsOfLine.end(),
                                 [&](std::string_view sym) { return sym == "'" || inInventory(sym); });
    for (const std::string_view sym : symbolsOfLine) {
      if (symbols == Symbols::Lexicon && sym == "'") {
        slots.push_back(PhonemeSlot{Phoneme::AX, true});
        continue;
      }
      if (own) {
        auto it = language->inventory->find(sym);
        char digit = 0;
        if (it == language->inventory->end()) {
          digit = sym.back();
          it = language->inventory->find(sym.substr(0, sym.size() - 1));
          if (digit != '1') {
            throw InputError(where() + "\"" + std::string(word) + "\": the stress mark in '" + std::string(sym) +
                             "' is 1, after the stressed vowel (" + std::string(sym.substr(0, sym.size() - 1)) + "1)");
          }
        }
        markStress(sym, it->second.size() == 1 && isVowel(it->second.front()), digit);
        for (const Phoneme ph : it->second) slots.push_back(PhonemeSlot{ph, false});
        continue;
      }
      std::optional<Phoneme> ph;
      if (symbols == Symbols::Lexicon) {
        ph = (hasLower(sym) || isNrlOnly(sym)) ? phonemeFromSymbol(sym) : phonemeFromArpabet(sym);
      } else {
        ph = arpabet.find(sym);
      }
      if (!ph) {
        std::string advice = symbols != Symbols::Lexicon ? " (expected ARPAbet, e.g. AH0 or JH)"
                             : language && language->inventory && !language->inventory->empty()
                                 ? " (use the symbols of " + language->inventoryName +
                                       " like a tS, with 1 after the stressed vowel, on the whole line; or ARPAbet "
                                       "like AA1 JH or NRL symbols like AX j; ' = hold)"
                                 : " (use ARPAbet like AH0 JH or NRL symbols like AX j; ' = hold)";
        throw InputError(where() + "unknown phoneme \"" + std::string(sym) + "\" for \"" + std::string(word) + "\"" + advice);
      }
      if (symbols == Symbols::Lexicon) {
        const char last = sym.back();
        markStress(sym, isVowel(*ph), last >= '0' && last <= '9' ? last : 0);
      }
      slots.push_back(PhonemeSlot{*ph, false});
    }
    if (slots.empty()) {
      throw InputError("g2p: " + std::string(sourceName) + ": line " + std::to_string(lineNo) +
                       ": word \"" + std::string(word) +
                       "\" has no phonemes (expected: word PH PH ...)");
    }
    if (symbols == Symbols::Lexicon) {
      const auto [first, isNew] = lexiconLines.try_emplace(dictionaryKey(word), lineNo);
      if (!isNew) {
        dict.notes_.push_back("g2p: " + std::string(sourceName) + ": line " + std::to_string(lineNo) + ": '" +
                              std::string(word) + "' is also on line " + std::to_string(first->second) +
                              "; line " + std::to_string(first->second) +
                              "'s pronunciation is used (write " + std::string(word) +
                              "(2) for a second one, or delete one line)");
      }
    }
    const auto offset = static_cast<std::uint32_t>(dict.pool_.size());
    for (const auto& slot : slots) {
      dict.pool_.push_back(slot.hold ? kHoldCode : static_cast<std::uint8_t>(slot.phoneme));
    }
    const auto id = static_cast<std::uint32_t>(dict.variants_.size());
    if (stressed) dict.stress_.emplace(id, static_cast<std::uint32_t>(*stressed));
    dict.variants_.push_back(Variant{offset, static_cast<std::uint32_t>(slots.size()), kNone});
    Entry& entry = dict.entries_[dict.addEntry(dictionaryKey(stripVariant(word)))];
    if (entry.first == kNone) {
      entry.first = entry.last = id;
    } else {
      dict.variants_[entry.last].next = id;
      entry.last = id;
    }
  }
  return dict;
}

namespace {
/// A table slot: the key's hash in the high 32 bits (compared before the key itself), entry
/// index + 1 in the low 32 bits (0: empty).
std::uint64_t slotOf(std::size_t hash, std::uint32_t entry) {
  return (std::uint64_t(hash) & 0xFFFFFFFF00000000ull) | (std::uint64_t(entry) + 1);
}
bool sameHash(std::uint64_t slot, std::size_t hash) {
  return (slot >> 32) == (std::uint64_t(hash) >> 32);
}
}  // namespace

std::uint32_t PronunciationDictionary::findEntry(std::string_view key) const {
  if (table_.empty()) return kNone;
  const std::size_t mask = table_.size() - 1, hash = std::hash<std::string_view>{}(key);
  for (std::size_t i = hash & mask;; i = (i + 1) & mask) {
    const std::uint64_t slot = table_[i];
    if (slot == 0) return kNone;
    const auto id = std::uint32_t(slot) - 1;
    const Entry& e = entries_[id];
    if (sameHash(slot, hash) && std::string_view(keys_).substr(e.keyOffset, e.keyLength) == key) return id;
  }
}

void PronunciationDictionary::reserveEntries(std::size_t count) {
  std::size_t size = 1024;
  while (size < 2 * count) size *= 2;
  if (size <= table_.size()) return;
  // Rehash every entry into the bigger table.
  std::vector<std::uint64_t> bigger(size, 0);
  const std::size_t mask = size - 1;
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    const Entry& e = entries_[k];
    const std::size_t hash = std::hash<std::string_view>{}(std::string_view(keys_).substr(e.keyOffset, e.keyLength));
    std::size_t i = hash & mask;
    while (bigger[i] != 0) i = (i + 1) & mask;
    bigger[i] = slotOf(hash, std::uint32_t(k));
  }
  table_ = std::move(bigger);
  entries_.reserve(count);
}

std::uint32_t PronunciationDictionary::addEntry(std::string_view key) {
  if (2 * (entries_.size() + 1) > table_.size()) reserveEntries(2 * (entries_.size() + 1));
  const std::size_t mask = table_.size() - 1, hash = std::hash<std::string_view>{}(key);
  std::size_t i = hash & mask;
  for (; table_[i] != 0; i = (i + 1) & mask) {
    const auto id = std::uint32_t(table_[i]) - 1;
    const Entry& e = entries_[id];
    if (sameHash(table_[i], hash) && std::string_view(keys_).substr(e.keyOffset, e.keyLength) == key) return id;
  }
  const auto id = static_cast<std::uint32_t>(entries_.size());
  entries_.push_back(Entry{static_cast<std::uint32_t>(keys_.size()), static_cast<std::uint32_t>(key.size()), kNone, kNone});
  keys_.append(key);
  table_[i] = slotOf(hash, id);
  return id;
}

PronunciationDictionary PronunciationDictionary::load(const std::filesystem::path& path,
                                                      Symbols symbols, const LanguageSymbols* language) {
  return parse(readWholeFile(path), path.string(), symbols, language);
}

std::optional<std::size_t> PronunciationDictionary::stressOf(std::string_view word) const {
  if (stress_.empty()) return std::nullopt;
  const std::uint32_t e = findEntry(dictionaryKey(word));
  if (e == kNone) return std::nullopt;
  const auto it = stress_.find(entries_[e].first);
  if (it == stress_.end()) return std::nullopt;
  return it->second;
}

/// A file mapped read-only (the page cache's pages themselves: no copy, no zeroed buffer).
struct PronunciationDictionary::Text {
  const char* data = nullptr;
  std::size_t size = 0;
  Text() = default;
  Text(const Text&) = delete;
  Text& operator=(const Text&) = delete;
  ~Text() {
    if (data) ::munmap(const_cast<char*>(data), size);
  }
  std::string_view view() const { return {data, size}; }
};

namespace {

/// The line of `text` that starts at `offset`, without its '\n'.
std::string_view lineAt(std::string_view text, std::size_t offset) {
  const std::size_t nl = text.find('\n', offset);
  return text.substr(offset, (nl == std::string_view::npos ? text.size() : nl) - offset);
}

/// The word of a dictionary line (parse()'s rules), or "" for a blank or comment line.
std::string_view lineWord(std::string_view line) {
  std::size_t p = 0;
  while (p < line.size() && isSpace(line[p])) ++p;
  if (p == line.size() || line[p] == '#') return {};
  std::size_t e = p;
  while (e < line.size() && !isSpace(line[e])) ++e;
  return line.substr(p, e - p);
}

/// dictionaryKey(stripVariant(word)), without a copy when the word is its own key (CMUdict's
/// words are lower-case ASCII); else the key is built in `scratch`.
std::string_view keyOfWord(std::string_view word, std::string& scratch) {
  const std::string_view base = stripVariant(word);
  for (const char c : base) {
    const auto u = static_cast<unsigned char>(c);
    if ((u >= 'A' && u <= 'Z') || u >= 0x80) {
      scratch = dictionaryKey(base);
      return scratch;
    }
  }
  return base;
}

/// Plain ASCII text without control characters other than whitespace (utf8FromFileBytes()
/// would return it unchanged and accept it): its number of '\n', or -1 when it is not.
std::ptrdiff_t plainAsciiNewlines(std::string_view text) {
  std::ptrdiff_t newlines = 0;
  std::size_t i = 0;
#if defined(__SSE2__)
  // 16 bytes at a time; as signed bytes, 0x20..0x7E are those >= 0x20 but 0x7F.
  const __m128i space = _mm_set1_epi8(0x1F), del = _mm_set1_epi8(0x7F), tab = _mm_set1_epi8('\t' - 1),
                cr = _mm_set1_epi8('\r' + 1), nl = _mm_set1_epi8('\n');
  for (; i + 16 <= text.size(); i += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(text.data() + i));
    const __m128i printable = _mm_andnot_si128(_mm_cmpeq_epi8(v, del), _mm_cmpgt_epi8(v, space));
    const __m128i white = _mm_and_si128(_mm_cmpgt_epi8(v, tab), _mm_cmplt_epi8(v, cr));
    if (_mm_movemask_epi8(_mm_or_si128(printable, white)) != 0xFFFF) return -1;
    newlines += std::popcount(unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(v, nl))));
  }
#endif
  for (; i < text.size(); ++i) {
    const auto u = static_cast<unsigned char>(text[i]);
    if (u >= 0x7F || (u < 0x20 && (u < '\t' || u > '\r'))) return -1;
    newlines += u == '\n';
  }
  return newlines;
}

/// A line's phones as parse() reads them with Symbols::Arpabet; false where parse() would
/// throw (an unknown phone, a word without phones).
bool parseArpabetLine(std::string_view line, std::vector<PhonemeSlot>& slots) {
  const ArpabetTable& arpabet = arpabetTable();
  slots.clear();
  std::size_t p = 0;
  while (p < line.size() && isSpace(line[p])) ++p;
  while (p < line.size() && !isSpace(line[p])) ++p;  // the word
  for (;;) {
    while (p < line.size() && isSpace(line[p])) ++p;
    if (p == line.size() || line[p] == '#') break;
    std::size_t e = p;
    while (e < line.size() && !isSpace(line[e])) ++e;
    const auto ph = arpabet.find(line.substr(p, e - p));
    if (!ph) return false;
    slots.push_back(PhonemeSlot{*ph, false});
    p = e;
  }
  return !slots.empty();
}

}  // namespace

std::string_view PronunciationDictionary::indexedLineKey(const Text& text, std::size_t offset,
                                                         std::string& scratch) {
  return keyOfWord(lineWord(lineAt(text.view(), offset)), scratch);
}

namespace {
/// Every this many lines with a word, the sorted index keeps one line's offset (a lookup scans
/// at most this many lines after its binary search).
constexpr std::size_t kSampleEvery = 32;
/// More lines out of order than this: the hash table (each lookup reads them all).
constexpr std::size_t kMaxOutOfOrder = 64;
}  // namespace

bool PronunciationDictionary::indexSorted(std::string_view all) {
  // The main words that are prefixes of the current line's word, shortest first: a variant's
  // main line, when there is one, is among them (every word between the two starts with it).
  std::vector<std::string_view> open;
  std::string_view prev;
  std::size_t wordLines = 0, words = 0;
  std::string scratch;
  auto fail = [&] {
    sampled_.clear();
    outOfOrder_.clear();
    return false;
  };
  for (std::size_t start = 0; start < all.size();) {
    const std::string_view line = lineAt(all, start);
    const std::size_t offset = start;
    start += line.size() + 1;
    const std::string_view word = lineWord(line);
    if (word.empty()) continue;
    const std::string_view key = keyOfWord(word, scratch);
    if (key.data() != word.data()) return fail();  // not its own key (upper case): the table
    if (wordLines > 0 && !(prev < word)) {
      if (outOfOrder_.size() == kMaxOutOfOrder) return fail();
      outOfOrder_.push_back(std::uint32_t(offset));
      continue;
    }
    while (!open.empty() && !word.starts_with(open.back())) open.pop_back();
    if (key.size() == word.size()) {
      open.push_back(word);
      ++words;
    } else if (open.empty() || open.back() != key) {
      return fail();  // a variant without its main line before it
    }
    if (wordLines % kSampleEvery == 0) sampled_.push_back(std::uint32_t(offset));
    ++wordLines;
    prev = word;
  }
  // The lines out of order add the words that no line in order (nor one before) has.
  for (std::size_t i = 0; i < outOfOrder_.size(); ++i) {
    const std::string_view key = keyOfWord(lineWord(lineAt(all, outOfOrder_[i])), scratch);
    bool seen = !sortedLines(key).empty();
    for (std::size_t j = 0; j < i && !seen; ++j) {
      std::string other;
      seen = keyOfWord(lineWord(lineAt(all, outOfOrder_[j])), other) == key;
    }
    if (!seen) ++words;
  }
  indexedWords_ = words;
  return true;
}

std::vector<std::uint32_t> PronunciationDictionary::sortedLines(std::string_view key) const {
  std::vector<std::uint32_t> out;
  if (sampled_.empty() || key.empty()) return out;
  const std::string_view all = text_->view();
  auto wordAt = [&](std::size_t offset) { return lineWord(lineAt(all, offset)); };
  // From the last sampled line whose word is below the key (or the first line with a word):
  // the first line in order whose word is not below it comes at most kSampleEvery lines later.
  const auto it = std::partition_point(sampled_.begin(), sampled_.end(),
                                       [&](std::uint32_t offset) { return wordAt(offset) < key; });
  std::size_t start = it == sampled_.begin() ? sampled_.front() : *(it - 1);
  std::string scratch;
  while (start < all.size()) {
    const std::string_view line = lineAt(all, start);
    const auto offset = std::uint32_t(start);
    start += line.size() + 1;
    const std::string_view word = lineWord(line);
    if (word.empty() || word < key || std::binary_search(outOfOrder_.begin(), outOfOrder_.end(), offset)) continue;
    // Words from the key on: the key itself, words that extend it by a byte below '(', and its
    // variants key(n); the first word that is none of them ends the search.
    if (!word.starts_with(key) || (word.size() > key.size() && word[key.size()] > '(')) break;
    if (keyOfWord(word, scratch) == key) out.push_back(offset);
  }
  return out;
}

std::vector<std::vector<PhonemeSlot>> PronunciationDictionary::findSorted(std::string_view key) const {
  std::vector<std::uint32_t> lines = sortedLines(key);
  const std::string_view all = text_->view();
  std::string scratch;
  for (const std::uint32_t offset : outOfOrder_) {
    if (keyOfWord(lineWord(lineAt(all, offset)), scratch) == key) lines.push_back(offset);
  }
  std::sort(lines.begin(), lines.end());  // file order
  std::vector<std::vector<PhonemeSlot>> out;
  std::vector<PhonemeSlot> slots;
  for (const std::uint32_t offset : lines) {
    if (!parseArpabetLine(lineAt(all, offset), slots)) {
      (void)parse(all, sourceName_, Symbols::Arpabet);  // load()'s message for the file's first
      throw Error("g2p: " + sourceName_ + ": a line of \"" + std::string(key) + "\" could not be read");
    }
    out.push_back(slots);
  }
  return out;
}

PronunciationDictionary PronunciationDictionary::loadIndexed(const std::filesystem::path& path) {
  auto text = std::make_shared<Text>();
  {
    struct Fd {
      int fd;
      ~Fd() {
        if (fd >= 0) ::close(fd);
      }
    } const file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
    if (file.fd < 0) return load(path, Symbols::Arpabet);  // its messages
    struct stat st {};
    if (::fstat(file.fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0 &&
        std::uint64_t(st.st_size) < 0xFFFFFFFFull) {
      void* map = ::mmap(nullptr, std::size_t(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, file.fd, 0);
      if (map != MAP_FAILED) {
        text->data = static_cast<const char*>(map);
        text->size = std::size_t(st.st_size);
      }
    }
  }
  const std::string_view all = text->view();
  const std::ptrdiff_t newlines = all.empty() ? -1 : plainAsciiNewlines(all);
  if (newlines < 0) return load(path, Symbols::Arpabet);

  PronunciationDictionary dict;
  dict.text_ = text;
  dict.sourceName_ = path.string();
  if (dict.indexSorted(all)) {
    dict.sorted_ = true;
    return dict;
  }
  const std::size_t lines = std::size_t(newlines) + 1;
  std::size_t size = 1024;
  while (2 * size < 3 * lines) size *= 2;  // at most two thirds full
  dict.table_.assign(size, 0);
  const std::size_t mask = size - 1;
  std::string scratch;
  // Lines go into the table kAhead lines after their slot is prefetched (the table is 2 MB:
  // a probe is a cache miss), in file order.
  struct Pending {
    std::size_t hash;
    std::uint32_t offset;
  };
  constexpr std::size_t kAhead = 16;
  std::array<Pending, kAhead> ring{};
  std::string keyScratch, otherScratch;
  auto insert = [&](const Pending& p) {
    bool isNew = true;
    std::string_view key;
    std::size_t i = p.hash & mask;
    for (; dict.table_[i] != 0; i = (i + 1) & mask) {
      if (!isNew || !sameHash(dict.table_[i], p.hash)) continue;
      if (key.empty()) key = indexedLineKey(*text, p.offset, keyScratch);
      if (indexedLineKey(*text, std::uint32_t(dict.table_[i]) - 1, otherScratch) == key) isNew = false;
    }
    dict.table_[i] = slotOf(p.hash, p.offset);
    if (isNew) ++dict.indexedWords_;
  };
  std::size_t count = 0;
  for (std::size_t start = 0; start < all.size();) {
    const std::string_view line = lineAt(all, start);
    const std::size_t offset = start;
    start += line.size() + 1;
    const std::string_view word = lineWord(line);
    if (word.empty()) continue;
    const std::size_t hash = std::hash<std::string_view>{}(keyOfWord(word, scratch));
    __builtin_prefetch(&dict.table_[hash & mask]);
    Pending& slot = ring[count % kAhead];
    if (count >= kAhead) insert(slot);
    slot = Pending{hash, std::uint32_t(offset)};
    ++count;
  }
  for (std::size_t k = count > kAhead ? count - kAhead : 0; k < count; ++k) insert(ring[k % kAhead]);
  dict.text_ = std::move(text);
  dict.sourceName_ = path.string();
  return dict;
}

std::vector<std::vector<PhonemeSlot>> PronunciationDictionary::findIndexed(std::string_view key) const {
  if (sorted_) return findSorted(key);
  std::vector<std::vector<PhonemeSlot>> out;
  const std::size_t mask = table_.size() - 1, hash = std::hash<std::string_view>{}(key);
  std::string scratch;
  std::vector<PhonemeSlot> slots;
  for (std::size_t i = hash & mask; table_[i] != 0; i = (i + 1) & mask) {
    if (!sameHash(table_[i], hash)) continue;
    const std::size_t offset = std::uint32_t(table_[i]) - 1;
    if (indexedLineKey(*text_, offset, scratch) != key) continue;
    if (!parseArpabetLine(lineAt(text_->view(), offset), slots)) {
      // A malformed line: load()'s message (it names the file's first malformed line).
      (void)parse(text_->view(), sourceName_, Symbols::Arpabet);
      throw Error("g2p: " + sourceName_ + ": a line of \"" + std::string(key) + "\" could not be read");
    }
    out.push_back(slots);
  }
  return out;
}

std::vector<std::vector<PhonemeSlot>> PronunciationDictionary::find(std::string_view word) const {
  if (text_) return findIndexed(dictionaryKey(word));
  std::vector<std::vector<PhonemeSlot>> out;
  const std::uint32_t e = findEntry(dictionaryKey(word));
  if (e == kNone) return out;
  for (std::uint32_t id = entries_[e].first; id != kNone; id = variants_[id].next) {
    const Variant& v = variants_[id];
    std::vector<PhonemeSlot> slots;
    slots.reserve(v.length);
    for (std::uint32_t k = 0; k < v.length; ++k) {
      const std::uint8_t code = pool_[v.offset + k];
      slots.push_back(code == kHoldCode ? PhonemeSlot{Phoneme::AX, true}
                                        : PhonemeSlot{static_cast<Phoneme>(code), false});
    }
    out.push_back(std::move(slots));
  }
  return out;
}

bool PronunciationDictionary::contains(std::string_view word) const {
  if (text_) return !findIndexed(dictionaryKey(word)).empty();
  return findEntry(dictionaryKey(word)) != kNone;
}

std::vector<std::string> PronunciationDictionary::words() const {
  std::vector<std::string> out;
  if (text_ && sorted_) {
    std::string scratch;
    const std::string_view all = text_->view();
    for (std::size_t start = 0; start < all.size();) {
      const std::string_view line = lineAt(all, start);
      start += line.size() + 1;
      const std::string_view word = lineWord(line);
      if (!word.empty()) out.emplace_back(keyOfWord(word, scratch));
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  if (text_) {
    std::string scratch;
    for (const std::uint64_t slot : table_) {
      if (slot != 0) out.emplace_back(indexedLineKey(*text_, std::uint32_t(slot) - 1, scratch));
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  out.reserve(entries_.size());
  for (const Entry& e : entries_) out.emplace_back(keys_, e.keyOffset, e.keyLength);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace speaku2::core
